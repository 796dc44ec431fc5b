"""`stacktamp eval support`: precision, recall, F1 and Brier score of the support strategies
(thesis §3.4, Tables 3.1, 3.2 and 3.4) on the generated benchmark or a KIT-SR folder."""

import argparse
import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table as RichTable

from perception.errors import InputError
from perception.parameters import SUPPORT
from perception.support import SINGLE_VIEW_NOISE as GROUND_TRUTH_NOISE
from planner.commands.common import (
    add_deterministic_fits_argument,
    add_views_argument,
    console,
    integer_at_least,
)
from planner.evaluation.support_benchmark.bootstrap import Difference, paired_bootstrap
from planner.evaluation.support_benchmark.evaluate import (
    STRATEGIES,
    EvalOptions,
    SceneResult,
    evaluate_scenes,
    generated_scene_folders,
    pooled,
    pooled_spa_added,
)
from planner.evaluation.support_benchmark.groups import GROUPS, KIT_SR_GROUPS, OSD_GROUP
from planner.evaluation.support_benchmark.kit_sr import scene_folders
from planner.evaluation.support_benchmark.metrics import PairCounts

DEFAULT_DATA = Path("data/support-benchmark")
CONVENTION = (
    "pairs (A, B): A the table or an object, B an object, A != B (n² pairs for n objects); "
    "truth: direct support edges (support.csv); claimed where P > 0.5; Brier: mean (P - truth)² "
    "over the pairs; pooled over all pairs of the scenes of a row"
)


def _number(value: float) -> str:
    return "–" if math.isnan(value) else f"{value:.3f}"


def _parts(results: list[SceneResult], kit_sr: bool) -> dict[str, tuple[str, ...] | None]:
    if kit_sr:
        return {"KIT-SR": None}
    parts: dict[str, tuple[str, ...] | None] = {}
    if any(r.group != OSD_GROUP.slug for r in results):
        parts["KIT-SR-like (six groups)"] = tuple(g.slug for g in KIT_SR_GROUPS)
    if any(r.group == OSD_GROUP.slug for r in results):
        parts["OSD-like (2-16 objects)"] = (OSD_GROUP.slug,)
    return parts


def _groups(results: list[SceneResult]) -> list[str]:
    order = [g.slug for g in GROUPS] + ["all"]
    present = {r.group for r in results}
    return [g for g in order if g in present]


def overall_table(name: str, totals: dict[str, PairCounts], scenes: int) -> RichTable:
    """Thesis Table 3.4: one row per strategy."""
    table = RichTable(title=f"{name}: {scenes} scenes (cf. thesis Table 3.4)",
                      title_justify="left")
    for column in ("strategy", "precision", "recall", "F1", "Brier", "edges", "claimed"):
        table.add_column(column, justify="left" if column == "strategy" else "right")
    for strategy, counts in totals.items():
        table.add_row(strategy, _number(counts.precision), _number(counts.recall),
                      _number(counts.f1), _number(counts.brier),
                      str(counts.true_positives + counts.false_negatives),
                      str(counts.true_positives + counts.false_positives))
    return table


def _precision_recall(results: list[SceneResult], groups: tuple[str, ...],
                      strategy: str) -> tuple[float, float]:
    """Pooled precision and recall of one group, or the means of the groups' values (the
    thesis's "Mean" row) for several."""
    if len(groups) == 1:
        counts = pooled(results, groups).get(strategy, PairCounts())
        return counts.precision, counts.recall
    values = [_precision_recall(results, (g,), strategy) for g in groups]
    return _mean([v[0] for v in values]), _mean([v[1] for v in values])


def _mean(values: list[float]) -> float:
    finite = [v for v in values if not math.isnan(v)]
    return sum(finite) / len(finite) if finite else float("nan")


