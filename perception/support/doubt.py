"""Where the support estimate of one look is in doubt, and the space a second look should see.

Four signs of doubt (issue 21), from the estimate and the fits alone:
- an object that nothing perceived below supports (its supporter is probably hidden);
- a top-down edge whose probability is neither high nor low;
- an object whose fitted extents vary widely (its hidden sides were not seen);
- an object whose fit the resting prior extended far (its support was assumed).
The doubtful region of an object is where a hidden supporter, or its own hidden part, would
be: the space under it (no support seen) or around it, down to the table
(`doubtful_region_points`).
"""

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from perception.parameters import LOOK_AGAIN, SUPPORT, LookAgainParameters, SupportParameters
from perception.scene import TABLE, Scene
from perception.support.decisions import unsupported_objects
from perception.support_graph import SupportGraph, SupportKind

EXTENT_STATES = ("e_x", "e_y", "e_z", "r", "h")
"""State components that are a primitive's extents (box, cylinder, sphere)."""


@dataclass(frozen=True)
class Doubt:
    """One object whose support is in doubt."""

    name: str
    score: float
    """0 (certain) to 1."""
    reasons: tuple[str, ...]
    below: bool = False
    """Whether what is in doubt is below the object (no perceived support, or support the
    resting prior assumed): the space a hidden supporter would fill."""


def _hidden_extent_std_m(fitted) -> float:
    """The largest standard deviation of a fit's extents (its most probable type); 0 for a
    distribution without a fitted Gaussian."""
    gaussians = getattr(fitted, "gaussians", None)
    if not gaussians:
        return 0.0
    deviations = gaussians[fitted.most_probable_shape].standard_deviations
    return max((value for name, value in deviations.items() if name in EXTENT_STATES),
               default=0.0)


def support_doubts(graph: SupportGraph, distributions: Mapping[str, object],
                   parameters: LookAgainParameters = LOOK_AGAIN,
                   support: SupportParameters = SUPPORT,
                   completed_m: Mapping[str, float] | None = None) -> tuple[Doubt, ...]:
    """Every object in doubt, most doubtful first (ties in the graph's order);
    `completed_m`: how far the resting prior extended each fit (`Perception.completed_m`)."""
    scores: dict[str, float] = {}
    reasons: dict[str, list[str]] = {}
    below: set[str] = set()

    def doubt(name: str, score: float, reason: str) -> None:
        scores[name] = max(scores.get(name, 0.0), score)
        reasons.setdefault(name, []).append(reason)

    for name in unsupported_objects(graph, support):
        doubt(name, 1.0, "nothing perceived below supports it")
        below.add(name)
    for edge in graph.edges:
        p = edge.probability
        if (edge.kind is SupportKind.TOP_DOWN and edge.supporter != TABLE
                and parameters.uncertain_probability_min <= p
                <= parameters.uncertain_probability_max):
            score = 1.0 - abs(2.0 * p - 1.0)
            reason = f"top-down support {edge.supporter} -> {edge.supported} at P = {p:.2f}"
            doubt(edge.supported, score, reason)
            doubt(edge.supporter, score, reason)
    for name, fitted in distributions.items():
        std_m = _hidden_extent_std_m(fitted)
        if std_m >= parameters.hidden_extent_std_m:
            doubt(name, min(1.0, 0.5 * std_m / parameters.hidden_extent_std_m),
                  f"hidden extent std {100 * std_m:.1f} cm")
    for name, change_m in (completed_m or {}).items():
        if change_m >= parameters.completion_m:
            doubt(name, min(1.0, 0.5 * change_m / parameters.completion_m),
                  f"resting prior extended its fit by {100 * change_m:.1f} cm (support assumed, "
                  "not seen)")
            below.add(name)
    order = {name: k for k, name in enumerate(graph.objects)}
    names = sorted(scores, key=lambda name: (-scores[name], order.get(name, len(order))))
    return tuple(Doubt(name, scores[name], tuple(reasons[name]), name in below)
                 for name in names)


def in_doubt(doubts: Sequence[Doubt], parameters: LookAgainParameters = LOOK_AGAIN
             ) -> tuple[Doubt, ...]:
    """The doubts worth a second look (score at least `min_doubt`)."""
    return tuple(d for d in doubts if d.score >= parameters.min_doubt)


def doubtful_region_points(scene: Scene, doubt: Doubt, spacing_m: float = 0.02) -> np.ndarray:
    """Sample points (N, 3) on a `spacing_m` grid filling the doubtful region of `doubt`'s
    object in the `scene` as seen (`Doubt.below`: under its footprint, 1 cm in from its edges, from
    the table top to its bottom; else over its footprint widened by 3 cm, from the table top
    to its top); none for an object not in the scene."""
    objects = {obj.name: obj for obj in scene.objects}
    if doubt.name not in objects:
        return np.zeros((0, 3))
    obj = objects[doubt.name]
    table_z = scene.table.top_z_m
    area = obj.footprint().buffer(-0.01 if doubt.below else 0.03)
    upper_z = obj.bottom_z_m if doubt.below else obj.top_z_m
    if area.is_empty or not upper_z > table_z:  # a sliver, or nothing under it
        return np.zeros((0, 3))
    x0, y0, x1, y1 = area.bounds
    xs = np.arange(x0 + spacing_m / 2, x1, spacing_m)
    ys = np.arange(y0 + spacing_m / 2, y1, spacing_m)
    zs = np.arange(table_z + spacing_m / 2, upper_z, spacing_m)
    grid = np.stack(np.meshgrid(xs, ys, zs, indexing="ij"), axis=-1).reshape(-1, 3)
    return grid[shapely.contains_xy(area, grid[:, 0], grid[:, 1])]
