"""`stacktamp eval ...`: evaluation tables; one module per topic registers a sub-subcommand."""

import argparse
import importlib

# Each module defines `register_eval(kinds)`, adding its parser to `stacktamp eval`.
EVAL_MODULES: tuple[str, ...] = ("planner.commands.eval_push", "planner.commands.eval_perception",
                                 "planner.commands.eval_support", "planner.commands.eval_bag",
                                 "planner.commands.eval_robot_push",
                                 "planner.commands.eval_push_physics")


def register(subparsers: argparse._SubParsersAction) -> None:
    if not EVAL_MODULES:
        return
    parser = subparsers.add_parser(
        "eval", help="evaluation tables (support, perception, push, ...)",
        description="Evaluation protocols of docs/DESIGN.md §5; results go to docs/benchmarks.md.",
    )
    kinds = parser.add_subparsers(title="evaluations", metavar="WHAT", required=True)
    for module_name in EVAL_MODULES:
        importlib.import_module(module_name).register_eval(kinds)
