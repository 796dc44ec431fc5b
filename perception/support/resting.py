"""Resting prior for single-view fits: an object whose bottom the camera could not see rests on
the surface below it.

Seen from one viewpoint, the lower part of an object is often hidden behind objects in front
of it; a primitive fitted to the visible points then ends where the visible points end and
floats above the table, and the contact that supports it is lost. Objects at rest are
supported, so where the space between a fit's bottom and the highest surface below its
footprint (the table top or another fit's top) is hidden from the camera, the fit is extended
down to that surface: its top is kept and its bottom placed on the surface. Where the camera
saw through that space (free space: the depth image shows a surface farther away, as under
an overhanging plank), the fit is left as it is.

The dual case is a supporter whose top is hidden by the object resting on it: seen from
above, an object overhanging its support hides the support's upper sides, the support's fit
ends where its visible points end, and the object on it floats (its bottom-down extension
fails the free-space test, since the camera sees past the supporter's small footprint).
Where a fit still floats after resting, the fit below it (the one giving the highest surface
under its footprint) is extended up to its bottom, keeping the lower fit's bottom, unless
the camera saw free space beside the lower fit's sides in that height range. Without it the
supporter set of Algorithm 2 (support polygon analysis) misses the hidden support, so the
floating object gets r_s = 0 and a false top-down edge from everything on it.

`rest_hidden_bottoms` runs the completions of single-view fits in this order: primitive types
the camera contradicts are dropped (`type_consistency`); the hidden horizontal sides of box
fits with another fit on them are extended under it (`hidden_sides`: a one-sided prior on
the fit's own extents, before the scene-level priors, so that a lower fit shrunk by the
occlusion under an upper one is not rested through); hidden bottoms are rested; hidden tops
are raised.

The state Gaussian N(μ, Σ) is mapped by the affine map that keeps the top and sets the bottom
(c_z' = (top + z_s) / 2, e' = top - z_s, with top = c_z + e / 2), or keeps the bottom and sets
the top, plus a small variance of the completed face's height: the result is again a Gaussian
over the same state.
"""

from collections.abc import Mapping
from dataclasses import dataclass, replace
from math import radians

import numpy as np
import shapely
from shapely.geometry import Polygon

from perception.fitting import ProbabilisticObject, StateGaussian
from perception.pose import Pose
from perception.primitives import Primitive
from perception.scene import Table
from perception.support.depth_view import Views, each_view
from perception.support.hidden_sides import extend_hidden_sides
from perception.support.type_consistency import FreeSpaceTest, consistent_types


@dataclass(frozen=True)
class RestingParameters:
    """When a fit counts as hidden-bottomed and how it is rested."""

    min_gap_m: float = 0.005
    """Fits whose bottom is closer than this to the surface below are left alone."""
    min_overlap_fraction: float = 0.1
    """Another fit is a surface below when its footprint covers at least this fraction of the
    fit's footprint (neighbours side by side overlap by slivers only)."""
    max_tilt_rad: float = radians(15.0)
    """Only upright fits (vertical box axis, vertical cylinder axis) are extended."""
    free_space_depth_m: float = 0.015
    """A ray that ends this much farther than the extension's surface saw free space there."""
    max_free_fraction: float = 0.2
    """Extend only when at most this fraction of the extension's visible surface is free."""
    bottom_std_m: float = 0.002
    """Standard deviation of the completed face's height (bottom, or a raised top)."""
    check_types: bool = True
    """First drop the primitive types whose mean primitive the camera contradicts
    (`perception.support.type_consistency`); False: P(t | o) as fitted (ablation)."""
    raise_hidden_tops: bool = True
    """Extend the fit under a still-floating fit up to it (the supporter's top hidden by the
    object on it); False: bottoms only, as before (ablation)."""
    extend_hidden_sides: bool = True
    """Before resting, extend the hidden horizontal sides of box fits with a fit on them
    under it, into space the camera did not see as free (`perception.support.hidden_sides`);
    False: as fitted (ablation)."""


RESTING = RestingParameters()


