"""Box hypotheses from one visible face, where the two-face construction finds none.

The box model of §3.2 needs two visible faces. A flat package seen only from above, or a box
of which only the front shows past the objects around it, gives one planar face and no
two-face hypothesis at all; the box type then drops out, and a sphere or cylinder of half a
metre that passes through the face takes its place. Where that happens, the box type is
given one-face hypotheses instead: the plane through three points of one face (p1, p2, p3
with normals within `same_face_angle_rad`, apart as in the two-face sampler), its inliers
(within δ), the in-plane axes of their smallest enclosing rectangle (over 1° steps), the
extents from the inliers' percentile spans along them (as the two-face model), and the
smallest thickness a box has where one face is all that is seen: 2 δ, behind the face as
seen from the camera. The hidden depth is left to the scene-level priors (resting on the
surface below, hidden sides under an object on it).
"""

import numpy as np

from perception.fitting.base import Cloud, HypothesisSet, draw_from_masks
from perception.fitting.box import _masked_percentiles
from perception.fitting.parameters import FitParameters

ANGLES_RAD = np.radians(np.arange(0.0, 90.0, 1.0))
"""In-plane orientations tried for the enclosing rectangle."""


def _same_face_samples(cloud: Cloud, count: int, rng: np.random.Generator,
                       parameters: FitParameters) -> tuple[np.ndarray, np.ndarray]:
    """Indices (count, 3) of three smooth points with parallel normals, apart, and whether
    each row could be drawn."""
    points = cloud.points_m
    cosines = np.abs(cloud.normals @ cloud.normals.T)
    spread = 2.0 * np.sqrt(np.mean(np.sum((points - points.mean(axis=0)) ** 2, axis=1)))
    distances = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=2)
    same_face = ((cosines >= np.cos(parameters.same_face_angle_rad))
                 & cloud.smooth[:, None] & cloud.smooth[None, :]
                 & (distances >= parameters.min_sample_spread * spread))
    np.fill_diagonal(same_face, False)
    eligible = same_face.sum(axis=1) >= 2
    first, ok = draw_from_masks(np.broadcast_to(eligible, (count, len(points))).copy(), rng)
    others, ok_others = draw_from_masks(same_face[first[:, 0]], rng, 2)
    return np.column_stack([first, others]), ok & ok_others


def one_face_boxes(cloud: Cloud, count: int, rng: np.random.Generator,
                   parameters: FitParameters) -> HypothesisSet:
    """`count` one-face box hypotheses (module docstring); sample sets (count, 5) repeat p1
    in the two places of the second face."""
    points = cloud.points_m
    indices, valid = _same_face_samples(cloud, count, rng, parameters)
    p1, p2, p3 = (points[indices[:, k]] for k in range(3))
    normal = np.cross(p2 - p1, p3 - p1)
    length = np.linalg.norm(normal, axis=1)
    valid &= length > 1e-3 * np.linalg.norm(p2 - p1, axis=1) * np.linalg.norm(p3 - p1, axis=1)
    normal = normal / np.maximum(length, 1e-300)[:, None]
    # Towards the camera: the side the segment's normals face (they point at the viewpoint).
    normal *= np.where(normal @ cloud.normals.mean(axis=0) < 0.0, -1.0, 1.0)[:, None]
    heights = np.einsum("hnk,hk->hn", points[None, :, :] - p1[:, None, :], normal)
    inliers = np.abs(heights) < parameters.inlier_threshold_m  # (H, N)
    # In-plane frame (u0, v0), then the orientation of the smallest enclosing rectangle.
    helper = np.where(np.abs(normal[:, 2:3]) < 0.9, [[0.0, 0.0, 1.0]], [[1.0, 0.0, 0.0]])
    u0 = np.cross(helper, normal)
    u0 /= np.maximum(np.linalg.norm(u0, axis=1, keepdims=True), 1e-300)
    v0 = np.cross(normal, u0)
    relative = points[None, :, :] - p1[:, None, :]
    a = np.einsum("hnk,hk->hn", relative, u0)
    b = np.einsum("hnk,hk->hn", relative, v0)
    cos, sin = np.cos(ANGLES_RAD), np.sin(ANGLES_RAD)
    along = a[:, :, None] * cos + b[:, :, None] * sin  # (H, N, A)
    across = -a[:, :, None] * sin + b[:, :, None] * cos
    mask = inliers[:, :, None]
    spans = [np.where(mask, values, -np.inf).max(axis=1) - np.where(mask, values, np.inf).min(
        axis=1) for values in (along, across)]
    best = np.argmin(np.where(np.isfinite(spans[0] * spans[1]), spans[0] * spans[1], np.inf),
                     axis=1)
    u = cos[best][:, None] * u0 + sin[best][:, None] * v0
    v = np.cross(normal, u)
    rotations = np.stack([u, v, normal], axis=2)  # columns; u × v = normal, det +1
    local = np.einsum("hnk,hkj->hnj", relative, rotations)
    low, high = _masked_percentiles(local, inliers, parameters.extent_percentiles)
    thickness = 2.0 * parameters.inlier_threshold_m
    extents = np.column_stack([high[:, 0] - low[:, 0], high[:, 1] - low[:, 1],
                               np.full(count, thickness)])
    face = np.where(inliers.any(axis=1), np.where(inliers, heights, 0.0).sum(axis=1)
                    / np.maximum(inliers.sum(axis=1), 1), 0.0)
    centres = (p1 + u * ((low[:, 0] + high[:, 0]) / 2)[:, None]
               + v * ((low[:, 1] + high[:, 1]) / 2)[:, None]
               + normal * (face - thickness / 2)[:, None])
    valid &= inliers.sum(axis=1) >= 5
    valid &= np.all(extents[:, :2] > parameters.inlier_threshold_m, axis=1)
    valid &= np.all(extents <= parameters.max_size_m, axis=1)
    valid &= np.all(np.isfinite(extents), axis=1) & np.all(np.isfinite(centres), axis=1)
    return HypothesisSet(
        shape="box",
        sample_indices=np.column_stack([indices, indices[:, :1], indices[:, :1]]),
        centres_m=np.where(valid[:, None], centres, 0.0),
        rotations=np.where(valid[:, None, None], rotations, np.eye(3)),
        sizes_m=np.where(valid[:, None], extents, 1.0),
        valid=valid,
    )
