"""`stacktamp bench look`: the time of a run's look with one view and with a second look
where support is in doubt, side by side in one process."""

import argparse
import json
import statistics
from pathlib import Path

import numpy as np

from planner.commands.common import integer_at_least


def register_look_bench(benches) -> None:
    parser = benches.add_parser(
        "look", help="time of a run's look, one view against a second look under doubt",
        description="Perceives SCENARIO as `stacktamp run` does at its start (the robot's "
        "camera, auto segmentation, colour identity, fits, P(SUPP)) with --views 1 and "
        "--views 2, alternating, REPEATS times each; prints the median time of each, the "
        "second look's own time and whether it was taken.")
    parser.add_argument("scenario", type=Path, help="scenario YAML")
    parser.add_argument("--repeats", type=integer_at_least(1), default=5)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run_look_bench)


def look_times(scenario_path: Path, repeats: int) -> dict:
    """Times (s) of `repeats` looks with one and with two views, alternating; the second
    look's own seconds and whether it looked again."""
    from planner.execution.perceiving import perceive_world
    from planner.execution.robot_body import RobotBody
    from planner.execution.sim_world import SimWorld
    from planner.scenario.loading import load_scenario
    from planner.scenario.object_descriptions import describe_objects

    scenario = load_scenario(scenario_path)
    body = RobotBody(SimWorld(scenario, "robot"))
    descriptions = describe_objects(scenario)
    times: dict[int, list[float]] = {1: [], 2: []}
    second: list[float] = []
    looked: list[bool] = []
    for k in range(repeats):
        for views in (1, 2):
            record = perceive_world(body, None, scenario, scenario.scene.table, descriptions,
                                    np.random.default_rng([scenario.seed, k]), 0, None,
                                    views=views)
            times[views].append(record.time_s)
            if views == 2 and record.second_look is not None:
                second.append(record.second_look["seconds"])
                looked.append(bool(record.second_look["looked_again"]))
    return {"scenario": scenario.name, "repeats": repeats,
            "one_view_median_s": statistics.median(times[1]),
            "two_views_median_s": statistics.median(times[2]),
            "second_look_median_s": statistics.median(second) if second else None,
            "looked_again": sum(looked), "one_view_s": times[1], "two_views_s": times[2]}


def run_look_bench(args: argparse.Namespace) -> int:
    from planner.scenario.loading import load_scenario

    load_scenario(args.scenario)  # bad input: exit 2 before anything runs
    result = look_times(args.scenario, args.repeats)
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"{result['scenario']}: a look with one view {result['one_view_median_s']:.2f} s, "
          f"with the second-look check {result['two_views_median_s']:.2f} s (median of "
          f"{args.repeats}); looked again {result['looked_again']} of {args.repeats} times"
          + ("" if result["second_look_median_s"] is None else
             f", the second look itself {result['second_look_median_s']:.2f} s"))
    return 0
