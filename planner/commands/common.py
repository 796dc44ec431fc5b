"""Helpers shared by the subcommands: argument types and printed summaries."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from rich.console import Console
from rich.table import Table as RichTable

from planner.scenario.loading import DEFAULT_SCENARIO, Scenario, load_scenario

if TYPE_CHECKING:  # not at run time: each command's help imports this module, not MuJoCo
    from perception.scene import Scene
    from perception.support_graph import SupportGraph
    from robot.settle import SettleResult


def add_scenario_argument(parser: argparse.ArgumentParser, optional: bool = False) -> None:
    if optional:
        parser.add_argument("scenario", nargs="?", type=Path, default=DEFAULT_SCENARIO,
                            help=f"scenario YAML file (default: {DEFAULT_SCENARIO.name})")
    else:
        parser.add_argument("scenario", type=Path, help="scenario YAML file (see scenarios/)")


def object_count_range(text: str) -> tuple[int, int]:
    """argparse type for `--objects MIN-MAX` (or `N`): a range of object counts."""
    low, _, high = text.partition("-")
    try:
        bounds = (int(low), int(high or low))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected MIN-MAX or N, got {text!r}") from None
    if bounds[0] < 1 or bounds[1] < bounds[0]:
        raise argparse.ArgumentTypeError(f"expected 1 <= MIN <= MAX, got {text!r}")
    return bounds


def load(args: argparse.Namespace) -> Scenario:
    return load_scenario(args.scenario)


def objects_table(scene: Scene, title: str) -> RichTable:
    table = RichTable(title=title, title_justify="left")
    for column in ("object", "shape", "size (m)", "mass (kg)", "x (m)", "y (m)", "z (m)",
                   "yaw (°)"):
        table.add_column(column, justify="left" if column in ("object", "shape") else "right")
    for obj in scene.objects:
        x, y, z = obj.pose.position_m
        table.add_row(
            obj.name, obj.primitive.shape,
            "×".join(f"{s:g}" for s in obj.primitive.to_size_list()),
            f"{obj.mass_kg:.3f}", f"{x:.3f}", f"{y:.3f}", f"{z:.3f}",
            f"{round(float(np.degrees(obj.pose.yaw_rad)), 1) + 0.0:.1f}",
        )
    return table


def support_table(graph: SupportGraph, title: str) -> RichTable:
    table = RichTable(title=title, title_justify="left")
    for column in ("supporter", "supported", "p", "kind", "touching"):
        table.add_column(column)
    for edge in graph.edges:
        table.add_row(edge.supporter, edge.supported, f"{edge.probability:.2f}", str(edge.kind),
                      "yes" if edge.direct else "no (through other objects)")
    return table


def settle_line(result: SettleResult) -> str:
    if result.at_rest:
        return f"settled: all objects at rest after {result.time_s:.2f} s of simulation"
    return (f"settled: NOT at rest after {result.time_s:.2f} s; still moving: "
            f"{', '.join(result.moving)}")


def console() -> Console:
    # Piped output (CI logs, files) gets 120 columns instead of rich's 80, so tables fit.
    return Console(highlight=False, width=None if sys.stdout.isatty() else 120)


def integer_at_least(minimum: int):
    """An argparse type: an integer >= `minimum`."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer >= {minimum}, found "
                                             f"{text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"expected an integer >= {minimum}, found {value}")
        return value
    return parse


def _not_a_folder(path: Path) -> bool:
    """Whether a folder cannot be made or used at `path`: something that is not a folder is
    there (a file, or a link to nothing)."""
    return (path.exists() or path.is_symlink()) and not path.is_dir()


def _file_on_the_way(path: Path) -> Path | None:
    """The first of `path`'s parents where no folder can be (see `_not_a_folder`)."""
    for parent in reversed(path.parents):
        if _not_a_folder(parent):
            return parent
    return None


def output_folder(text: str) -> Path:
    """An argparse type: a folder to write into (made if missing); refused up front, before
    any work, when it or one of its parents is an existing file or a broken link."""
    path = Path(text)
    try:
        blocking = path if _not_a_folder(path) else _file_on_the_way(path)
    except OSError as error:  # e.g. a parent that may not be looked into
        raise argparse.ArgumentTypeError(f"cannot use {text!r}: {error}") from None
    if blocking is not None:
        raise argparse.ArgumentTypeError(f"{text!r} cannot be a folder: {blocking} is an "
                                         "existing file or a broken link")
    return path


def output_file(text: str) -> Path:
    """An argparse type: a file to write (its folder made if missing); refused up front when
    it is an existing folder or one of its parents is an existing file or a broken link."""
    path = Path(text)
    try:
        is_folder, blocking = path.is_dir(), _file_on_the_way(path)
    except OSError as error:
        raise argparse.ArgumentTypeError(f"cannot write {text!r}: {error}") from None
    if is_folder:
        raise argparse.ArgumentTypeError(f"{text!r} is a folder; expected a file name")
    if blocking is not None:
        raise argparse.ArgumentTypeError(f"cannot write {text!r}: {blocking} is an existing "
                                         "file or a broken link, not a folder")
    return path


def add_views_argument(parser: argparse.ArgumentParser) -> None:
    """`--views`, shared by `support` and `eval support`."""
    parser.add_argument("--views", type=int, choices=(1, 2), default=1,
                        help="--perceive: 1, one look from the head camera (the thesis's "
                        "protocol; default), or 2, a second look where the first leaves "
                        "support in doubt (an object nothing perceived below supports, a "
                        "top-down edge with P between 0.2 and 0.8, widely varying hidden "
                        "extents), from the reachable view (the robot's torso or hip, then "
                        "its neck) that sees the doubtful space best; the clouds of both "
                        "views are fused and fitted again")


def add_deterministic_fits_argument(parser: argparse.ArgumentParser) -> None:
    """`--deterministic-fits`: what perceived geometry the deterministic strategies see."""
    from planner.evaluation.support_benchmark.evaluate import DETERMINISTIC_FITS

    parser.add_argument("--deterministic-fits", choices=DETERMINISTIC_FITS,
                        default=DETERMINISTIC_FITS[0],
                        help="--perceive, deterministic strategies: max-inlier, each object's "
                        "classic RANSAC fit, the hypothesis with the most inliers (the "
                        "thesis's deterministic pipeline; default), or mean, the mean of its "
                        "probabilistic fit (a stronger baseline)")