def _rows(results: list[SceneResult]) -> list[tuple[str, tuple[str, ...]]]:
    """Table rows: each group, with the mean of the KIT-SR(-like) groups after them."""
    groups = _groups(results)
    kit = [g for g in groups if g != OSD_GROUP.slug]
    rows = [(g, (g,)) for g in kit]
    if len(kit) > 1:
        rows.append(("mean of groups", tuple(kit)))
    return rows + [(g, (g,)) for g in groups if g == OSD_GROUP.slug]


def group_table(results: list[SceneResult], strategies: list[str], title: str,
                baseline: dict[str, str] | None = None) -> RichTable:
    """Thesis Tables 3.1 / 3.2: precision and recall per group; with `baseline` (strategy →
    the same strategy without SPA) the change is shown in parentheses."""
    table = RichTable(title=title, title_justify="left")
    table.add_column("group")
    table.add_column("scenes", justify="right")
    for strategy in strategies:
        table.add_column(f"{strategy} P", justify="right")
        table.add_column(f"{strategy} R", justify="right")
    for label, groups in _rows(results):
        scenes = sum(1 for r in results if r.group in groups)
        cells = [label, str(scenes)]
        for strategy in strategies:
            values = _precision_recall(results, groups, strategy)
            before = _precision_recall(results, groups, baseline[strategy]) if baseline else None
            for index, value in enumerate(values):
                text = "–" if math.isnan(value) else f"{value:.2f}"
                if before is not None and not math.isnan(value) and not math.isnan(
                        before[index]):
                    text += f" ({value - before[index]:+.2f})"
                cells.append(text)
        table.add_row(*cells)
    return table


def f1_brier_table(results: list[SceneResult], strategies: list[str]) -> RichTable:
    table = RichTable(title="F1 / Brier score per group (pooled pairs)", title_justify="left")
    table.add_column("group")
    for strategy in strategies:
        table.add_column(strategy, justify="right")
    for group in _groups(results):
        totals = pooled(results, (group,))
        table.add_row(group, *(f"{_number(totals[s].f1)}/{_number(totals[s].brier)}"
                               for s in strategies))
    return table


def report_json(results: list[SceneResult], options: EvalOptions, source: str,
                kit_sr: bool) -> dict:
    parts = _parts(results, kit_sr)
    return {
        "source": source, "layout": "kit-sr" if kit_sr else "generated",
        "geometry": "perceived" if options.perceive or kit_sr else "ground-truth",
        "noise": options.noise, "resting": options.resting,
        "raise_hidden_tops": options.raise_hidden_tops,
        "extend_hidden_sides": options.extend_hidden_sides,
        "check_types": options.check_types,
        "one_face_boxes": options.one_face_boxes,
        "centre_of_mass_margin_m": options.centre_of_mass_margin_m,
        "holders_beyond_tipping_line": options.holders_beyond_tipping_line,
        "deterministic_fits": options.deterministic_fits if options.perceive or kit_sr
        else None,
        "samples": options.samples, "draws": options.draws if options.perceive else 1,
        "views": options.views,
        "second_looks": sum(r.looked_again for r in results),
        "convention": CONVENTION,
        "scenes": len(results), "objects": sum(r.objects for r in results),
        "unperceived": sorted(f"{r.group}/{r.scene}/{name}" for r in results
                              for name in r.unperceived),
        "parts": {name: {s: c.to_json() for s, c in pooled(results, groups).items()}
                  for name, groups in parts.items()},
        "differences": {name: {pair: {"f1": f1.to_json(), "brier": brier.to_json()}
                               for pair, (f1, brier) in _differences(results, groups).items()}
                        for name, groups in parts.items()},
        "spa_added": {name: {s: added.to_json()
                             for s, added in pooled_spa_added(results, groups).items()}
                      for name, groups in parts.items()},
        "groups": {group: {s: c.to_json() for s, c in pooled(results, (group,)).items()}
                   for group in _groups(results)},
        "mistakes": [
            {"group": r.group, "scene": r.scene, "strategy": strategy,
             "draw": m.draw, "supporter": m.supporter, "supported": m.supported,
             "p": round(m.probability, 4), "truth": m.truth}
            for r in results for strategy, mistakes in r.mistakes.items() for m in mistakes
        ],
    }


