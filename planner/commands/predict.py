"""`stacktamp predict`: the push graph network's prediction for each push of a JSONL file."""

import argparse
from pathlib import Path

import numpy as np

from planner.commands.common import integer_at_least, output_file
from prediction.shipped import DEFAULT_WEIGHTS


def run(args: argparse.Namespace) -> int:
    import torch

    from prediction.push.jsonl import read_pushes, result_line, write_result_lines
    from prediction.push.predictor import PushPredictor

    torch.set_num_threads(args.threads)
    cases = list(read_pushes(args.pushes))  # validate every line before predicting any
    predictor = PushPredictor.load(args.model)
    poses = predictor.predict_each([case.scene for case in cases],
                                   [(case.action.direction, case.action.end_m) for case in cases])
    lines = [result_line(case.scene, np.concatenate([positions, quats], axis=1))
             for case, (positions, quats) in zip(cases, poses, strict=True)]
    write_result_lines(lines, args.output)
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "predict", help="predict pushes (JSONL) with the push graph network",
        description=(
            "Same input as `stacktamp simulate` (docs/DESIGN.md §4: objects and a push {direction, "
            "end} per line) and the same output lines {\"objects\": [{\"name\", \"pos\", "
            "\"quat\"}]}, predicted by the action-centric graph network (thesis §4.1) "
            "instead of simulated. Trained on upright boxes; cylinders and spheres are "
            "treated as their bounding boxes."
        ),
    )
    parser.add_argument("pushes", type=Path, metavar="PUSHES.jsonl", help="pushes, one per line")
    parser.add_argument("--model", type=Path, default=DEFAULT_WEIGHTS, metavar="PATH",
                        help="weights file (default: the shipped prediction/weights/push_gnn.pt)")
    parser.add_argument("-o", "--output", type=output_file, metavar="OUT.jsonl",
                        help="write the results here instead of to standard output")
    parser.add_argument("--threads", type=integer_at_least(1), default=1, metavar="N",
                        help="torch CPU threads (default 1: on a CPU shared with other jobs, "
                        "two threads that wait for each other stall)")
    parser.set_defaults(func=run)
