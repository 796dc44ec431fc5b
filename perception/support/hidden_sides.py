"""One-sided prior on the hidden horizontal extents of single-view box fits.

A box fitted to the points one camera sees ends where its visible points end. Where a side
face and the top next to it are seen, that is where the box ends: just beyond them the camera
sees farther (free space). Where they are hidden — under an object resting on the box, in the
shadow of a neighbour — the box may go on, but only into space the camera did not see as
free and no other fit occupies. Without this, a supporter under an object that covers its top
is fitted with the footprint of its few visible points, and support polygon analysis then
finds too small a support polygon (r_s too low, false top-down edges) or none at all.

Only box fits with another fit on them are extended, and only under it: that is where the
diagnosis found supporters shrunk (an object on them hides their top and upper sides), and
elsewhere the shadow behind a tall object would allow long extensions that nothing supports.
For each of the four horizontal sides of an upright box fit the largest extension d_max
consistent with the depth image is found by stepping outward in thin slabs over the fit's
height range: the extension stops at the first slab where more than the resting prior's
`max_free_fraction` of its test points are seen as free (the resting prior's
`free_space_depth_m`), lie inside another fit, or lie outside the footprints of the fits on
it. The hidden extension is taken as uniform on
[0, d_max] (nothing else is known about it): the state Gaussian is shifted by its mean
(d_max / 2 more extent, the centre moved by half of that) and its covariance widened by its
variance (d_max² / 12) along the same direction, an exact moment match. A side the camera
saw has d_max = 0 and stays as fitted.
"""

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace

import numpy as np
import shapely
from shapely.geometry import Polygon

from perception.fitting import ProbabilisticObject, StateGaussian
from perception.scene import Table
from perception.support.depth_view import Views

HEIGHT_FRACTIONS = np.array([0.15, 0.4, 0.65, 0.9])
"""Heights of the test points within the fit's height range (as the resting prior's)."""


@dataclass(frozen=True)
class HiddenSideParameters:
    """How far and how finely the hidden sides are searched."""

    step_m: float = 0.005
    """Depth of one test slab."""
    max_extension_m: float = 0.25
    """Search bound per side (larger than household objects' hidden parts)."""
    lateral_spacing_m: float = 0.01
    """Spacing of the test points along a side."""


HIDDEN_SIDES = HiddenSideParameters()


@dataclass(frozen=True)
class _Prism:
    """A fit's mean primitive as an upright prism: footprint and height range."""

    footprint: Polygon
    bottom_m: float
    top_m: float


def _prisms(objects: Mapping[str, ProbabilisticObject], margin_m: float) -> dict[str, _Prism]:
    """Every fit's prism, its height range shrunk by `margin_m` at both ends (fits that
    touch, one on the other, overlap by that much)."""
    prisms = {}
    for name, fitted in objects.items():
        primitive, pose = fitted.mean_primitive()
        half = primitive.half_height_m(pose.rotation)
        prisms[name] = _Prism(primitive.footprint(pose),
                              float(pose.position_m[2] - half) + margin_m,
                              float(pose.position_m[2] + half) - margin_m)
    return prisms


def _occupied(points_m: np.ndarray, others: list[_Prism]) -> np.ndarray:
    """Whether each point (N, 3) lies inside one of the prisms."""
    inside = np.zeros(len(points_m), dtype=bool)
    for prism in others:
        within = (points_m[:, 2] >= prism.bottom_m) & (points_m[:, 2] <= prism.top_m)
        if within.any():
            inside[within] |= shapely.contains_xy(prism.footprint, points_m[within, 0],
                                                  points_m[within, 1])
    return inside


def side_extension_m(centre_m: np.ndarray, outward: np.ndarray, lateral: np.ndarray,
                     half_depth_m: float, half_width_m: float, bottom_m: float, top_m: float,
                     view: Views, others: list[_Prism], cover: Polygon,
                     free_space_depth_m: float, max_free_fraction: float,
                     parameters: HiddenSideParameters = HIDDEN_SIDES) -> float:
    """The largest extension d_max of one side (unit horizontal `outward` (3,), the face at
    `half_depth_m` from `centre_m`, `half_width_m` wide along `lateral` (3,)) into space
    under `cover` (the footprints of the fits on it) that the camera did not see as free and
    no prism of `others` occupies."""
    steps = int(np.ceil(parameters.max_extension_m / parameters.step_m))
    offsets = half_depth_m + (np.arange(steps) + 0.5) * parameters.step_m
    count = max(2, int(np.ceil(2 * half_width_m / parameters.lateral_spacing_m)))
    across = np.linspace(-0.9, 0.9, count) * half_width_m
    heights = bottom_m + (top_m - bottom_m) * HEIGHT_FRACTIONS
    d, w, h = np.meshgrid(offsets, across, heights, indexing="ij")  # (steps, count, 4)
    points = (centre_m[:2] + d[..., None] * outward[:2] + w[..., None] * lateral[:2])
    points = np.concatenate([points, h[..., None]], axis=-1).reshape(-1, 3)
    seen, free = view.seen_and_free(points, free_space_depth_m)
    outside = ~shapely.contains_xy(cover, points[:, 0], points[:, 1])
    occupied = _occupied(points, others) | outside
    tested = (seen | occupied).reshape(steps, -1).sum(axis=1)
    blocked = (free | occupied).reshape(steps, -1).sum(axis=1)
    stop = (tested == 0) | (blocked > max_free_fraction * tested)
    first = int(np.argmax(stop)) if stop.any() else steps
    return first * parameters.step_m


