"""`stacktamp bench reach`: the reach map's verdicts on candidate pushes against the push
skill's own IK plans (is the map right, and how much faster is it?)."""

import argparse
import json
import time
from pathlib import Path

from planner.commands.common import integer_at_least


def run_reach_bench(args: argparse.Namespace) -> int:
    import numpy as np

    from planner.execution.robot_push_plan import candidate_plans
    from planner.refinement.push_reach import candidate_arms
    from planner.refinement.push_sampling import sample_detours
    from planner.scenario.loading import load_scenario
    from robot.reach_map import load_reach_map
    from robot.scene_world import build_robot_world, new_robot_data

    rng = np.random.default_rng(args.seed)
    counts = {"both": 0, "map_only": 0, "ik_only": 0, "neither": 0}
    map_s, ik_s, rows = [], [], []
    for path in args.scenarios:
        scenario = load_scenario(path)
        scene = scenario.scene
        reach = load_reach_map(scenario.robot, scene.table)
        world = build_robot_world(scene, scenario.robot)
        data = new_robot_data(world)
        for obj in scene.objects:
            candidates = sample_detours(scene, obj.name, rng, args.pushes, 0)
            t0 = time.perf_counter()
            by_map = candidate_arms(reach, candidates, scene).any(axis=1)
            map_s.append((time.perf_counter() - t0) / len(candidates))
            for candidate, mapped in zip(candidates, by_map, strict=True):
                t0 = time.perf_counter()
                planned = bool(candidate_plans(scenario.robot, world, data, obj, candidate.push))
                ik_s.append(time.perf_counter() - t0)
                key = ("both" if planned else "map_only") if mapped else \
                    ("ik_only" if planned else "neither")
                counts[key] += 1
        rows.append(scenario.name)
    total = sum(counts.values())
    result = {"scenarios": rows, "pushes": total, **counts,
              "agreement": round((counts["both"] + counts["neither"]) / total, 3),
              "map_ms_per_push": round(1000 * float(np.median(map_s)), 3),
              "ik_ms_per_push": round(1000 * float(np.median(ik_s)), 1)}
    print(json.dumps(result) if args.json else
          f"{total} pushes in {len(rows)} scenes: the reach map agrees with the push skill's "
          f"IK on {result['agreement']:.1%} (both reach {counts['both']}, map only "
          f"{counts['map_only']}, IK only {counts['ik_only']}, neither {counts['neither']}); "
          f"median {result['map_ms_per_push']:.3f} ms per push by the map, "
          f"{result['ik_ms_per_push']:.0f} ms by IK")
    return 0


def register_reach_bench(benches) -> None:
    parser = benches.add_parser(
        "reach", help="the reach map against the push skill's IK on random pushes",
        description="For every object of each scenario, samples random pushes (any "
        "direction, 5-15 cm) and asks both the robot's reach map (robot.reach_map, as "
        "refinement does) and the push skill's IK planner (every arm, hand yaw and IK "
        "start, along the whole path; not what the arm would sweep) whether an arm can "
        "follow it. Prints how often they agree and the time per push of each.",
    )
    parser.add_argument("scenarios", type=Path, nargs="+", metavar="SCENARIO")
    parser.add_argument("--pushes", type=integer_at_least(1), default=20, metavar="N",
                        help="pushes per object (default 20)")
    parser.add_argument("--seed", type=integer_at_least(0), default=0)
    parser.add_argument("--json", action="store_true")
    parser.set_defaults(func=run_reach_bench)
