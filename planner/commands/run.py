"""`stacktamp run`: the whole pipeline on a scenario (docs/DESIGN.md §4), with a report."""

import argparse
import math
from pathlib import Path

from planner.commands.common import (
    add_scenario_argument,
    console,
    integer_at_least,
    load,
    output_folder,
)
from planner.execution.run_records import STROKES_INSTEAD
from planner.refinement.effect_models import EFFECT_MODELS
from planner.scenario.loading import task_text

EXIT_SUCCESS = 0
EXIT_FAILURE = 1


def add_effects_arguments(parser: argparse.ArgumentParser) -> None:
    """--effects, --check, --drawn-scenes and --views, shared by `run` and `bench run`."""
    parser.add_argument("--effects", choices=EFFECT_MODELS, default="auto",
                        help="effect model for refinement: the learned push predictor "
                        "(learned), MuJoCo physics (simulated), or auto (default): learned "
                        "when every object rests on the table, as in its training scenes "
                        "(or for piles too, with a model trained on piles: datagen push "
                        "--profile mixed), else simulated")
    parser.add_argument("--check", type=_count, default=8, metavar="K",
                        help="with learned effects, simulate the best valid candidates K at "
                        "a time in MuJoCo and keep only those that stay valid (default 8; 0: "
                        "trust the learned model alone, as thesis Algorithm 6)")
    parser.add_argument("--drawn-scenes", type=_count, default=4, metavar="N",
                        help="draw N scenes from the perception's uncertainty after each look; "
                        "refinement rejects pushes that topple something in one, and the "
                        "robot dry-runs the chosen push in them too and refuses it if "
                        "something topples (then the action is forbidden there and the run "
                        "replans). Default 4; 0: the perceived scene alone")
    parser.add_argument("--views", type=int, choices=(1, 2), default=2,
                        help="2 (default): where a look leaves support in doubt, look again "
                        "from the reachable viewpoint (torso or hip, then neck) that sees the "
                        "doubtful space best and fuse both views; 1: one view per look")


_count = integer_at_least(0)
_samples = integer_at_least(1)


def _yaw_samples(text: str) -> int:
    """argparse type for --yaw-profile: 0 (none) or at least 2 yaws."""
    value = _count(text)
    if value == 1:
        raise argparse.ArgumentTypeError("expected 0 (no profile) or at least 2 yaws, found 1")
    return value


def run(args: argparse.Namespace) -> int:
    from planner.execution.executive import RunOptions, run_scenario
    from planner.reporting.report import write_report

    options = RunOptions(seed=args.seed, effects=args.effects, model_path=args.model,
                         samples_per_action=args.samples, executor=args.executor,
                         perception=args.perception, time_limit_s=args.time_limit,
                         check_top_k=args.check, drawn_scenes=args.drawn_scenes,
                         views=args.views)
    scenario = load(args)
    out = console()
    from planner.scenario.object_descriptions import identity_notes

    out.print(f"[bold]{scenario.name}[/bold]: {task_text(scenario)} "
              f"({scenario.source_path.name}, seed "
              f"{scenario.seed if args.seed is None else args.seed}; perception "
              f"{_perception_text(args.perception, scenario)}; executor {args.executor})")
    for note in identity_notes(scenario):
        out.print(f"[yellow]warning[/yellow]: {note}")
    if args.executor == "robot":
        build_reach_map_first(scenario.robot, scenario.scene.table, out)
    result = run_scenario(scenario, options)  # a bug: planner.cli says so in one line
    for line in _summary(result):
        out.print(line)
    if args.out is not None:
        files = write_report(result, args.out, yaw_samples=args.yaw_profile,
                             videos=args.videos)
        videos = sum(path.suffix == ".mp4" for path in files.pictures)
        out.print(f"wrote {files.json_path} and {files.html_path} "
                  f"({len(files.pictures) - videos} pictures, {videos} videos)")
        for note in files.notes:
            out.print(f"note: {note}")
    return EXIT_SUCCESS if result.succeeded else EXIT_FAILURE


def build_reach_map_first(robot: str, table, out) -> None:
    """Builds (once, with a progress bar) the robot's reach map for a table at a height no
    shipped or cached map serves, before the run needs it."""
    from robot.reach_map import cached_path, load_reach_map, reach_map_stored

    if reach_map_stored(robot, table):
        return
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn

    out.print(f"building the reach map of {robot} for a table top at {table.top_z_m:g} m "
              f"(once, about 15 minutes; kept in {cached_path(robot, table)})")
    with Progress(BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                  console=out) as progress:
        bar = progress.add_task("reach map", total=None)
        load_reach_map(robot, table, on_slice=lambda done, total: progress.update(
            bar, completed=done, total=total))


def _perception_text(perception: str, scenario) -> str:
    if scenario.perception.mode == "ground_truth":
        return "ORACLE: the true geometry and physics (perception.mode: ground_truth)"
    if perception == "oracle":
        return "ORACLE: renderer ids and true physics (--perception oracle)"
    return "the robot's own (auto segmentation, colour identity, estimated physics)"


