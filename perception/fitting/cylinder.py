"""Cylinder hypotheses from two points with normals (thesis §3.2).

The normal lines through both points meet on the axis (their closest points give the
centre c), the axis a is perpendicular to both normals, the radius is the points' mean
distance to the axis, and the height spans the side inliers projected onto the axis
(the centre is moved to the middle of that span).

State vector (D = 7): [c_x, c_y, c_z, θ_x, θ_y, r, h] — centre [m] (world), axis tilt
[rad] as a rotation vector (θ_x, θ_y, 0) in the frame of the mean axis (so the axis is
R_mean · exp(θ) · e_z and the mean tilt is 0), radius [m], height [m]. Axis signs are
made to agree with the mean before averaging (a and -a are the same cylinder).
"""

import numpy as np

from perception.fitting.base import (
    Cloud,
    HypothesisSet,
    PrimitiveModel,
    draw_from_masks,
    draw_uniform,
)
from perception.fitting.parameters import FitParameters
from perception.pose import Pose
from perception.primitives import Cylinder, Primitive
from perception.rotations import (
    exp_so3,
    frame_from_axis,
    log_so3,
    quat_wxyz_from_rotation,
    rotation_between,
)


def _canonical_axis(axis: np.ndarray) -> np.ndarray:
    """Sign convention of one axis (3,): pointing up (or toward +x, +y when horizontal)."""
    for component in (axis[2], axis[0], axis[1]):
        if abs(component) > 1e-9:
            return axis if component > 0.0 else -axis
    return axis


