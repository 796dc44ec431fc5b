"""Box hypotheses from five points, needing only two visible faces (thesis §3.2).

Plane P1 passes through p1, p2, p3 (normal n1); plane P2 through p4, p5 and the
projection of p4 onto P1 (normal n2, perpendicular to n1 by construction); n3 = n1 × n2.
The displacement of each face plane along its normal is the fullest of a 128-bin
histogram of the segment's projections; inliers lie within δ of any of the three planes.
Lines along n1, n2, n3 start at p_L, the projection of p1 onto P1 and then P2 (a point
on the edge of the two faces). Extents are the 1st-to-99th percentile spans of the
inliers projected on each line; the centre is p_L plus the middle of each span along its
line (the thesis' c = m3 - e1/2 n1 - e2/2 n2, independent of the normals' signs).

State vector (D = 9): [c_x, c_y, c_z, ω_x, ω_y, ω_z, e_x, e_y, e_z] — centre [m]
(world), orientation as a rotation vector [rad] in the mean box frame (rotation =
R_mean · exp(ω), mean ω = 0), full extents [m] along local x, y, z. Before averaging,
every hypothesis' axes are re-labelled (one of the 24 proper signed permutations, extents
permuted alike) to the frame closest to the lowest-error hypothesis, itself put in the
convention of `rotations.canonical_box_frame` (local z nearest world up, x the longer
horizontal extent), so means are valid boxes and covariances compare like with like.
"""

import numpy as np

from perception.fitting.base import (
    Cloud,
    HypothesisSet,
    PrimitiveModel,
    draw_from_masks,
    draw_uniform,
)
from perception.fitting.box_axes import align_box_axes, canonical_box_frame
from perception.fitting.parameters import FitParameters
from perception.pose import Pose
from perception.primitives import Box, Primitive
from perception.rotations import exp_so3, log_so3, quat_wxyz_from_rotation


