"""`stacktamp eval push-physics`: the learned push model against MuJoCo (issue 20 items 3, 5).

On held-out pushes of a push data set (the test split, by scene, as training cuts it;
`--all-scenes` for a set the model never saw), per object, position error (cm) and
orientation error (°) of:

  learned               the graph network, one pass per push
  learned, rolled out   the same, chained in 5 cm steps as the planner uses it
  mujoco, estimated     MuJoCo with the parameters a robot estimates (prior median mass
                        for the shape and size, mean friction)
  mujoco, true          MuJoCo with the true masses and frictions: an oracle
  no motion             nothing moves (its error is the motion in the data)

with the wall time per 1000 pushes, for all objects, boxes, cylinders, table-only scenes
and scenes with a pile. Use a `--profile mixed` data set: its true parameters are drawn
from the perception's priors. With --perturbed, the pushes are also simulated under
perturbed physics (time step, solver, contact softness, friction cone, hand speed) and the
learned model's error against each is reported (the thesis's "Real" row, here in
simulation). Results go to docs/benchmarks.md ("Push prediction").
"""

import argparse
import json
from pathlib import Path

from rich.table import Table as RichTable

from perception.errors import InputError
from planner.commands.common import console, integer_at_least
from prediction.shipped import DEFAULT_WEIGHTS

GROUP_COLUMNS = ("all", "boxes", "cylinders", "table only", "piles")


def _cell(summary: dict) -> str:
    if not summary["objects"]:
        return "–"
    return f"{summary['position_cm_mean']:.2f} / {summary['orientation_deg_mean']:.1f}"


def _comparison_table(result: dict) -> RichTable:
    table = RichTable(title=f"Predictors of the recorded outcome: {result['pushes']} held-out "
                      f"pushes ({result['piles']} with a pile), mean error per object, "
                      "cm / °",
                      title_justify="left")
    for column in ("predictor", "s / 1000 pushes", *GROUP_COLUMNS):
        table.add_column(column, justify="left" if column == "predictor" else "right")
    for name, row in result["predictors"].items():
        table.add_row(name, f"{row['s_per_1000']:.2f}" if name != "no motion" else "–",
                      *(_cell(row[g]) for g in GROUP_COLUMNS))
    return table


def _robustness_table(result: dict) -> RichTable:
    table = RichTable(title="The learned model under perturbed physics (its prediction is "
                      "the same; the outcome changes), cm / °", title_justify="left")
    for column in ("physics", "learned", "× nominal", "MuJoCo nominal against it"):
        table.add_column(column, justify="left" if column == "physics" else "right")
    for name, row in result["perturbations"].items():
        table.add_row(name, _cell(row["learned"]), f"{row['learned_position_ratio']:.2f}",
                      _cell(row["mujoco_nominal"]))
    return table


def run(args: argparse.Namespace) -> int:
    if not args.data.is_dir():
        raise InputError(f"{args.data}: no such data set folder")
    if not args.model.is_file():
        raise InputError(f"--model {args.model}: no such weights file")
    import torch

    from prediction.push.comparison import compare_predictors

    torch.set_num_threads(args.threads)
    result = {"comparison": compare_predictors(args.data, args.model, args.pushes, args.seed,
                                               test_split=not args.all_scenes)}
    if args.perturbed:
        from prediction.push.robustness import robustness

        result["robustness"] = robustness(args.data, args.model, args.pushes, args.seed,
                                          test_split=not args.all_scenes)
    if args.json:
        print(json.dumps(result))
        return 0
    out = console()
    out.print(_comparison_table(result["comparison"]))
    if args.perturbed:
        out.print(_robustness_table(result["robustness"]))
    return 0


def register_eval(kinds: argparse._SubParsersAction) -> None:
    parser = kinds.add_parser(
        "push-physics", help="the learned push model against MuJoCo with estimated and true "
        "parameters, and under perturbed physics",
        description=__doc__.split("\n\n", 1)[1],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--data", type=Path, required=True, metavar="DIR",
                        help="a `stacktamp datagen push --profile mixed` folder")
    parser.add_argument("--model", type=Path, default=DEFAULT_WEIGHTS, metavar="PATH",
                        help="weights file (default: the shipped prediction/weights/push_gnn.pt)")
    parser.add_argument("--pushes", type=integer_at_least(1), default=500, metavar="N",
                        help="held-out pushes to compare on (default 500)")
    parser.add_argument("--all-scenes", action="store_true",
                        help="draw from every scene, not the test split (a set the model "
                        "never saw)")
    parser.add_argument("--perturbed", action="store_true",
                        help="also the robustness table under perturbed physics")
    parser.add_argument("--seed", type=int, default=0, metavar="S",
                        help="which pushes are drawn (default 0)")
    parser.add_argument("--threads", type=integer_at_least(1), default=1, metavar="N",
                        help="torch threads (default 1: the times are per core)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)
