"""Sphere hypotheses from four points (thesis §3.2, eq. 3.4).

State vector (D = 4): [c_x, c_y, c_z, r] — centre [m] in the world frame and radius [m].
"""

import numpy as np

from perception.fitting.base import Cloud, HypothesisSet, PrimitiveModel, draw_uniform
from perception.fitting.parameters import FitParameters
from perception.pose import Pose
from perception.primitives import Primitive, Sphere


class SphereModel(PrimitiveModel):
    shape = "sphere"
    sample_size = 4
    state_names = ("c_x", "c_y", "c_z", "r")

    def sample(
        self, cloud: Cloud, count: int, rng: np.random.Generator, parameters: FitParameters
    ) -> tuple[np.ndarray, np.ndarray]:
        n = len(cloud.points_m)
        if not parameters.guided_sampling:
            return draw_uniform(n, count, self.sample_size, rng)
        # The best-conditioned (largest tetrahedron) of a few uniform draws: four points
        # close together or nearly coplanar amplify noise into wild radii.
        candidates = 4
        indices, ok = draw_uniform(n, count * candidates, self.sample_size, rng)
        p = cloud.points_m[indices]
        volume = np.abs(np.linalg.det(p[:, 1:] - p[:, :1])).reshape(count, candidates)
        best = np.argmax(volume, axis=1)
        rows = np.arange(count) * candidates + best
        return indices[rows], ok[rows]

    def propose(
        self, cloud: Cloud, indices: np.ndarray, ok: np.ndarray, parameters: FitParameters
    ) -> HypothesisSet:
        p = cloud.points_m[indices]  # (H, 4, 3)
        # ||p_i - c||² = r² for i = 1..4; differences to p_1 give a linear system in c.
        a = 2.0 * (p[:, 1:] - p[:, :1])  # (H, 3, 3)
        b = np.sum(p[:, 1:] ** 2, axis=2) - np.sum(p[:, :1] ** 2, axis=2)  # (H, 3)
        scale = np.prod(np.linalg.norm(a, axis=2), axis=1)
        det = np.linalg.det(a)
        valid = ok & (np.abs(det) > 1e-6 * np.maximum(scale, 1e-300)) & (scale > 0.0)
        centres = np.zeros((len(p), 3))
        if valid.any():
            centres[valid] = np.linalg.solve(a[valid], b[valid][:, :, None])[:, :, 0]
        radii = np.linalg.norm(p[:, 0] - centres, axis=1)
        if parameters.refine_hypotheses:
            centres, radii = _refine(cloud.points_m, centres, radii, valid, parameters)
        valid &= (radii <= parameters.max_size_m) & (radii > 0.0)
        count = len(p)
        return HypothesisSet(
            shape=self.shape,
            sample_indices=indices,
            centres_m=centres,
            rotations=np.broadcast_to(np.eye(3), (count, 3, 3)),
            sizes_m=radii[:, None],
            valid=valid,
        )

    def distances_m(self, hypotheses: HypothesisSet, points_m: np.ndarray) -> np.ndarray:
        centres = hypotheses.centres_m
        squared = np.sum(points_m**2, axis=1)[None, :] - 2.0 * centres @ points_m.T
        squared += np.sum(centres**2, axis=1)[:, None]
        return np.abs(np.sqrt(np.maximum(squared, 0.0)) - hypotheses.sizes_m[:, :1])

    def states(
        self, hypotheses: HypothesisSet, weights: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        states = np.column_stack([hypotheses.centres_m, hypotheses.sizes_m[:, 0]])
        states[~hypotheses.valid] = np.nan
        return states, np.eye(3)

    def realize(
        self, state: np.ndarray, mean_rotation: np.ndarray, min_size_m: float
    ) -> tuple[Primitive, Pose]:
        sphere = Sphere(radius_m=float(max(state[3], min_size_m)))
        return sphere, Pose(np.array(state[:3]), np.array([1.0, 0.0, 0.0, 0.0]))


MIN_INLIERS = 10
"""A sphere hypothesis is refined only with at least this many inliers."""


def _refine(
    points_m: np.ndarray, centres: np.ndarray, radii: np.ndarray, valid: np.ndarray,
    parameters: FitParameters,
) -> tuple[np.ndarray, np.ndarray]:
    """One algebraic least-squares sphere fit per hypothesis on its inliers (points within
    δ of its surface; LO-RANSAC): |p - c|² = r² is linear in (c, r² - |c|²). Centres (H, 3)
    and radii (H,) in, refined ones out; hypotheses with too few inliers, or fewer after the
    step, keep theirs."""
    squared = np.sum(points_m**2, axis=1)[None, :] - 2.0 * centres @ points_m.T
    squared += np.sum(centres**2, axis=1)[:, None]
    distances = np.abs(np.sqrt(np.maximum(squared, 0.0)) - radii[:, None])  # (H, N)
    weights = (valid[:, None] & (distances < parameters.inlier_threshold_m)).astype(float)
    count = weights.sum(axis=1)
    origin = points_m.mean(axis=0)  # conditioning
    q = points_m - origin
    design = np.column_stack([2.0 * q, np.ones(len(q))])  # (N, 4)
    target = np.sum(q**2, axis=1)  # (N,)
    # einsum, not BLAS: small products, and threaded BLAS stalls on shared cores.
    outer = (design[:, :, None] * design[:, None, :]).reshape(len(q), 16)
    normal = np.einsum("hn,nm->hm", weights, outer).reshape(-1, 4, 4)  # (H, 4, 4)
    rhs = np.einsum("hn,nm->hm", weights, design * target[:, None])  # (H, 4)
    diagonal = np.prod(np.diagonal(normal, axis1=1, axis2=2), axis=1)
    usable = (count >= MIN_INLIERS) & (np.abs(np.linalg.det(normal))
                                       > 1e-9 * np.maximum(diagonal, 1e-300))
    if not usable.any():
        return centres, radii
    solution = np.linalg.solve(normal[usable], rhs[usable][:, :, None])[:, :, 0]
    refined_centres, refined_radii = centres.copy(), radii.copy()
    refined_centres[usable] = origin + solution[:, :3]
    refined_radii[usable] = np.sqrt(np.maximum(solution[:, 3] + np.sum(solution[:, :3] ** 2,
                                                                       axis=1), 0.0))
    # As in LO-RANSAC, the step is kept only where it does not lose inliers.
    squared = np.sum(points_m**2, axis=1)[None, :] - 2.0 * refined_centres @ points_m.T
    squared += np.sum(refined_centres**2, axis=1)[:, None]
    after = np.abs(np.sqrt(np.maximum(squared, 0.0)) - refined_radii[:, None])
    worse = (after < parameters.inlier_threshold_m).sum(axis=1) < count
    refined_centres[worse], refined_radii[worse] = centres[worse], radii[worse]
    return refined_centres, refined_radii