def _summary(result) -> list[str]:
    from planner.reporting.report_json import stroke_text, strokes_evidence, time_summary

    lines = []
    refusals = list(result.refusals)

    def refused_until(step: int) -> None:  # in the order they happened
        while refusals and refusals[0][0] < step:
            done, why = refusals.pop(0)
            lines.append(f"after {done} actions, refused: {why}"
                         + ("" if why.endswith(STROKES_INSTEAD) else
                            "; replanning without it"))

    told = 0

    def learned_until(round_index: int) -> None:  # obstructions, before the actions they led to
        nonlocal told
        for planning_round in result.rounds[told:round_index + 1]:
            lines.extend(f"learned: {o.describe()}; the plan moves {o.obstacle} out of the "
                         "way first" for o in planning_round.task.obstructions)
        told = max(told, round_index + 1)

    for record in result.executions:
        refused_until(record.step)
        learned_until(record.round)
        secured = f"; {record.execution.fall}" if record.execution.fall else ""
        how = ""
        if getattr(record.execution, "arm", None):
            yaw = record.execution.yaw_rad
            how = (f" ({record.execution.arm} arm"
                   + (f", hand yaw {math.degrees(yaw):.0f}°" if yaw is not None else "") + ")")
        why = strokes_evidence(record)
        lines.append(f"action {record.step}: {record.action}{stroke_text(record)} by "
                     f"{record.execution.executor_text}{how}{secured} — "
                     + (f"{why}; " if why else "") + record.verdict)
    refused_until(len(result.executions) + 1)
    learned_until(len(result.rounds) - 1)
    colour = "green" if result.succeeded else "red"
    replans = f"{result.replans} replan{'' if result.replans == 1 else 's'}"
    by = {}
    for record in result.executions:
        by[record.execution.executor] = by.get(record.execution.executor, 0) + 1
    actors = ", ".join(f"{n} by the {'robot' if who == 'robot' else 'floating hand'}"
                       for who, n in sorted(by.items())) or "no action"
    lines.append(f"robot believed: {result.status.value}: {result.reason} "
                 f"({result.time_s:.1f} s, {replans} after execution; effects "
                 f"{result.effects_model}; {actors})")
    lines.append(time_summary(result))
    if result.score is not None:
        lines.append(f"[{colour}]scored: {result.outcome}[/{colour}] — {result.score.text}")
    return lines


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "run", help="perceive, plan, refine and execute a scenario's task in simulation",
        description=(
            "Builds the scenario's world with its robot and lets it settle, perceives it "
            "with its own RGB-D camera (auto segmentation, objects named by colour and size, "
            "physics estimated from priors), grounds the symbolic state, plans with "
            "pyperplan, chooses each push by sampling candidates and predicting their "
            "effects (thesis Algorithm 6, with backtracking and replanning), executes the "
            "pushes with the robot's push skill, planned in its model of the perceived "
            "scene and dry-run there first (a push it cannot do is forbidden and the run "
            "replans), and the lifts with its grasp skill (a lift the arms cannot do is "
            "forbidden and the run replans, e.g. handing a held object over), securing an "
            "object that may fall with the second hand when the plan says so (Algorithm 5, "
            "with the wrist force fall detector), perceives again and "
            "replans when the effects do not hold. A task with clear_table: true takes every "
            "object off the table in the safe order (thesis §5.1.1). The robot decides from "
            "what it senses; after the run a scorer judges the goal in the true world, and "
            "both are printed. Exit status 0 when the robot believed the goal reached and "
            "the scorer agrees, 1 otherwise (the reason is printed), 2 on bad input."
        ),
    )
    add_scenario_argument(parser, optional=True)
    parser.add_argument("--seed", type=int, default=None,
                        help="random seed (default: the scenario's seed)")
    parser.add_argument("--out", type=output_folder, default=None,
                        help="folder for report.json, report.html, the pictures and a video "
                        "of every action (action_K.mp4)")
    parser.add_argument("--no-videos", dest="videos", action="store_false",
                        help="--out: leave out the videos (their rendering takes about "
                        "0.3 s per second of action)")
    parser.add_argument("--yaw-profile", type=_yaw_samples, default=0, metavar="N",
                        help="--out: also draw Δq_min against the hand yaw for each arm for "
                        "the first robot push (thesis Fig. 5.8), planned again over N yaws "
                        "in [-90°, 90°] (37: every 5°, about half a minute more); default 0, "
                        "none")
    add_effects_arguments(parser)
    parser.add_argument("--model", type=Path, default=None,
                        help="weights for --effects learned (default: the shipped ones)")
    parser.add_argument("--samples", type=_samples, default=None,
                        help="push candidates per action (default: the scenario's "
                        "planner.samples_per_action)")
    parser.add_argument("--executor", choices=("robot", "hand"), default="robot",
                        help="who pushes: the robot's own arms (default; a push none of whose "
                        "candidates it can do is refused and the run replans without it), or "
                        "a floating hand (an ablation for prediction experiments: it pushes "
                        "anywhere, without dry runs; reports name it)")
    parser.add_argument("--perception", choices=("robot", "oracle"), default="robot",
                        help="the robot's own perception (default: auto segmentation, objects "
                        "named by colour and size, masses and frictions estimated from "
                        "priors), or the oracle ablation (the renderer's object ids and the "
                        "true physics; reports name it)")
    parser.add_argument("--time-limit", type=float, default=600.0, metavar="S",
                        help="wall-clock limit of the run in seconds (default: 600)")
    parser.set_defaults(func=run)
