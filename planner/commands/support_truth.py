"""`stacktamp support-truth`: ground-truth support by removal in simulation."""

import argparse
import json

from planner.commands.common import (
    add_scenario_argument,
    console,
    load,
    settle_line,
    support_table,
)
from robot.settle import build_and_settle
from robot.support_truth import REMOVAL, support_by_removal


def run(args: argparse.Namespace) -> int:
    scenario = load(args)
    world, data, result = build_and_settle(scenario.scene)
    graph = support_by_removal(world, data.qpos.copy())
    if args.json:
        print(json.dumps(graph.to_json()))
        return 0
    out = console()
    out.print(settle_line(result))
    out.print(support_table(graph, f"support by removal: {scenario.name}"))
    out.print(f"safe manipulation order: {' -> '.join(graph.safe_order())}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "support-truth", help="ground-truth support relations by removal in simulation",
        description=(
            "Settles the scene, then removes each object in turn and simulates "
            f"{REMOVAL.observe_s:g} s: every object that moves more than "
            f"{100 * REMOVAL.translation_m:g} cm or turns more than "
            f"{REMOVAL.rotation_rad * 57.29578:.0f} deg is supported by the removed one "
            "(thesis §3.4.1). Objects touching the table are supported by 'table'. Edges "
            "between objects that do not touch carry \"direct\": false."
        ),
    )
    add_scenario_argument(parser)
    parser.add_argument("--json", action="store_true",
                        help="print the support JSON of docs/DESIGN.md §4")
    parser.set_defaults(func=run)