def _vertical_index(gaussian: StateGaussian, parameters: RestingParameters) -> int | None:
    """Index into the state of the vertical extent (box extent, cylinder height), if upright."""
    if gaussian.shape == "box":
        _, pose = gaussian.realize(gaussian.mean)
        axis = int(np.argmax(np.abs(pose.rotation[2])))
        upright = abs(pose.rotation[2, axis]) >= np.cos(parameters.max_tilt_rad)
        return 6 + axis if upright else None
    if gaussian.shape == "cylinder":
        _, pose = gaussian.realize(gaussian.mean)
        return 6 if abs(pose.rotation[2, 2]) >= np.cos(parameters.max_tilt_rad) else None
    return None


def _side_points(primitive: Primitive, pose: Pose, bottom_z_m: float,
                 surface_z_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Points (N, 3) and outward normals (N, 3) on the sides of the prism over the primitive's
    footprint between `surface_z_m` and `bottom_z_m` (about every 2 cm, four heights)."""
    footprint = primitive.footprint(pose)
    ring = np.asarray(footprint.exterior.coords)[:-1]
    centre = np.asarray(footprint.centroid.coords[0])
    heights = surface_z_m + (bottom_z_m - surface_z_m) * np.array([0.15, 0.4, 0.65, 0.9])
    points, normals = [], []
    for a, b in zip(ring, np.roll(ring, -1, axis=0), strict=True):
        edge = b - a
        length = float(np.linalg.norm(edge))
        if length < 1e-6:
            continue
        normal = np.array([edge[1], -edge[0]]) / length
        if normal @ ((a + b) / 2 - centre) < 0:
            normal = -normal
        along = a + np.linspace(0.1, 0.9, max(2, int(np.ceil(length / 0.02))))[:, None] * edge
        xy = np.repeat(along, len(heights), axis=0)
        z = np.tile(heights, len(along))
        points.append(np.column_stack([xy, z]))
        normals.append(np.tile([normal[0], normal[1], 0.0], (len(z), 1)))
    if not points:
        return np.zeros((0, 3)), np.zeros((0, 3))
    return np.vstack(points), np.vstack(normals)


def _completed(gaussian: StateGaussian, index: int, face_z_m: float, keep_top: bool,
               parameters: RestingParameters) -> StateGaussian:
    """The Gaussian mapped affinely so one horizontal face stays and the other lies at
    `face_z_m`: state entries 2 (c_z) and `index` (the vertical extent) of box (c, ω, e) and
    cylinder (c, θ, r, h). `keep_top`: the bottom moves (resting); else the top (raising)."""
    dimension = len(gaussian.mean)
    a = np.eye(dimension)
    b = np.zeros(dimension)
    side = 1.0 if keep_top else -1.0  # the kept face is c_z + side * e / 2
    a[2] = 0.0
    a[2, 2], a[2, index], b[2] = 0.5, 0.25 * side, 0.5 * face_z_m
    a[index] = 0.0
    a[index, 2], a[index, index], b[index] = side, 0.5, -side * face_z_m
    jitter = np.zeros(dimension)
    jitter[2], jitter[index] = 0.5, -side
    mean = a @ gaussian.mean + b
    covariance = a @ gaussian.covariance @ a.T + parameters.bottom_std_m**2 * np.outer(jitter,
                                                                                     jitter)
    return replace(gaussian, mean=mean, covariance=covariance)


def _rested(gaussian: StateGaussian, index: int, surface_z: float,
            parameters: RestingParameters) -> StateGaussian:
    """The Gaussian with its top kept and its bottom at `surface_z`."""
    return _completed(gaussian, index, surface_z, True, parameters)


def _surface_below(name: str, footprint: Polygon, own_top_m: float, table: Table,
                   tops: Mapping[str, tuple[float, Polygon]],
                   parameters: RestingParameters) -> float | None:
    """Height of the highest surface under a fit: the table top, or the top of another fit
    that is lower and covers enough of the footprint; None if there is nothing below."""
    surface = _highest_below(name, footprint, own_top_m, table, tops, parameters)
    return None if surface is None else surface[0]


def _highest_below(name: str, footprint: Polygon, own_top_m: float, table: Table,
                   tops: Mapping[str, tuple[float, Polygon]],
                   parameters: RestingParameters) -> tuple[float, str | None] | None:
    """The highest surface under a fit and whose it is (None: the table)."""
    surfaces: list[tuple[float, str | None]] = []
    if table.top_polygon().intersects(footprint):
        surfaces.append((table.top_z_m, None))
    for other, (top_m, other_footprint) in tops.items():
        if other == name or top_m >= own_top_m:
            continue
        overlap = shapely.intersection(footprint, other_footprint).area
        if overlap >= parameters.min_overlap_fraction * footprint.area:
            surfaces.append((top_m, other))
    return max(surfaces, key=lambda surface: surface[0]) if surfaces else None


def _hidden_from_view(primitive: Primitive, pose: Pose, upper_z_m: float, lower_z_m: float,
                      view: Views, parameters: RestingParameters) -> bool:
    """Whether the camera saw (almost) no free space beside the sides of the prism over the
    primitive's footprint between `lower_z_m` and `upper_z_m`, and saw some of it at all."""
    points, normals = _side_points(primitive, pose, upper_z_m, lower_z_m)
    free: list[np.ndarray] = []
    for single in each_view(view):  # every view's observations of the sides facing it
        facing = np.einsum("ij,ij->i", normals, single.position_m - points) > 0.0
        observed, predicted = single.observed_and_predicted(points[facing])
        seen = np.isfinite(observed)
        free.append(observed[seen] > predicted[seen] + parameters.free_space_depth_m)
    observations = np.concatenate(free)
    if not observations.size:
        return False
    return bool(observations.mean() <= parameters.max_free_fraction)


def _rest_gaussian(name: str, gaussian: StateGaussian, table: Table,
                   tops: Mapping[str, tuple[float, Polygon]], view: Views,
                   parameters: RestingParameters) -> StateGaussian | None:
    """The Gaussian rested on the surface below, or None where it stays as fitted (not
    upright, already resting, nothing below, or free space seen under it)."""
    index = _vertical_index(gaussian, parameters)
    if index is None:
        return None
    primitive, pose = gaussian.realize(gaussian.mean)
    footprint = primitive.footprint(pose)
    half_height = primitive.half_height_m(pose.rotation)
    bottom_m = float(pose.position_m[2] - half_height)
    surface_m = _surface_below(name, footprint, bottom_m + 2 * half_height, table, tops,
                               parameters)
    if surface_m is None or bottom_m - surface_m < parameters.min_gap_m:
        return None
    if not _hidden_from_view(primitive, pose, bottom_m, surface_m, view, parameters):
        return None
    return _rested(gaussian, index, surface_m, parameters)


def _extents(objects: Mapping[str, ProbabilisticObject]) -> dict[str, tuple[float, float,
                                                                                Polygon]]:
    """Bottom and top height and footprint of every fit's mean primitive."""
    extents = {}
    for name, fitted in objects.items():
        primitive, pose = fitted.mean_primitive()
        half_height = primitive.half_height_m(pose.rotation)
        extents[name] = (float(pose.position_m[2] - half_height),
                         float(pose.position_m[2] + half_height), primitive.footprint(pose))
    return extents


def _raise_gaussian(gaussian: StateGaussian, top_z_m: float, view: Views,
                    parameters: RestingParameters) -> StateGaussian | None:
    """The Gaussian with its top raised to `top_z_m`, or None where it stays as fitted (not
    upright, already reaching it, or free space seen beside the extension)."""
    index = _vertical_index(gaussian, parameters)
    if index is None:
        return None
    primitive, pose = gaussian.realize(gaussian.mean)
    own_top_m = float(pose.position_m[2] + primitive.half_height_m(pose.rotation))
    if top_z_m - own_top_m < parameters.min_gap_m:
        return None
    if not _hidden_from_view(primitive, pose, top_z_m, own_top_m, view, parameters):
        return None
    return _completed(gaussian, index, top_z_m, False, parameters)


def _raise_hidden_tops(objects: dict[str, ProbabilisticObject], table: Table, view: Views,
                       parameters: RestingParameters) -> dict[str, ProbabilisticObject]:
    """The fits with the fit under each still-floating fit raised up to it (hidden top)."""
    extents = _extents(objects)
    tops = {name: (top, footprint) for name, (_, top, footprint) in extents.items()}
    targets: dict[str, float] = {}  # lower fit → the lowest floating bottom above it
    for name, (bottom, top, footprint) in extents.items():
        below = _highest_below(name, footprint, top, table, tops, parameters)
        if below is not None and bottom - below[0] < parameters.min_gap_m:
            continue  # resting on something
        # The fit under it may have a footprint shrunk by the same occlusion, so the overlap
        # counts against the smaller of the two footprints here.
        under = [(other_top, other) for other, (_, other_top, other_footprint) in extents.items()
                 if other != name and other_top < bottom
                 and shapely.intersection(footprint, other_footprint).area
                 >= parameters.min_overlap_fraction * min(footprint.area, other_footprint.area)]
        if below is not None:
            under = [(other_top, other) for other_top, other in under if other_top >= below[0]]
        if not under:
            continue
        _, lower = max(under)
        targets[lower] = min(bottom, targets.get(lower, np.inf))
    result = dict(objects)
    for name, top_z_m in targets.items():
        fitted = objects[name]
        gaussians = dict(fitted.gaussians)
        for shape, gaussian in fitted.gaussians.items():
            raised = _raise_gaussian(gaussian, top_z_m, view, parameters)
            if raised is not None:
                gaussians[shape] = raised
        result[name] = ProbabilisticObject(fitted.type_probabilities, gaussians)
    return result


def _covering(objects: Mapping[str, ProbabilisticObject],
              parameters: RestingParameters) -> dict[str, dict[str, Polygon]]:
    """Fit name → {name: footprint} of the fits on it: each fit is on the highest fit under
    it whose footprint overlaps its own by `min_overlap_fraction` of the smaller of the two
    (the lower one may be shrunk by the occlusion under the upper one). A fit is under
    another when its top is below the other's bottom (or within `min_gap_m` above it), or
    when the two overlap in height by less than half of each: the upper fit's bottom is
    hidden on the lower one and may be fitted too low."""
    extents = _extents(objects)
    covering: dict[str, dict[str, Polygon]] = {}
    for name, (bottom, top, footprint) in extents.items():
        middle = (bottom + top) / 2.0
        under = [(other_top, other) for other, (other_bottom, other_top, other_footprint)
                 in extents.items()
                 if other != name
                 and (other_top < bottom + parameters.min_gap_m
                      or (other_top < middle and bottom > (other_bottom + other_top) / 2.0))
                 and shapely.intersection(footprint, other_footprint).area
                 >= parameters.min_overlap_fraction * min(footprint.area, other_footprint.area)]
        if under:
            covering.setdefault(max(under)[1], {})[name] = footprint
    return covering


def rest_hidden_bottoms(
    objects: Mapping[str, ProbabilisticObject],
    table: Table,
    view: Views,
    parameters: RestingParameters = RESTING,
) -> dict[str, ProbabilisticObject]:
    """The fits (name → ProbabilisticObject, same order) with contradicted types dropped,
    hidden sides under other fits extended, every hidden bottom rested on the surface below
    and, where a fit still floats, the hidden top of the fit below raised to it (see the
    module docstring; each step can be turned off in `parameters`); each primitive type's
    Gaussian is treated on its own."""
    if parameters.check_types:
        test = FreeSpaceTest(parameters.free_space_depth_m, parameters.max_free_fraction)
        objects = {name: consistent_types(fitted, table, view, test)
                   for name, fitted in objects.items()}
    if parameters.extend_hidden_sides:
        objects = extend_hidden_sides(
            objects, _covering(objects, parameters), table, view,
            lambda gaussian: _vertical_index(gaussian, parameters),
            parameters.free_space_depth_m, parameters.max_free_fraction, parameters.min_gap_m)
    tops = {name: (top, footprint) for name, (_, top, footprint) in _extents(objects).items()}
    result: dict[str, ProbabilisticObject] = {}
    for name, fitted in objects.items():
        gaussians = dict(fitted.gaussians)
        for shape, gaussian in fitted.gaussians.items():
            rested = _rest_gaussian(name, gaussian, table, tops, view, parameters)
            if rested is not None:
                gaussians[shape] = rested
        result[name] = ProbabilisticObject(fitted.type_probabilities, gaussians)
    if parameters.raise_hidden_tops:
        result = _raise_hidden_tops(result, table, view, parameters)
    return result