def run(args: argparse.Namespace) -> int:
    # Long by design: a command's argument checks, then the evaluation, then its
    # report; each part is a few lines of the same command.
    if args.kit_sr is not None and args.data is not None:
        raise InputError("give either --data (generated benchmark) or --kit-sr, not both")
    strategies = tuple(dict.fromkeys(args.strategies or STRATEGIES))
    options = EvalOptions(strategies=strategies, perceive=args.perceive, noise=args.noise,
                          samples=args.samples, ground_truth_noise=GROUND_TRUTH_NOISE,
                          resting=not args.no_resting,
                          raise_hidden_tops=not args.no_raise_tops,
                          extend_hidden_sides=not args.no_hidden_sides,
                          check_types=not args.no_type_check,
                          one_face_boxes=not args.no_one_face_boxes,
                          centre_of_mass_margin_m=None if args.spa_as_printed else
                          args.com_margin,
                          holders_beyond_tipping_line=not (args.spa_as_printed
                                                           or args.all_holders),
                          deterministic_fits=args.deterministic_fits, draws=args.draws,
                          table_label=args.table_label, unit=args.unit, views=args.views)
    kit_sr = args.kit_sr is not None
    if args.views > 1 and (kit_sr or not args.perceive):
        raise InputError("--views 2 needs --perceive on a generated benchmark (--data): a "
                         "second look renders the scene again")
    roots = [args.kit_sr] if kit_sr else (args.data or [DEFAULT_DATA])
    folders = [folder for root in roots
               for folder in (scene_folders(root) if kit_sr else generated_scene_folders(root))]
    source = ", ".join(str(root) for root in roots)
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
               TextColumn("scenes"), TimeRemainingColumn())
    with Progress(*columns, console=Console(stderr=True), disable=args.quiet or args.json,
                  transient=True) as progress:
        task = progress.add_task("support evaluation", total=len(folders))
        results = evaluate_scenes(folders, options, kit_sr, args.workers,
                                  on_scene=lambda _result: progress.advance(task))
    if len(roots) > 1:  # scene names of several sets: <set>/<scene>
        results = [replace(r, scene=f"{folder.parent.parent.name}/{r.scene}")
                   for r, folder in zip(results, folders, strict=True)]
    if args.json:
        print(json.dumps(report_json(results, options, str(source), kit_sr)))
        return 0
    out = console()
    geometry = ("perceived geometry (KIT-SR point clouds, RANSAC fitting)" if kit_sr else
                "perceived geometry (head camera, "
                f"{options.noise or 'scenario'} depth noise, oracle segmentation, fitting"
                f"{', resting prior' if options.resting else ', no resting prior'}"
                f"{'' if not options.resting or options.raise_hidden_tops else ' (bottoms only)'})"
                if options.perceive else "ground-truth geometry (prob: with fitting-like noise)")
    unperceived = sum(len(r.unperceived) for r in results)
    draws = f", {options.draws} perceptions of each scene pooled" if options.draws > 1 else ""
    out.print(f"{source}: {len(results)} scenes, {sum(r.objects for r in results)} objects, "
              f"{geometry}{draws}; {unperceived} objects not perceived"
              + (" (summed over the perceptions)" if draws else ""))
    margin = options.centre_of_mass_margin_m
    out.print("SPA: top-down edges where r_s < r_s,min" + (
        "" if margin is None else
        f", except where the centre of mass lies {margin} m or more inside the support polygon")
        + (", from the objects beyond the tipping line" if options.holders_beyond_tipping_line
           else ", from every object on it")
        + (" (Algorithm 2 as printed)" if margin is None
           and not options.holders_beyond_tipping_line else ""))
    if options.views > 1:
        looks = sum(r.looked_again for r in results)
        out.print(f"second look (the robot's best reachable view of what is in doubt) in "
                  f"{looks} of {sum(r.draws for r in results)} perceptions")
    if options.perceive or kit_sr:
        out.print("deterministic strategies on " + (
            "classic RANSAC fits (the most inliers)" if options.max_inlier
            else "the mean of the probabilistic fits"))
    out.print(f"convention: {CONVENTION}")
    for name, groups in _parts(results, kit_sr).items():
        selected = [r for r in results if groups is None or r.group in groups]
        out.print(overall_table(name, pooled(selected), len(selected)))
    no_spa = [s for s in ("a0", "a10n", "a10s") if s in strategies]
    with_spa = [s for s in ("a0+spa", "a10n+spa", "a10s+spa") if s in strategies]
    if no_spa:
        out.print(group_table(results, no_spa, "precision / recall per group, vertical-plane "
                              "strategies (cf. thesis Table 3.1)"))
    if with_spa:
        baseline = {s: s.removesuffix("+spa") for s in with_spa}
        shown = baseline if all(b in strategies for b in baseline.values()) else None
        out.print(group_table(results, with_spa, "with support polygon analysis (cf. thesis "
                              "Table 3.2; change from Table 3.1 in parentheses)", shown))
        for name, groups in _parts(results, kit_sr).items():
            added = pooled_spa_added(results, groups)
            if added:
                out.print(f"{name}, edges SPA adds: " + "; ".join(
                    f"{s} {n.true} true, {n.false} false (to objects given no supporter: "
                    f"{n.true_to_unsupported} true, {n.false_to_unsupported} false)"
                    for s, n in added.items()))
    out.print(f1_brier_table(results, list(strategies)))
    for name, groups in _parts(results, kit_sr).items():
        differences = _differences(results, groups)
        if differences:
            out.print(bootstrap_table(name, differences))
    return 0


