"""`stacktamp bench refine`: how long refinement takes per symbolic push action.

Two modes, both on each scenario's settled true scene (a benchmark, not a run: no camera):
- one ACTION (and the rest of the plan after it), repeated, the median wall time of
  sampling, predicting in one batch and judging its candidates (several strokes included
  when no single push is valid);
- `--plan`: each scenario's own plan, planned and refined as `stacktamp run` refines it
  (`plan_and_refine`: backtracking, forbidden actions, obstructions, strokes), timed per
  refined action as a run's `refinement_per_action_s` is.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from perception.errors import InputError
from planner.commands.common import integer_at_least, output_file
from planner.scenario.loading import load_scenario

if TYPE_CHECKING:
    from perception.scene import Scene
    from planner.refinement.plan_refinement import RefinementContext
    from planner.scenario.loading import Scenario
    from robot.reach_map import ReachMap

__all__ = ["register_refine_bench", "run_refine_bench"]


@dataclasses.dataclass(frozen=True)
class _Setup:
    scenario: Scenario
    scene: Scene
    context: RefinementContext
    reach: ReachMap | None


def _setup(args: argparse.Namespace, path: Path, second_round: bool) -> _Setup:
    """The settled scene and a refinement context as a run builds it (the reach map, the
    kept view, the checker, scenes drawn around the scene with single-view noise)."""
    from planner.execution.perceiving import view_kept
    from planner.execution.run_records import DEFAULT_OPTIONS
    from planner.refinement.effect_models import checker_for, effect_model
    from planner.refinement.plan_refinement import RefinementConfig, RefinementContext
    from robot.reach_map import load_reach_map
    from robot.settle import settle
    from robot.world import build_world

    scenario = load_scenario(path)
    if scenario.task is None or scenario.task.goal is None:
        raise InputError(f"{path}: expected a scenario with task.goal")
    world = build_world(scenario.scene)
    data = world.new_data()
    settle(world, data)
    scene = world.current_scene(data)
    reach = None if args.executor == "hand" else load_reach_map(scenario.robot, scene.table)
    samples = args.samples or scenario.planner.samples_per_action
    config = RefinementConfig(samples_per_action=samples, second_round=second_round,
                              check_top_k=args.check, reach=reach, view=view_kept(scenario),
                              max_replans=scenario.planner.max_replans)
    checker = checker_for(args.effects, args.check)
    context = RefinementContext.create(scenario.task.domain_path, scenario.task.goal,
                                       effect_model(args.effects), config, checker=checker)
    if args.drawn_scenes:
        from perception.support import SINGLE_VIEW_NOISE, GaussianGeometry
        from planner.refinement.drawn_scenes import resting_drawn_scenes

        distributions = {obj.name: GaussianGeometry.from_object(obj, SINGLE_VIEW_NOISE)
                         for obj in scene.objects}
        drawn = resting_drawn_scenes(scene, distributions, np.random.default_rng(0),
                                     args.drawn_scenes, DEFAULT_OPTIONS.follow_tolerance_m,
                                     DEFAULT_OPTIONS.follow_tolerance_rad)
        context = dataclasses.replace(context, drawn_from=scene, drawn_scenes=drawn)
    return _Setup(scenario, scene, context, reach)


def _parse_action(text: str):
    from planner.pddl.symbolic import GroundAction

    name, *arguments = text.strip("() ").split()
    return GroundAction(name, tuple(arguments))


def _one_action(args: argparse.Namespace) -> tuple[str, dict]:
    """The robot, and the median over `--repeats` of refining ACTION (after one untimed
    warm-up call)."""
    from planner.refinement.plan_refinement import evaluate_action
    from planner.refinement.push_reach import candidate_arms

    setup = _setup(args, args.scenario[0], second_round=False)
    scene, context, reach = setup.scene, setup.context, setup.reach
    action = _parse_action(args.action)
    rest = [_parse_action(step) for step in args.then]
    times, predict, valid, checked, reachable, reach_s = [], [], [], [], [], []
    for repeat in range(args.repeats + 1):  # the first call warms up (weights, allocations)
        rng = np.random.default_rng(repeat)
        t0 = time.perf_counter()
        attempt = evaluate_action(0, [action, *rest], scene, context, rng)
        if repeat:
            times.append(time.perf_counter() - t0)
            predict.append(attempt.predict_time_s)
            valid.append(attempt.valid_count)
            checked.append(attempt.checked)
            if reach is not None:  # what the robot can do, and what telling it costs
                t1 = time.perf_counter()
                arms = candidate_arms(reach, [e.candidate for e in attempt.evaluations], scene)
                reach_s.append(time.perf_counter() - t1)
                reachable.append(float(arms.any(axis=1).mean()))
    return setup.scenario.robot, {
            "scenario": setup.scenario.name, "action": str(action), "effects": args.effects,
            "check_top_k": args.check if context.checker else 0,
            "drawn_scenes": len(context.drawn_scenes), "checked_median":
            statistics.median(checked), "samples": context.config.samples_per_action,
            "repeats": args.repeats, "median_s": round(statistics.median(times), 3),
            "median_prediction_s": round(statistics.median(predict), 3),
            "valid_median": statistics.median(valid), "executor": args.executor,
            "robot_share": round(statistics.median(reachable), 3) if reach else None,
            "reach_check_s": round(statistics.median(reach_s), 4) if reach else None}


def _own_plan(setup: _Setup, repeat: int) -> dict:
    """One planning-and-refinement of the scenario's goal; the time of each action refined
    (failed ones included, as `stacktamp run` reports them)."""
    from planner.refinement.plan_refinement import plan_and_refine
    from planner.reporting.refined_attempts import refined_attempts

    task = plan_and_refine(setup.context, setup.scene, np.random.default_rng(repeat))
    attempts = refined_attempts([task])
    times = [a.time_s for a in attempts]
    strokes = [a.stroke_search is not None for a in attempts]
    return {"scenario": setup.scenario.name, "repeat": repeat, "status": task.status.value,
            "plan": [str(a) for a in task.plan], "refinement_per_action_s":
            [round(t, 3) for t in times], "stroke_searches": sum(strokes),
            "episodes": len(task.episodes), "time_s": round(task.time_s, 3),
            "chosen": _choices(task)}


def _choices(task) -> list[list[int] | None]:
    """Each refined action's chosen candidates (one per stroke), None for a lift: what
    comparing two versions' decisions needs."""
    if task.refinement is None:
        return []
    return [None if a.chosen is None else [e.candidate.index for e in a.strokes or (a.chosen,)]
            for a in task.refinement.actions]