class CylinderModel(PrimitiveModel):
    shape = "cylinder"
    sample_size = 2
    state_names = ("c_x", "c_y", "c_z", "theta_x", "theta_y", "r", "h")

    def sample(
        self, cloud: Cloud, count: int, rng: np.random.Generator, parameters: FitParameters
    ) -> tuple[np.ndarray, np.ndarray]:
        n = len(cloud.points_m)
        if not parameters.guided_sampling:
            return draw_uniform(n, count, 2, rng)
        cosines = np.abs(cloud.normals @ cloud.normals.T)  # (N, N)
        low, high = parameters.cylinder_pair_angle_rad
        pairs = (cosines <= np.cos(low)) & (cosines >= np.cos(high))
        pairs &= cloud.smooth[:, None] & cloud.smooth[None, :]
        # p1 among the points that have a partner, p2 among p1's partners; of a few such
        # pairs the most self-consistent one: both points equally far from the axis their
        # normals give (blended normals near rims and edges rarely agree).
        total = count * CANDIDATE_PAIRS
        first, ok = draw_from_masks(np.broadcast_to(pairs.any(axis=1), (total, n)).copy(), rng)
        second, ok_second = draw_from_masks(pairs[first[:, 0]], rng)
        indices = np.column_stack([first[:, 0], second[:, 0]])
        ok = ok & ok_second
        with np.errstate(invalid="ignore", divide="ignore"):
            mismatch = _radius_mismatch(cloud, indices)
        mismatch = np.where(ok & np.isfinite(mismatch), mismatch, np.inf).reshape(count, -1)
        rows = np.arange(count) * CANDIDATE_PAIRS + np.argmin(mismatch, axis=1)
        return indices[rows], ok[rows]

    def propose(
        self, cloud: Cloud, indices: np.ndarray, ok: np.ndarray, parameters: FitParameters
    ) -> HypothesisSet:
        points = cloud.points_m
        p1, p2 = points[indices[:, 0]], points[indices[:, 1]]
        n1, n2 = cloud.normals[indices[:, 0]], cloud.normals[indices[:, 1]]
        # Closest points of the lines p1 + s n1 and p2 + t n2.
        centres, axes, denominator = _closest_axis_points(p1, n1, p2, n2)
        valid = ok & (denominator > np.sin(np.radians(2.0)) ** 2)
        radii = 0.5 * (_axis_distance(p1, centres, axes) + _axis_distance(p2, centres, axes))
        along, radial = _axial_radial(points, centres, axes)  # (H, N) each
        side = np.abs(radial - radii[:, None]) < parameters.inlier_threshold_m
        if parameters.refine_cylinder:
            centres, axes, radii, along, radial, side = _refine(
                cloud, side, centres, axes, parameters.inlier_threshold_m
            )
        # Height: span of the side inliers along the axis, between the percentiles that
        # give box extents (§3.2): the extreme points are biased outward by the noise.
        side_count = side.sum(axis=1)
        bottom, top = _masked_percentiles(along, side, parameters.extent_percentiles)
        if parameters.refine_cylinder:
            bottom, top = _cap_planes(cloud, axes, along, radial, radii, bottom, top,
                                      parameters.inlier_threshold_m)
        valid &= side_count >= 3
        heights = np.where(valid, top - bottom, 0.0)
        centres = centres + np.where(valid, 0.5 * (top + bottom), 0.0)[:, None] * axes
        valid &= (radii <= parameters.max_size_m) & (radii > 0.0)
        valid &= (heights <= parameters.max_size_m) & (heights > parameters.inlier_threshold_m)
        return HypothesisSet(
            shape=self.shape,
            sample_indices=indices,
            centres_m=centres,
            rotations=frame_from_axis(axes),
            sizes_m=np.column_stack([radii, heights]),
            valid=valid,
        )

    def distances_m(self, hypotheses: HypothesisSet, points_m: np.ndarray) -> np.ndarray:
        along, radial = _axial_radial(points_m, hypotheses.centres_m, hypotheses.rotations[:, :, 2])
        # Distance to a closed cylinder: 2D box distance in (radial, |axial|) coordinates.
        dr = radial - hypotheses.sizes_m[:, :1]
        dz = np.abs(along) - 0.5 * hypotheses.sizes_m[:, 1:2]
        outside = np.hypot(np.maximum(dr, 0.0), np.maximum(dz, 0.0))
        inside = np.minimum(np.maximum(dr, dz), 0.0)
        return np.abs(outside + inside)

    def states(
        self, hypotheses: HypothesisSet, weights: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        valid = hypotheses.valid
        axes = hypotheses.rotations[:, :, 2]
        best = int(np.argmax(np.where(valid, weights, -1.0)))
        reference = _canonical_axis(axes[best])
        signs = np.where(axes @ reference < 0.0, -1.0, 1.0)
        aligned = axes * signs[:, None]
        mean_frame = frame_from_axis(reference)[0]
        for _ in range(2):  # tangent-space mean of the axis, re-centred once
            tilts = _tilts(aligned, mean_frame)
            mean_tilt = weights[valid] @ tilts[valid]
            mean_axis = (mean_frame @ exp_so3(np.append(mean_tilt[:2], 0.0)))[:, 2]
            mean_frame = frame_from_axis(mean_axis)[0]
        tilts = _tilts(aligned, mean_frame)
        states = np.column_stack([hypotheses.centres_m, tilts[:, :2], hypotheses.sizes_m])
        states[~valid] = np.nan
        return states, mean_frame

    def realize(
        self, state: np.ndarray, mean_rotation: np.ndarray, min_size_m: float
    ) -> tuple[Primitive, Pose]:
        rotation = mean_rotation @ exp_so3(np.array([state[3], state[4], 0.0]))
        cylinder = Cylinder(
            radius_m=float(max(state[5], min_size_m)), height_m=float(max(state[6], min_size_m))
        )
        return cylinder, Pose(np.array(state[:3]), quat_wxyz_from_rotation(rotation))


CANDIDATE_PAIRS = 4
"""Guided sampling draws this many pairs per hypothesis and keeps the most consistent."""


def _closest_axis_points(
    p1: np.ndarray, n1: np.ndarray, p2: np.ndarray, n2: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Midpoints (H, 3) of the closest points of the normal lines p + s n, unit axes
    n1 × n2 (H, 3), and 1 − (n1·n2)² (H,) (zero for parallel normals)."""
    b = np.einsum("hi,hi->h", n1, n2)
    w0 = p1 - p2
    d = np.einsum("hi,hi->h", n1, w0)
    e = np.einsum("hi,hi->h", n2, w0)
    denominator = 1.0 - b**2
    safe = np.where(denominator > 1e-12, denominator, 1.0)
    s = (b * e - d) / safe
    t = (e - b * d) / safe
    centres = 0.5 * (p1 + s[:, None] * n1 + p2 + t[:, None] * n2)
    axes = np.cross(n1, n2)
    axes /= np.maximum(np.linalg.norm(axes, axis=1, keepdims=True), 1e-12)
    return centres, axes, denominator


def _radius_mismatch(cloud: Cloud, indices: np.ndarray) -> np.ndarray:
    """|r1 − r2| (H,) of pairs (H, 2): the two points' distances to the axis of their normals."""
    p1, p2 = cloud.points_m[indices[:, 0]], cloud.points_m[indices[:, 1]]
    centres, axes, _ = _closest_axis_points(p1, cloud.normals[indices[:, 0]], p2,
                                            cloud.normals[indices[:, 1]])
    return np.abs(_axis_distance(p1, centres, axes) - _axis_distance(p2, centres, axes))


def _axial_radial(
    points: np.ndarray, centres: np.ndarray, axes: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Axial coordinates and distances to the axis (H, N) of points (N, 3) for lines
    through centres (H, 3) along unit axes (H, 3)."""
    along = points @ axes.T - np.einsum("hi,hi->h", centres, axes)[None, :]  # (N, H)
    offsets_sq = np.sum(points**2, axis=1)[:, None] - 2.0 * points @ centres.T
    offsets_sq += np.sum(centres**2, axis=1)[None, :]
    radial = np.sqrt(np.maximum(offsets_sq - along**2, 0.0))
    return along.T, radial.T


SIDE_NORMAL_COSINE = np.sin(np.radians(20.0))
"""Side inliers used in refinement have normals within 20° of perpendicular to the axis
(|n·a| below this; the box's same-face tolerance): cap points, whose normals run along the
axis, and rim points, whose normals blend cap and side, are left out."""


def _refine(
    cloud: Cloud, side: np.ndarray, centres: np.ndarray, axes: np.ndarray, threshold_m: float
) -> tuple[np.ndarray, ...]:
    """One least-squares step on the side inliers (H, N) whose normals are perpendicular to
    the axis (within 20°): the axis is the direction most perpendicular to their normals,
    centre and radius an algebraic circle fit (Kåsa) of their positions across the axis
    (positions are far less noisy than normals); side inliers are then re-selected, and
    hypotheses the step leaves with fewer side inliers keep their minimal-sample shape."""
    points, normals = cloud.points_m, cloud.normals
    before = (centres, axes, side)
    weights = (side & (np.abs(normals @ axes.T).T < SIDE_NORMAL_COSINE)).astype(float)
    count = weights.sum(axis=1)
    # einsum, not BLAS: small products, and threaded BLAS stalls on shared cores.
    scatter = np.einsum("hn,nm->hm", weights, (normals[:, :, None] * normals[:, None, :])
                        .reshape(-1, 9))
    _, vectors = np.linalg.eigh(scatter.reshape(-1, 3, 3))
    usable = count >= 5
    refined = vectors[:, :, 0] * np.where(
        np.einsum("hi,hi->h", vectors[:, :, 0], axes) < 0.0, -1.0, 1.0)[:, None]
    axes = np.where(usable[:, None], refined, axes)
    frames = frame_from_axis(axes)  # columns u, v ⟂ axis
    u, v = frames[:, :, 0], frames[:, :, 1]
    mean = np.einsum("hn,ni->hi", weights, points) / np.maximum(count, 1.0)[:, None]
    x = (points @ u.T - np.einsum("hi,hi->h", mean, u)[None, :]).T  # (H, N)
    y = (points @ v.T - np.einsum("hi,hi->h", mean, v)[None, :]).T
    # Weighted normal equations of [2x 2y 1] (c_x, c_y, c) = x² + y², per hypothesis.
    wx, wy, target = weights * x, weights * y, x**2 + y**2
    xx, xy, sx, yy, sy, n = (np.sum(a, axis=1) for a in (wx * x, wx * y, wx, wy * y, wy,
                                                          weights))
    normal = np.stack([4 * xx, 4 * xy, 2 * sx, 4 * xy, 4 * yy, 2 * sy, 2 * sx, 2 * sy, n],
                      axis=1).reshape(-1, 3, 3)
    rhs = np.stack([2 * np.sum(wx * target, axis=1), 2 * np.sum(wy * target, axis=1),
                    np.sum(weights * target, axis=1)], axis=1)
    diagonal = np.prod(np.diagonal(normal, axis1=1, axis2=2), axis=1)
    usable &= np.abs(np.linalg.det(normal)) > 1e-9 * np.maximum(diagonal, 1e-300)
    if usable.any():
        solution = np.linalg.solve(normal[usable], rhs[usable][:, :, None])[:, :, 0]
        centres = centres.copy()
        centres[usable] = mean[usable] + solution[:, :1] * u[usable] + solution[:, 1:2] * v[
            usable]
    along, radial = _axial_radial(points, centres, axes)
    mean_radial = np.sum(weights * radial, axis=1) / np.maximum(count, 1.0)
    radii = np.where(usable, mean_radial, _first_radius(side, radial))
    side = np.abs(radial - radii[:, None]) < threshold_m
    # As in LO-RANSAC, the step is kept only where it does not lose side inliers.
    worse = side.sum(axis=1) < before[2].sum(axis=1)
    if worse.any():
        centres = np.where(worse[:, None], before[0], centres)
        axes = np.where(worse[:, None], before[1], axes)
        along, radial = _axial_radial(points, centres, axes)
        radii = np.where(worse, _first_radius(before[2], radial), radii)
        side = np.where(worse[:, None], np.abs(radial - radii[:, None]) < threshold_m, side)
    return centres, axes, radii, along, radial, side


MIN_CAP_POINTS = 10
"""A cap is placed by its points only when it has at least this many."""
CAP_NORMAL_COSINE = np.cos(np.radians(20.0))
"""Cap points have normals within 20° of the axis."""


def _cap_planes(
    cloud: Cloud, axes: np.ndarray, along: np.ndarray, radial: np.ndarray, radii: np.ndarray,
    bottom: np.ndarray, top: np.ndarray, threshold_m: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares ends (H,) of the closed cylinder: an end with at least
    `MIN_CAP_POINTS` cap points — within the radius, normals within 20° of the axis, in
    that half of the span — moves to their mean axial coordinate (the side's extreme
    inliers overshoot a seen cap by about the noise)."""
    alignment = np.abs(cloud.normals @ axes.T).T  # (H, N)
    parallel = alignment > CAP_NORMAL_COSINE
    cap = parallel & (radial < radii[:, None] + threshold_m)
    middle = 0.5 * (bottom + top)[:, None]
    ends = []
    for end, half in ((bottom, along < middle), (top, along >= middle)):
        members = cap & half
        count = members.sum(axis=1)
        mean = np.sum(np.where(members, along, 0.0), axis=1) / np.maximum(count, 1)
        ends.append(np.where(count >= MIN_CAP_POINTS, mean, end))
    return ends[0], ends[1]


def _masked_percentiles(
    values: np.ndarray, mask: np.ndarray, percentiles: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """Linear-interpolated percentiles of values (H, N) over the masked entries (H, N):
    two arrays (H,) (NaN-free; rows without entries give 0)."""
    ordered = np.sort(np.where(mask, values, np.inf), axis=1)
    count = np.maximum(mask.sum(axis=1), 1)
    results = []
    for q in percentiles:
        position = q / 100.0 * (count - 1)
        below = np.floor(position).astype(np.int64)
        above = np.minimum(below + 1, count - 1)
        low = np.take_along_axis(ordered, below[:, None], axis=1)[:, 0]
        high = np.take_along_axis(ordered, above[:, None], axis=1)[:, 0]
        value = np.where(np.isfinite(high), low + (position - below) * (high - low), low)
        results.append(np.where(np.isfinite(value), value, 0.0))
    return results[0], results[1]


def _first_radius(side: np.ndarray, radial: np.ndarray) -> np.ndarray:
    count = np.maximum(side.sum(axis=1), 1)
    return np.sum(np.where(side, radial, 0.0), axis=1) / count


def _axis_distance(points: np.ndarray, centres: np.ndarray, axes: np.ndarray) -> np.ndarray:
    offsets = points - centres
    along = np.einsum("hi,hi->h", offsets, axes)
    return np.linalg.norm(offsets - along[:, None] * axes, axis=1)


def _tilts(axes: np.ndarray, frame: np.ndarray) -> np.ndarray:
    """Rotation vectors (H, 3) in `frame`'s local coordinates (z component 0) of the
    smallest turns taking the frame's z axis onto `axes` (H, 3)."""
    turns = rotation_between(np.broadcast_to(frame[:, 2], axes.shape), axes)
    return log_so3(np.einsum("ji,hjk,kl->hil", frame, turns, frame))
