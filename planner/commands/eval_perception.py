"""`stacktamp eval perception`: type accuracy, centre and extent errors, fitting time,
auto-segmentation overlap and Henze–Zirkler normality on generated single-view scenes."""

import argparse
import dataclasses
import json
import sys

from perception.depth_noise import NOISE_MODES
from perception.errors import InputError
from perception.fitting.parameters import DEFAULT_FIT_PARAMETERS
from planner.commands.common import console
from planner.evaluation.perception_benchmark import PerceptionEvalConfig, evaluate_perception


def _format(stats: dict, key: str = "median", unit: str = "", digits: int = 2) -> str:
    if not stats.get("n"):
        return "n = 0"
    return f"{stats[key]:.{digits}f}{unit} (n = {stats['n']})"


def _rate(rate: dict) -> str:
    if not rate.get("n"):
        return "n = 0"
    return f"{100 * rate['rate']:.1f}% ({rate['count']}/{rate['n']})"


def report_rows(summary: dict, config: PerceptionEvalConfig) -> list[tuple[str, str, str]]:
    """(measure, value, target) rows of the summary, in the order of the issue."""
    hz = summary["henze_zirkler"]
    extent = summary["box_extent_error_cm"]
    spread = summary["box_extent_std_cm"]
    return [
        (f"most probable type correct (>= {config.min_points} points, oracle)",
         _rate(summary["type_accuracy"]), ">= 95%"),
        ("centre error, most probable type (cm)", _format(summary["centre_error_cm"]),
         "median <= 1.0"),
        ("centre error, true type (cm)", _format(summary["centre_error_true_type_cm"]), ""),
        ("box extent error, visible (cm)", _format(extent["visible"]), "median <= 1.5"),
        ("box extent error, hidden (cm)", _format(extent["hidden"]), ""),
        ("box extent std (fitted), visible (cm)", _format(spread["visible"], "mean", digits=3),
         ""),
        ("box extent std (fitted), hidden (cm)", _format(spread["hidden"], "mean", digits=3),
         "> visible"),
        ("fitting all objects of an 8-object scene (s)",
         _format(summary["fit_time_8_objects_s"], digits=3), "median <= 0.5"),
        ("auto segmentation per scene (s)", _format(summary["segmentation_time_s"], digits=3),
         ""),
        (f"auto IoU >= {config.iou_threshold}, scenes with touching objects",
         _rate(summary["auto_iou_touching_scenes"]), ">= 90%"),
        (f"auto IoU >= {config.iou_threshold}, all scenes", _rate(summary["auto_iou_all_scenes"]),
         ""),
        ("over-segmented objects", _rate(summary["over_segmented"]), ""),
        ("under-segmented objects", _rate(summary["under_segmented"]), ""),
        ("most probable type correct, auto segments", _rate(summary["auto_type_accuracy"]), ""),
        (f"named right by colour and size (auto segments, >= {config.min_points} points)",
         _rate(summary["identity_named"]), ">= 97%"),
        ("Henze–Zirkler HZ_β, mean ± std", f"{hz['statistic'].get('mean', float('nan')):.3f} ± "
         f"{hz['statistic'].get('std', float('nan')):.3f} (n = {hz['statistic']['n']})",
         "thesis: 0.957 ± 0.051"),
        ("Henze–Zirkler p value, mean ± std", f"{hz['p_value'].get('mean', float('nan')):.3f} ± "
         f"{hz['p_value'].get('std', float('nan')):.3f}", "thesis: 0.444 ± 0.294"),
        ("normality rejected at α = 0.05", _rate(hz["rejected_at_0.05"]), ""),
    ]


def run(args: argparse.Namespace) -> int:
    if args.scenes < 1:
        raise InputError(f"--scenes: expected an integer >= 1, got {args.scenes}")
    fit = DEFAULT_FIT_PARAMETERS
    if args.refine:
        fit = dataclasses.replace(fit, refine_hypotheses=True, refine_cylinder=True)
    config = PerceptionEvalConfig(scenes=args.scenes, seed=args.seed, noise=args.noise, fit=fit)

    def progress(done: int, total: int) -> None:
        if not args.json and sys.stderr.isatty():
            print(f"\rscene {done}/{total}", end="" if done < total else "\n", file=sys.stderr)

    result = evaluate_perception(config, progress)
    summary = result["summary"]
    if args.json:
        print(json.dumps({"config": {"scenes": args.scenes, "seed": args.seed,
                                     "noise": args.noise, "refine": args.refine},
                          "summary": summary}))
        return 0
    from rich.table import Table as RichTable

    table = RichTable(title=f"perception: {summary['scenes']} scenes, {summary['objects']} "
                      f"objects ({summary['scored_objects']} scored), {args.noise} noise, "
                      f"seed {args.seed}", title_justify="left")
    for column in ("measure", "value", "target"):
        table.add_column(column)
    for row in report_rows(summary, config):
        table.add_row(*row)
    out = console()
    out.print(table)
    out.print(f"type confusion (true → predicted): {summary['type_confusion']}")
    return 0


def register_eval(kinds: argparse._SubParsersAction) -> None:
    parser = kinds.add_parser(
        "perception", help="perception on generated single-view scenes",
        description=(
            "Generates table-top scenes (boxes, upright cylinders and spheres of household "
            "sizes; scene k has 1 + k mod 8 objects, some touching), settles them in MuJoCo, "
            "renders the head camera and scores oracle-segmented fitting and auto "
            "segmentation against the simulator's ground truth."
        ),
    )
    parser.add_argument("--scenes", type=int, default=48, help="number of scenes (default 48)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--noise", choices=NOISE_MODES, default="kinect")
    parser.add_argument("--refine", action="store_true",
                        help="refine every hypothesis by one least-squares step (LO-RANSAC; "
                        "FitParameters.refine_hypotheses and refine_cylinder) instead of the "
                        "thesis' minimal-sample hypotheses")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)