def _own_plans(args: argparse.Namespace) -> dict:
    records = []
    for number, path in enumerate(args.scenario):
        setup = _setup(args, path, second_round=True)
        if number == 0:
            _own_plan(setup, 0)  # warms up (weights, allocations), untimed
        for repeat in range(args.repeats):
            records.append(_own_plan(setup, repeat))
            last = records[-1]
            print(f"[{number + 1}/{len(args.scenario)}] {last['scenario']} repeat {repeat}: "
                  f"{last['status']}, {len(last['refinement_per_action_s'])} actions refined "
                  f"in {last['time_s']:.1f} s", file=sys.stderr, flush=True)
    times = [t for r in records for t in r["refinement_per_action_s"]]
    if args.records is not None:
        from perception.atomic_files import write_text_atomically

        write_text_atomically(args.records, "".join(json.dumps(r) + "\n" for r in records))
    return {"scenarios": len(args.scenario), "repeats": args.repeats,
            "effects": args.effects, "executor": args.executor, "refined_actions": len(times),
            "median_per_action_s": round(statistics.median(times), 3) if times else None,
            "at_most_2_s": sum(t <= 2.0 for t in times),
            "stroke_searches": sum(r["stroke_searches"] for r in records),
            "statuses": {s: sum(r["status"] == s for r in records)
                         for s in sorted({r["status"] for r in records})}}


