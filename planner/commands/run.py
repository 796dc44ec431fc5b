"""`stacktamp run`: the whole pipeline on a scenario (docs/DESIGN.md §4), with a report."""

import argparse
from pathlib import Path

from planner.commands.common import (
    add_scenario_argument,
    console,
    integer_at_least,
    load,
    output_folder,
)
from planner.effect_models import EFFECT_MODELS, resolve_effects
from planner.scenario import task_text

EXIT_SUCCESS = 0
EXIT_FAILURE = 1


def add_effects_arguments(parser: argparse.ArgumentParser) -> None:
    """--effects, --check and --drawn-scenes, shared by `run` and `bench run`."""
    parser.add_argument("--effects", choices=EFFECT_MODELS, default="auto",
                        help="effect model for refinement: the learned push predictor "
                        "(learned), MuJoCo physics (simulated), or auto (default): learned "
                        "when every object rests on the table, as in its training scenes, "
                        "else simulated")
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


_count = integer_at_least(0)
_samples = integer_at_least(1)


def run(args: argparse.Namespace) -> int:
    from planner.executive import RunOptions, run_scenario
    from planner.report import write_report

    options = RunOptions(seed=args.seed, effects=args.effects, model_path=args.model,
                         samples_per_action=args.samples, executor=args.executor,
                         time_limit_s=args.time_limit, check_top_k=args.check,
                         drawn_scenes=args.drawn_scenes)
    scenario = load(args)
    out = console()
    effects, why = resolve_effects(args.effects, scenario.scene)
    out.print(f"[bold]{scenario.name}[/bold]: {task_text(scenario)} "
              f"({scenario.source_path.name}, seed "
              f"{scenario.seed if args.seed is None else args.seed}, effects {effects}"
              f"{'' if why == 'as asked' else ' (' + why + ')'})")
    result = run_scenario(scenario, options)  # a bug: planner.cli says so in one line
    for line in _summary(result):
        out.print(line)
    if args.out is not None:
        files = write_report(result, args.out)
        out.print(f"wrote {files.json_path} and {files.html_path} "
                  f"({len(files.pictures)} pictures)")
        for note in files.notes:
            out.print(f"note: {note}")
    return EXIT_SUCCESS if result.succeeded else EXIT_FAILURE


def _summary(result) -> list[str]:
    lines = []
    refusals = list(result.refusals)

    def refused_until(step: int) -> None:  # in the order they happened
        while refusals and refusals[0][0] < step:
            done, why = refusals.pop(0)
            lines.append(f"after {done} actions, refused: {why}; replanning without it")

    for record in result.executions:
        refused_until(record.step)
        secured = f"; {record.execution.fall}" if record.execution.fall else ""
        lines.append(f"action {record.step}: {record.action} by "
                     f"{record.execution.executor_text}{secured} — {record.verdict}")
    refused_until(len(result.executions) + 1)
    colour = "green" if result.succeeded else "red"
    replans = f"{result.replans} replan{'' if result.replans == 1 else 's'}"
    lines.append(f"[{colour}]{result.status.value}[/{colour}]: {result.reason} "
                 f"({result.time_s:.1f} s, {replans} after execution)")
    return lines


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "run", help="perceive, plan, refine and execute a scenario's task in simulation",
        description=(
            "Builds the scenario's world with its robot and lets it settle, perceives it "
            "(perception.mode), grounds the symbolic state, plans with pyperplan, chooses "
            "each push by sampling candidates and predicting their effects (thesis Algorithm "
            "6, with backtracking and replanning), executes the pushes with the robot's push "
            "skill (or a floating hand where no arm reaches or the robot's dry run of its "
            "push fails) and the lifts with its grasp skill (a lift the arms cannot do is "
            "forbidden and the run replans, e.g. handing a held object over), securing an "
            "object that may fall with the second hand when the plan says so (Algorithm 5, "
            "with the wrist force fall detector), perceives again and "
            "replans when the effects do not hold. A task with clear_table: true takes every "
            "object off the table in the safe order (thesis §5.1.1). Exit status 0 when the "
            "goal holds in the simulated world at the end, 1 when the run fails (the reason "
            "is printed), 2 on bad input."
        ),
    )
    add_scenario_argument(parser, optional=True)
    parser.add_argument("--seed", type=int, default=None,
                        help="random seed (default: the scenario's seed)")
    parser.add_argument("--out", type=output_folder, default=None,
                        help="folder for report.json, report.html and the pictures")
    add_effects_arguments(parser)
    parser.add_argument("--model", type=Path, default=None,
                        help="weights for --effects learned (default: the shipped ones)")
    parser.add_argument("--samples", type=_samples, default=None,
                        help="push candidates per action (default: the scenario's "
                        "planner.samples_per_action)")
    parser.add_argument("--executor", choices=("auto", "robot", "hand"), default="auto",
                        help="who pushes: the robot's push skill where an arm reaches, else "
                        "the floating hand (auto, default; a push the robot reaches but "
                        "refuses after --drawn-scenes is not handed over: the run replans "
                        "without it); the robot only; the hand only (no dry runs)")
    parser.add_argument("--time-limit", type=float, default=600.0, metavar="S",
                        help="wall-clock limit of the run in seconds (default: 600)")
    parser.set_defaults(func=run)
