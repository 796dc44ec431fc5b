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
from perception.fitting.rotations import (
    exp_so3,
    frame_from_axis,
    log_so3,
    quat_wxyz_from_rotation,
    rotation_between,
)
from perception.pose import Pose
from perception.primitives import Cylinder, Primitive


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
        # p1 among the points that have a partner, p2 among p1's partners.
        first, ok = draw_from_masks(np.broadcast_to(pairs.any(axis=1), (count, n)).copy(), rng)
        second, ok_second = draw_from_masks(pairs[first[:, 0]], rng)
        return np.column_stack([first[:, 0], second[:, 0]]), ok & ok_second

    def propose(
        self, cloud: Cloud, indices: np.ndarray, ok: np.ndarray, parameters: FitParameters
    ) -> HypothesisSet:
        points = cloud.points_m
        p1, p2 = points[indices[:, 0]], points[indices[:, 1]]
        n1, n2 = cloud.normals[indices[:, 0]], cloud.normals[indices[:, 1]]
        # Closest points of the lines p1 + s n1 and p2 + t n2.
        b = np.einsum("hi,hi->h", n1, n2)
        w0 = p1 - p2
        d = np.einsum("hi,hi->h", n1, w0)
        e = np.einsum("hi,hi->h", n2, w0)
        denominator = 1.0 - b**2
        valid = ok & (denominator > np.sin(np.radians(2.0)) ** 2)
        safe = np.where(valid, denominator, 1.0)
        s = (b * e - d) / safe
        t = (e - b * d) / safe
        centres = 0.5 * (p1 + s[:, None] * n1 + p2 + t[:, None] * n2)
        axes = np.cross(n1, n2)
        axes /= np.maximum(np.linalg.norm(axes, axis=1, keepdims=True), 1e-12)
        radii = 0.5 * (_axis_distance(p1, centres, axes) + _axis_distance(p2, centres, axes))
        along, radial = _axial_radial(points, centres, axes)  # (H, N) each
        side = np.abs(radial - radii[:, None]) < parameters.inlier_threshold_m
        if parameters.refine_cylinder:
            centres, axes, radii, along, radial, side = _refine(
                cloud, side, centres, axes, parameters.inlier_threshold_m
            )
        # Height: span of the side inliers along the axis.
        side_count = side.sum(axis=1)
        top = np.where(side, along, -np.inf).max(axis=1)
        bottom = np.where(side, along, np.inf).min(axis=1)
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


def _refine(
    cloud: Cloud, side: np.ndarray, centres: np.ndarray, axes: np.ndarray, threshold_m: float
) -> tuple[np.ndarray, ...]:
    """One least-squares step on the side inliers (H, N): the axis is the direction most
    perpendicular to their normals, the centre the point nearest to their normal lines,
    the radius their mean distance to the new axis; side inliers are then re-selected."""
    points, normals = cloud.points_m, cloud.normals
    weights = side.astype(float)  # (H, N)
    count = weights.sum(axis=1)
    scatter = (weights @ (normals[:, :, None] * normals[:, None, :]).reshape(-1, 9)).reshape(
        -1, 3, 3
    )
    _, vectors = np.linalg.eigh(scatter)
    refined_axes = vectors[:, :, 0]
    # Nearest point to the lines p + s n: (Σ (I - n n^T)) c = Σ (I - n n^T) p.
    system = count[:, None, None] * np.eye(3) - scatter
    rhs = weights @ points - weights @ (normals * np.sum(normals * points, axis=1)[:, None])
    usable = (count >= 5) & (np.abs(np.linalg.det(system)) > 1e-9 * np.maximum(count, 1.0) ** 3)
    refined_centres = centres.copy()
    if usable.any():
        refined_centres[usable] = np.linalg.solve(system[usable], rhs[usable][:, :, None])[:, :, 0]
    axes = np.where(usable[:, None], refined_axes, axes)
    centres = np.where(usable[:, None], refined_centres, centres)
    along, radial = _axial_radial(points, centres, axes)
    mean_radial = np.sum(weights * radial, axis=1) / np.maximum(count, 1.0)
    radii = np.where(usable, mean_radial, _first_radius(side, radial))
    side = np.abs(radial - radii[:, None]) < threshold_m
    return centres, axes, radii, along, radial, side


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