def run_refine_bench(args: argparse.Namespace) -> int:
    """Median time to refine one push action, or per action of the scenarios' own plans."""
    if args.repeats < 1 or (args.samples is not None and args.samples < 1):
        raise InputError("--repeats and --samples: expected integers >= 1")
    if not args.plan and len(args.scenario) != 1:
        raise InputError("bench refine: expected one scenario (several only with --plan)")
    if not args.plan and args.records is not None:
        raise InputError("bench refine --records: expected --plan as well (the records are "
                         "of the scenarios' own plans)")
    if args.threads is not None:
        import torch

        torch.set_num_threads(args.threads)
    if args.plan:
        result = _own_plans(args)
        print(json.dumps(result) if args.json else
              f"refined {result['refined_actions']} actions of {result['scenarios']} "
              f"scenarios' own plans ({args.effects}): median {result['median_per_action_s']} s"
              f" per action, {result['at_most_2_s']} of them <= 2 s; {result['statuses']}")
        return 0
    robot, result = _one_action(args)
    print(json.dumps(result) if args.json else
          f"refine {result['action']} ({args.effects}, N = {result['samples']}): median "
          f"{result['median_s']:.3f} s, of which prediction {result['median_prediction_s']:.3f}"
          f" s; {result['valid_median']} valid (median of {args.repeats})"
          + ("" if result["robot_share"] is None else f"; {result['robot_share']:.0%} of the "
             f"candidates an arm of {robot} can follow (reach map, "
             f"{1000 * result['reach_check_s']:.1f} ms for all)"))
    return 0


def register_refine_bench(benches) -> None:
    parser = benches.add_parser(
        "refine", help="time to refine one push action (N candidates, one batch), or each "
        "action of the scenarios' own plans",
        description="Samples N push candidates for ACTION on the scenario's settled scene, "
        "predicts their effects in one batch and judges them (planner.refinement.plan_refinement), "
        "repeatedly; prints the median wall time. With --plan, plans each scenario's goal on "
        "its settled scene and refines the plan as `stacktamp run` does (replans, strokes), "
        "and prints the median time per refined action over all of them.",
    )
    parser.add_argument("scenario", type=Path, nargs="+",
                        help="a scenario file (several with --plan)")
    parser.add_argument("--action", default="(make-side-free sponge small_box right)")
    parser.add_argument("--then", nargs="*", default=["(push-to-side large_box small_box right)"],
                        help="the rest of the plan (checked by symbolic progression)")
    parser.add_argument("--plan", action="store_true",
                        help="refine each scenario's own plan instead of ACTION")
    parser.add_argument("--records", type=output_file, default=None, metavar="FILE",
                        help="with --plan: write one JSON line per scenario and repeat")
    parser.add_argument("--effects", choices=("simulated", "learned"), default="learned")
    parser.add_argument("--check", type=integer_at_least(0), default=8, metavar="K",
                        help="with learned effects, MuJoCo checks the best valid candidates K "
                        "at a time (as stacktamp run; 0: off)")
    parser.add_argument("--drawn-scenes", type=integer_at_least(0), default=4, metavar="N",
                        help="judge the valid candidates also in N scenes drawn around the "
                        "scene with single-view noise, as stacktamp run does with the "
                        "perception's (default 4; 0: off)")
    parser.add_argument("--samples", type=int, default=None,
                        help="candidates per action (default: the scenario's "
                        "planner.samples_per_action)")
    parser.add_argument("--executor", choices=("robot", "hand"), default="robot",
                        help="robot (default): candidates no arm of the scenario's robot can "
                        "follow are rejected first (its reach map), as stacktamp run does; "
                        "hand: the floating hand reaches anywhere")
    parser.add_argument("--repeats", type=int, default=5,
                        help="timed repeats (--plan: plannings per scenario)")
    parser.add_argument("--threads", type=int, default=None, help="torch threads")
    parser.add_argument("--json", action="store_true")
    parser.set_defaults(func=run_refine_bench)
