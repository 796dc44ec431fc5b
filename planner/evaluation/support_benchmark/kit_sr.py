"""Reading a folder in the KIT-SR layout (thesis Appendix A) for `stacktamp eval support --kit-sr`.

A data set folder holds one folder per scene (KIT-SR: `00` ... `59`), each with
`labeled.pcd` (points with an integer label per object, global frame) and `support.csv`
(header `source,target`, one row per support edge between labels). Other files (rgb.bmp,
depth.bmp, original.pcd, global.pcd, robot-state.json) are not needed.

Conventions (the dataset documents no more): the table is the label named by
`table_label`, or by default the label whose points span the largest area in x-y;
coordinates are metres, or millimetres when `unit` says so (`auto`: millimetres when the
points' median distance from the origin exceeds 20). The table top is the median height of
the table's points and its extent their x-y bounds. Scenes in folders numbered 00-59 fall in
the six complexity groups by their tens digit; others are in group `all`.
"""

import csv
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from perception.errors import InputError
from perception.fitting import FittingWarning, ProbabilisticObject, estimate_normals, fit_primitive
from perception.fitting.parameters import DEFAULT_FIT_PARAMETERS
from perception.pcd import read_pcd
from perception.scene import TABLE, Table
from planner.evaluation.support_benchmark.groups import KIT_SR_GROUPS

MIN_POINTS = 50
"""Segments with fewer points are not fitted (their edges count as predicted absent)."""
AUTO_MM_MEDIAN_DISTANCE = 20.0


@dataclass(frozen=True)
class KitSrScene:
    """One KIT-SR entry, fitted: the table, the probabilistic objects and the ground truth."""

    name: str
    group: str
    table: Table
    objects: tuple[str, ...]
    """Every object label's name (`label_<L>`), fitted or not; the table excluded."""
    fitted: dict[str, ProbabilisticObject]
    truth: frozenset[tuple[str, str]]
    max_inlier: dict[str, ProbabilisticObject]
    """The same objects as classic RANSAC fits them (`FitResult.max_inlier_object`)."""


def scene_folders(root: Path) -> list[Path]:
    """Scene folders of a KIT-SR-style data set, sorted by name."""
    if not root.is_dir():
        raise InputError(f"--kit-sr {root}: no such folder")
    folders = sorted(p for p in root.iterdir() if (p / "labeled.pcd").is_file()
                     and (p / "support.csv").is_file())
    if not folders:
        raise InputError(f"--kit-sr {root}: no scene folders with labeled.pcd and support.csv")
    return folders


def group_of(folder_name: str) -> str:
    if folder_name.isdigit() and int(folder_name) < 10 * len(KIT_SR_GROUPS):
        return KIT_SR_GROUPS[int(folder_name) // 10].slug
    return "all"


def read_support_csv(path: Path) -> list[tuple[str, str]]:
    """The (source, target) rows of a support.csv (header `source,target`, or
    `supporter,supported`), as strings."""
    try:
        with open(path, newline="", encoding="utf-8") as file:
            rows = [row for row in csv.reader(file) if row and any(cell.strip() for cell in row)]
    except OSError as error:
        raise InputError(f"{path}: cannot read ({error.strerror})") from None
    except (UnicodeDecodeError, csv.Error) as error:
        raise InputError(f"{path}: not a CSV text file ({error})") from None
    if not rows:
        raise InputError(f"{path}: empty; expected a header source,target")
    header = [cell.strip().lower() for cell in rows[0]]
    if header[:2] not in (["source", "target"], ["supporter", "supported"]):
        raise InputError(f"{path}: header {rows[0]}; expected source,target")
    pairs = []
    for number, row in enumerate(rows[1:], start=2):
        if len(row) < 2:
            raise InputError(f"{path}:{number}: expected two columns, found {row}")
        pairs.append((row[0].strip(), row[1].strip()))
    return pairs


def _in_metres(points: np.ndarray, unit: str) -> np.ndarray:
    if unit == "m":
        return points
    if unit == "mm":
        return points / 1000.0
    median = float(np.median(np.linalg.norm(points, axis=1))) if len(points) else 0.0
    return points / 1000.0 if median > AUTO_MM_MEDIAN_DISTANCE else points


def _table(points: np.ndarray) -> Table:
    low, high = points[:, :2].min(axis=0), points[:, :2].max(axis=0)
    size = np.maximum(high - low, 0.05)
    center = (low + high) / 2.0
    return Table((float(size[0]), float(size[1]), 0.04), float(np.median(points[:, 2])),
                 (float(center[0]), float(center[1])))


def load_kit_sr_scene(folder: Path, rng: np.random.Generator, table_label: int | None = None,
                      unit: str = "auto") -> KitSrScene:
    """Reads and fits one scene folder; each object label is fitted (thesis §3.2)."""
    cloud = read_pcd(folder / "labeled.pcd").finite()
    if cloud.labels is None:
        raise InputError(f"{folder / 'labeled.pcd'}: PCD fields {list(cloud.fields)} lack "
                         "label; expected x y z and label (e.g. PCL's XYZRGBL)")
    points = _in_metres(cloud.points_m, unit)
    labels = sorted(int(label) for label in np.unique(cloud.labels))
    if len(labels) < 2:
        raise InputError(f"{folder}: labeled.pcd holds {len(labels)} label(s); expected the "
                         "table and at least one object")
    if table_label is None:
        def area(label: int) -> float:
            xy = points[cloud.labels == label, :2]
            return float(np.prod(xy.max(axis=0) - xy.min(axis=0)))
        table_label = max(labels, key=area)
    elif table_label not in labels:
        raise InputError(f"{folder}: --table-label {table_label} is not a label of "
                         f"labeled.pcd; labels: {labels}")

    def name(label: int) -> str:
        return TABLE if label == table_label else f"label_{label}"

    objects = tuple(name(label) for label in labels if label != table_label)
    fitted: dict[str, ProbabilisticObject] = {}
    max_inlier: dict[str, ProbabilisticObject] = {}
    for label in labels:
        segment = points[cloud.labels == label]
        if label == table_label or len(segment) < MIN_POINTS:
            continue
        normals = estimate_normals(segment, DEFAULT_FIT_PARAMETERS.normal_neighbours)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FittingWarning)
            try:
                result = fit_primitive(segment, normals, rng=rng)
            except InputError:
                continue
        fitted[name(label)] = result.object
        max_inlier[name(label)] = result.max_inlier_object()
    truth = []
    for source, target in read_support_csv(folder / "support.csv"):
        try:
            truth.append((name(int(source)), name(int(target))))
        except ValueError:
            raise InputError(f"{folder / 'support.csv'}: labels must be integers; found "
                             f"{source!r}, {target!r}") from None
    return KitSrScene(folder.name, group_of(folder.name),
                      _table(points[cloud.labels == table_label]), objects, fitted,
                      frozenset(truth), max_inlier)