class BoxModel(PrimitiveModel):
    shape = "box"
    sample_size = 5
    state_names = ("c_x", "c_y", "c_z", "omega_x", "omega_y", "omega_z", "e_x", "e_y", "e_z")

    def sample(
        self, cloud: Cloud, count: int, rng: np.random.Generator, parameters: FitParameters
    ) -> tuple[np.ndarray, np.ndarray]:
        n = len(cloud.points_m)
        if not parameters.guided_sampling:
            return draw_uniform(n, count, 5, rng)
        # p1 anywhere; p2, p3 with p1's normal direction (same face); p4, p5 with a
        # common normal direction perpendicular to it (a second face); edges skipped.
        normals = cloud.normals
        same = np.cos(parameters.same_face_angle_rad)
        perpendicular = np.sin(parameters.same_face_angle_rad)
        cosines = np.abs(normals @ normals.T)  # (N, N)
        smooth = cloud.smooth[:, None] & cloud.smooth[None, :]
        # Planes through nearby points tilt with the noise: keep sample points apart.
        points = cloud.points_m
        spread = 2.0 * np.sqrt(np.mean(np.sum((points - points.mean(axis=0)) ** 2, axis=1)))
        squared = np.sum(points**2, axis=1)
        distances_sq = squared[:, None] + squared[None, :] - 2.0 * points @ points.T  # (N, N)
        apart = distances_sq >= (parameters.min_sample_spread * spread) ** 2
        same_face = (cosines >= same) & smooth & apart
        np.fill_diagonal(same_face, False)
        other_face = (cosines <= perpendicular) & smooth
        # p1 among points with two same-face partners and a perpendicular point.
        eligible = (same_face.sum(axis=1) >= 2) & other_face.any(axis=1)
        first, ok = draw_from_masks(np.broadcast_to(eligible, (count, n)).copy(), rng)
        first = first[:, 0]
        second_third, ok_a = draw_from_masks(same_face[first], rng, 2)
        fourth, ok_b = draw_from_masks(other_face[first], rng)
        fifth, ok_c = draw_from_masks(other_face[first] & same_face[fourth[:, 0]], rng)
        indices = np.column_stack([first, second_third, fourth, fifth])
        return indices, ok & ok_a & ok_b & ok_c

    def propose(
        self, cloud: Cloud, indices: np.ndarray, ok: np.ndarray, parameters: FitParameters
    ) -> HypothesisSet:
        points = cloud.points_m
        p1, p2, p3, p4, p5 = (points[indices[:, k]] for k in range(5))
        u, v = p2 - p1, p3 - p1
        n1 = np.cross(u, v)
        area = np.linalg.norm(n1, axis=1)
        valid = ok & (area > 1e-3 * np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))
        valid &= area > 1e-12
        n1 = n1 / np.maximum(area, 1e-300)[:, None]
        height4 = np.einsum("hi,hi->h", p4 - p1, n1)
        valid &= np.abs(height4) > 1e-6  # p4 must not lie on P1
        towards_p1 = -height4[:, None] * n1  # projection(p4, P1) - p4
        n2 = np.cross(p5 - p4, towards_p1)
        norm2 = np.linalg.norm(n2, axis=1)
        valid &= norm2 > 1e-3 * np.linalg.norm(p5 - p4, axis=1) * np.abs(height4)
        valid &= norm2 > 1e-15
        n2 = n2 / np.maximum(norm2, 1e-300)[:, None]
        n3 = np.cross(n1, n2)
        rotations = np.stack([n1, n2, n3], axis=2)  # normals as columns, det +1

        rotations = np.where(valid[:, None, None], rotations, np.eye(3))
        projections = np.matmul(points, rotations)  # (H, N, 3)
        displacements = _histogram_modes(projections, parameters.histogram_bins)  # (H, 3)
        if parameters.refine_hypotheses:
            rotations, displacements = _refine(cloud, rotations, displacements, parameters)
            projections = np.matmul(points, rotations)
            n1, n2 = rotations[:, :, 0], rotations[:, :, 1]
        inliers = (
            np.abs(projections - displacements[:, None, :]) < parameters.inlier_threshold_m
        ).any(axis=2)
        # p_L: p1 projected onto P1 and then onto P2 (both planes meet at right angles).
        start = p1 - (np.einsum("hi,hi->h", p1, n1) - displacements[:, 0])[:, None] * n1
        start = start - (np.einsum("hi,hi->h", start, n2) - displacements[:, 1])[:, None] * n2
        along = projections - np.einsum("hi,hik->hk", start, rotations)[:, None, :]
        low, high = _masked_percentiles(along, inliers, parameters.extent_percentiles)
        extents = high - low
        centres = start + np.einsum("hik,hk->hi", rotations, 0.5 * (low + high))
        valid &= inliers.sum(axis=1) >= 5
        valid &= np.all(extents > parameters.inlier_threshold_m, axis=1)
        valid &= np.all(extents <= parameters.max_size_m, axis=1)
        return HypothesisSet(
            shape=self.shape,
            sample_indices=indices,
            centres_m=np.where(valid[:, None], centres, 0.0),
            rotations=np.where(valid[:, None, None], rotations, np.eye(3)),
            sizes_m=np.where(valid[:, None], extents, 1.0),
            valid=valid,
        )

    def distances_m(self, hypotheses: HypothesisSet, points_m: np.ndarray) -> np.ndarray:
        rotations = hypotheses.rotations
        centres_local = np.einsum("hi,hik->hk", hypotheses.centres_m, rotations)
        local = np.matmul(points_m, rotations) - centres_local[:, None, :]  # (H, N, 3)
        d = np.abs(local) - 0.5 * hypotheses.sizes_m[:, None, :]
        outside = np.sqrt(np.sum(np.maximum(d, 0.0) ** 2, axis=2))
        inside = np.minimum(d.max(axis=2), 0.0)
        return np.abs(outside + inside)

    def states(
        self, hypotheses: HypothesisSet, weights: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        valid = hypotheses.valid
        best = int(np.argmax(np.where(valid, weights, -1.0)))
        reference, _ = canonical_box_frame(hypotheses.rotations[best], hypotheses.sizes_m[best])
        rotations, extents = align_box_axes(hypotheses.rotations, hypotheses.sizes_m, reference)
        mean_frame = reference
        for _ in range(2):  # Karcher-style mean on SO(3), re-centred once
            omegas = log_so3(np.einsum("ji,hjk->hik", mean_frame, rotations))
            mean_frame = mean_frame @ exp_so3(weights[valid] @ omegas[valid])
        omegas = log_so3(np.einsum("ji,hjk->hik", mean_frame, rotations))
        states = np.column_stack([hypotheses.centres_m, omegas, extents])
        states[~valid] = np.nan
        return states, mean_frame

    def realize(
        self, state: np.ndarray, mean_rotation: np.ndarray, min_size_m: float
    ) -> tuple[Primitive, Pose]:
        rotation = mean_rotation @ exp_so3(state[3:6])
        extents = np.maximum(state[6:9], min_size_m)
        box = Box(size_m=(float(extents[0]), float(extents[1]), float(extents[2])))
        return box, Pose(np.array(state[:3]), quat_wxyz_from_rotation(rotation))


MIN_FACE_INLIERS = 10
"""A face plane is refined only with at least this many inliers."""


def _refine(
    cloud: Cloud, rotations: np.ndarray, displacements: np.ndarray, parameters: FitParameters
) -> tuple[np.ndarray, np.ndarray]:
    """One least-squares step per hypothesis (LO-RANSAC, Chum et al. 2003): each face plane
    is refitted to its inliers — points within δ of it whose normal is nearer its normal
    than the other two — and the three normals are replaced by the nearest rotation
    (weighted by inlier counts; faces with fewer than `MIN_FACE_INLIERS` carry no weight),
    the displacements of faces with inliers by their mean projections. Rotations (H, 3, 3)
    and displacements (H, 3) in, the refined ones out; hypotheses with fewer than two usable
    faces, or fewer inliers after the step, keep theirs."""
    points = cloud.points_m
    projections = np.matmul(points, rotations)  # (H, N, 3)
    alignment = np.abs(np.matmul(cloud.normals, rotations))  # (H, N, 3)
    nearest = np.argmax(alignment, axis=2)
    near = np.abs(projections - displacements[:, None, :]) < parameters.inlier_threshold_m
    members = near & (nearest[:, :, None] == np.arange(3))  # (H, N, 3)
    weights = members.astype(float)
    counts = weights.sum(axis=1)  # (H, 3)
    usable = counts >= MIN_FACE_INLIERS
    safe = np.maximum(counts, 1.0)
    by_face = np.swapaxes(weights, 1, 2)  # (H, 3, N)
    means = np.matmul(by_face, points) / safe[:, :, None]  # (H, face, xyz)
    outer = (points[:, :, None] * points[:, None, :]).reshape(-1, 9)
    second = np.matmul(by_face, outer).reshape(*counts.shape, 3, 3) / safe[:, :, None, None]
    scatter = second - means[:, :, :, None] * means[:, :, None, :]
    _, vectors = np.linalg.eigh(np.where(usable[:, :, None, None], scatter, np.eye(3)))
    normals = vectors[:, :, :, 0]  # (H, 3 faces, 3)
    previous = np.swapaxes(rotations, 1, 2)  # (H, face, xyz)
    normals *= np.where(np.einsum("hki,hki->hk", normals, previous) < 0.0, -1.0, 1.0)[:, :, None]
    # Nearest rotation to the weighted normals: polar factor of sum_k w_k n_k e_k^T.
    target = np.swapaxes(normals * (counts * usable)[:, :, None], 1, 2)  # columns w_k n_k
    u, _, vt = np.linalg.svd(target)
    sign = np.sign(np.linalg.det(np.matmul(u, vt)))
    u[:, :, 2] *= sign[:, None]
    refined = np.matmul(u, vt)
    enough = usable.sum(axis=1) >= 2
    refined = np.where(enough[:, None, None], refined, rotations)
    offsets = np.einsum("hki,hik->hk", means, refined)  # mean projection on refined normals
    # A face without inliers is not seen: its histogram displacement stays (it only
    # bounds the extents of the faces that are seen).
    refined_displacements = np.where(usable & enough[:, None], offsets, displacements)
    # As in LO-RANSAC, the step is kept only where it does not lose inliers.
    after = np.abs(np.matmul(points, refined) - refined_displacements[:, None, :])
    worse = (after < parameters.inlier_threshold_m).any(axis=2).sum(axis=1) < near.any(
        axis=2).sum(axis=1)
    return (np.where(worse[:, None, None], rotations, refined),
            np.where(worse[:, None], displacements, refined_displacements))


def _histogram_modes(projections: np.ndarray, bins: int) -> np.ndarray:
    """Most frequent value of each (hypothesis, axis) column of projections (H, N, 3):
    the mean of the projections in the fullest of `bins` equal bins over their range."""
    h, n, k = projections.shape
    low = projections.min(axis=1, keepdims=True)
    span = np.maximum(projections.max(axis=1, keepdims=True) - low, 1e-12)
    index = np.minimum(((projections - low) / span * bins).astype(np.int64), bins - 1)
    columns = np.arange(h * k).reshape(h, 1, k)
    flat = (columns * bins + index).ravel()
    counts = np.bincount(flat, minlength=h * k * bins).reshape(h, k, bins)
    sums = np.bincount(flat, weights=projections.ravel(), minlength=h * k * bins)
    sums = sums.reshape(h, k, bins)
    fullest = np.argmax(counts, axis=2)[:, :, None]
    return (
        np.take_along_axis(sums, fullest, axis=2) / np.take_along_axis(counts, fullest, axis=2)
    )[:, :, 0]


def _masked_percentiles(
    values: np.ndarray, mask: np.ndarray, percentiles: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """Linear-interpolated percentiles over the masked rows of values (H, N, 3), mask (H, N):
    two arrays (H, 3)."""
    ordered = np.sort(np.where(mask[:, :, None], values, np.inf), axis=1)
    count = np.maximum(mask.sum(axis=1), 1)[:, None, None]  # (H, 1, 1)
    results = []
    for q in percentiles:
        position = q / 100.0 * (count - 1)
        below = np.floor(position).astype(np.int64)
        above = np.minimum(below + 1, count - 1)
        low = np.take_along_axis(ordered, np.broadcast_to(below, (len(values), 1, 3)), axis=1)
        high = np.take_along_axis(ordered, np.broadcast_to(above, (len(values), 1, 3)), axis=1)
        fraction = position - below
        value = np.where(np.isfinite(high), low + fraction * (high - low), low)
        results.append(value[:, 0, :])
    return results[0], results[1]