def extended_gaussian(gaussian: StateGaussian, axis: int, sign: float,
                      d_max_m: float) -> StateGaussian:
    """A box Gaussian (c, ω, e) with the side `sign` of local `axis` extended by a length
    uniform on [0, d_max]: mean d_max / 2, variance d_max² / 12, along e_axis and c."""
    _, pose = gaussian.realize(gaussian.mean)
    direction = np.zeros(len(gaussian.mean))
    direction[:3] = 0.5 * sign * pose.rotation[:, axis]
    direction[6 + axis] = 1.0
    mean = gaussian.mean + 0.5 * d_max_m * direction
    covariance = gaussian.covariance + d_max_m**2 / 12.0 * np.outer(direction, direction)
    return replace(gaussian, mean=mean, covariance=covariance)


def _extend_box(gaussian: StateGaussian, vertical_axis: int, table: Table, view: Views,
                others: list[_Prism], cover: Polygon, free_space_depth_m: float,
                max_free_fraction: float, parameters: HiddenSideParameters) -> StateGaussian:
    """The box Gaussian with each of its four horizontal sides extended by its d_max, all
    found on the mean box, over its height range above the table."""
    primitive, pose = gaussian.realize(gaussian.mean)
    size = np.asarray(primitive.to_size_list(), dtype=float)
    half = primitive.half_height_m(pose.rotation)
    bottom = max(float(pose.position_m[2] - half), table.top_z_m)
    top = float(pose.position_m[2] + half)
    if top <= bottom:
        return gaussian
    extended = gaussian
    horizontal = [axis for axis in range(3) if axis != vertical_axis]
    for axis, other in (horizontal, horizontal[::-1]):
        for sign in (1.0, -1.0):
            outward = sign * pose.rotation[:, axis]
            d_max = side_extension_m(pose.position_m, outward, pose.rotation[:, other],
                                     size[axis] / 2, size[other] / 2, bottom, top, view,
                                     others, cover, free_space_depth_m, max_free_fraction,
                                     parameters)
            if d_max > 0.0:
                extended = extended_gaussian(extended, axis, sign, d_max)
    return extended


def extend_hidden_sides(
    objects: Mapping[str, ProbabilisticObject],
    covering: Mapping[str, Mapping[str, Polygon]],
    table: Table,
    view: Views,
    vertical_index: Callable[[StateGaussian], int | None],
    free_space_depth_m: float,
    max_free_fraction: float,
    touching_m: float,
    parameters: HiddenSideParameters = HIDDEN_SIDES,
) -> dict[str, ProbabilisticObject]:
    """The fits (same order) with the hidden horizontal sides of every upright box Gaussian
    that has fits on it (`covering`: name → {their names: footprints}) extended under them
    (module docstring); `vertical_index(gaussian)` gives the state index of its vertical
    extent or None (not upright). Other fits are obstacles as fitted, less `touching_m` at
    their bottom and top; the fits on the box are none (they rest on it, whatever height
    their hidden bottom was fitted at)."""
    prisms = _prisms(objects, touching_m)
    result: dict[str, ProbabilisticObject] = {}
    for name, fitted in objects.items():
        gaussians = dict(fitted.gaussians)
        box = fitted.gaussians.get("box")
        index = None if box is None else vertical_index(box)
        if box is not None and index is not None and covering.get(name):
            others = [prism for other, prism in prisms.items()
                      if other != name and other not in covering[name]]
            cover = shapely.union_all(list(covering[name].values()))
            gaussians["box"] = _extend_box(box, index - 6, table, view, others, cover,
                                           free_space_depth_m, max_free_fraction, parameters)
        result[name] = ProbabilisticObject(fitted.type_probabilities, gaussians)
    return result