ORDERING = (("prob", "a10n+spa"), ("a10n+spa", "a10n"))
"""The thesis's ordering (Table 3.4), as the pairs of strategies whose difference is shown."""


def _differences(results: list[SceneResult], groups: tuple[str, ...] | None
                 ) -> dict[str, tuple[Difference, Difference]]:
    """ΔF1 and ΔBrier of each ordered pair of `ORDERING` that was scored, with a paired
    bootstrap interval over the scenes of `groups` (2000 resamples, seed 0)."""
    selected = [r for r in results if groups is None or r.group in groups]
    return {f"{a} - {b}": paired_bootstrap([r.counts[a] for r in selected],
                                           [r.counts[b] for r in selected],
                                           np.random.default_rng(0))
            for a, b in ORDERING if selected and a in selected[0].counts
            and b in selected[0].counts}


def bootstrap_table(name: str, differences: dict[str, tuple[Difference, Difference]]
                    ) -> RichTable:
    table = RichTable(title=f"{name}: differences, 95 % paired bootstrap over scenes "
                      "(the thesis's ordering wants ΔF1 > 0, ΔBrier < 0)")
    for column in ("pair", "ΔF1", "interval", "ΔBrier", "interval"):
        table.add_column(column)
    for pair, (f1, brier) in differences.items():
        table.add_row(pair, f"{f1.observed:+.4f}", f"[{f1.low:+.4f}, {f1.high:+.4f}]",
                      f"{brier.observed:+.4f}", f"[{brier.low:+.4f}, {brier.high:+.4f}]")
    return table


def _margin(text: str) -> float | None:
    if text.strip().lower() == "none":
        return None
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a length in metres or 'none', got "
                                         f"{text!r}") from None


