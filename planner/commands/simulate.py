"""`stacktamp simulate`: executes each push of a JSONL file in MuJoCo."""

import argparse
from pathlib import Path

from planner.commands.common import output_file
from prediction.push.jsonl import read_pushes, result_line, write_result_lines
from prediction.push.simulate import simulate_push
from prediction.push.trajectory import PUSH_MOTION


def run(args: argparse.Namespace) -> int:
    cases = list(read_pushes(args.pushes))  # validate every line before simulating any
    lines = [result_line(case.scene, simulate_push(case.scene, case.action).qpos_after)
             for case in cases]
    write_result_lines(lines, args.output)
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "simulate", help="execute pushes (JSONL) in MuJoCo and print the resulting poses",
        description=(
            "Each line holds objects and a push {direction: [dx, dy, 0], end: [x, y, z]} "
            "(docs/DESIGN.md §4). A floating ARMAR-6 hand starts "
            f"{100 * PUSH_MOTION.approach_m:g} cm before the first object on its way, pushes "
            f"along the direction at {100 * PUSH_MOTION.push_speed_m_s:g} cm/s until its palm "
            "is at the endpoint, withdraws, and the objects settle. Output: one line "
            '{"objects": [{"name", "pos", "quat"}]} per push, objects in input order.'
        ),
    )
    parser.add_argument("pushes", type=Path, metavar="PUSHES.jsonl", help="pushes, one per line")
    parser.add_argument("-o", "--output", type=output_file, metavar="OUT.jsonl",
                        help="write the results here instead of to standard output")
    parser.set_defaults(func=run)