def register_eval(kinds: argparse._SubParsersAction) -> None:
    parser = kinds.add_parser(
        "support", help="support relation extraction: precision, recall, F1, Brier",
        description=(
            "Scores every support strategy on the scenes of `stacktamp datagen support` "
            "(or a folder in the KIT-SR layout) against the ground truth: precision, recall "
            "and F1 of the edges with P > 0.5 and the Brier score over all ordered pairs "
            "(thesis eq. 3.8, §3.4.2), per complexity group and pooled. " + CONVENTION + "."
        ),
    )
    parser.add_argument("--data", type=Path, nargs="+", default=None, metavar="DIR",
                        help=f"generated benchmark folder(s), pooled (default: {DEFAULT_DATA})")
    parser.add_argument("--kit-sr", type=Path, default=None, metavar="DIR",
                        help="a folder in the KIT-SR layout instead: one folder per scene "
                        "(00-59 give the groups) with labeled.pcd (x y z label, ascii or "
                        "binary) and support.csv (source,target labels)")
    parser.add_argument("--perceive", action="store_true",
                        help="perceived geometry: head camera, depth noise, oracle "
                        "segmentation, RANSAC fitting (as `stacktamp support --perceive`)")
    parser.add_argument("--noise", choices=("none", "kinect"), default=None,
                        help="depth noise for --perceive (default: each scenario's)")
    parser.add_argument("--no-resting", action="store_true",
                        help="ablation: keep single-view fits whose bottom is hidden as "
                        "fitted (no resting prior)")
    parser.add_argument("--no-raise-tops", action="store_true",
                        help="ablation: rest hidden bottoms only, do not raise the hidden top "
                        "of a fit under a still-floating fit")
    parser.add_argument("--no-hidden-sides", action="store_true",
                        help="ablation: keep the horizontal extents of box fits as fitted, "
                        "do not extend hidden sides into space the camera did not see as free")
    parser.add_argument("--no-type-check", action="store_true",
                        help="ablation: keep every fitted primitive type, also those whose "
                        "mean primitive fills space the camera saw as free or the table")
    parser.add_argument("--no-one-face-boxes", action="store_true",
                        help="ablation: no box hypotheses from a single visible face where "
                        "the two-face construction finds none (the box type drops out there)")
    parser.add_argument("--com-margin", type=_margin, default=SUPPORT.centre_of_mass_margin_m,
                        metavar="M", help="SPA: drop a top-down edge when the supported "
                        "object's centre lies this deep (metres) inside its support polygon; "
                        "'none': Algorithm 2 as printed in the thesis (default: "
                        f"{SUPPORT.centre_of_mass_margin_m})")
    parser.add_argument("--all-holders", action="store_true",
                        help="SPA: every object on a supported object that may tip gets the "
                        "top-down edge, as Algorithm 2, also those on the side it tips to "
                        "(default: only those beyond the tipping line)")
    parser.add_argument("--spa-as-printed", action="store_true",
                        help="SPA exactly as thesis Algorithm 2 (--com-margin none and "
                        "--all-holders)")
    add_deterministic_fits_argument(parser)
    parser.add_argument("--strategies", nargs="+", choices=STRATEGIES, default=None,
                        metavar="S", help=f"strategies to score (default: all of "
                        f"{', '.join(STRATEGIES)})")
    parser.add_argument("--draws", type=integer_at_least(1), default=1, metavar="R",
                        help="--perceive: perceive each scene R times (camera noise, fitting "
                        "and Monte-Carlo seeds; draw 0 is `stacktamp support --perceive`'s) "
                        "and pool the pairs, for differences smaller than one draw's noise "
                        "(default 1)")
    parser.add_argument("--samples", type=int, default=None, metavar="M",
                        help="Monte-Carlo samples for prob (default: the scenario's, 100)")
    add_views_argument(parser)
    parser.add_argument("--workers", type=int, default=1, metavar="W",
                        help="local worker processes (default 1)")
    parser.add_argument("--table-label", type=int, default=None, metavar="L",
                        help="--kit-sr: label of the table (default: the label spanning the "
                        "largest x-y area)")
    parser.add_argument("--unit", choices=("auto", "m", "mm"), default="auto",
                        help="--kit-sr: point coordinates' unit (default auto: mm when the "
                        "median point distance from the origin exceeds 20)")
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)
