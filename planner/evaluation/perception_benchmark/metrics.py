"""Ground-truth comparisons for perception: which box extents the camera sees, and
fitted-versus-true box axes."""

import numpy as np
from scipy.optimize import linear_sum_assignment

from perception.depth_noise import KINECT
from perception.pose import Pose
from perception.primitives import Box

FACE_TOLERANCE_M = 0.006
"""A point this close to a face's plane (and within the face) lies on that face."""
MIN_FACE_POINTS = 20
"""A face with fewer points of the object on it counts as not seen (occluded)."""


MIN_COVERAGE = 0.8
"""An extent is seen in full when a seen face's points span this fraction of it."""


def face_coverage(
    box: Box, pose: Pose, camera_m: np.ndarray, points_m: np.ndarray,
    grazing_angle_rad: float = KINECT.grazing_angle_rad,
) -> np.ndarray:
    """(3, 3) coverage[j, k]: the fraction of extent k spanned by the object's points (N, 3)
    on the seen face normal to axis j (the larger of the two such faces), 0 where neither
    face normal to j is seen. A face is seen when it faces the camera at less than the
    sensor's grazing angle and carries at least `MIN_FACE_POINTS` points (not occluded)."""
    rotation, centre = pose.rotation, pose.position_m
    size = np.asarray(box.size_m)
    half = 0.5 * size
    local = (np.asarray(points_m) - centre) @ rotation
    coverage = np.zeros((3, 3))
    for j in range(3):
        others = [k for k in range(3) if k != j]
        within = np.all(np.abs(local[:, others]) <= half[others] + FACE_TOLERANCE_M, axis=1)
        for sign in (-1.0, 1.0):
            normal = sign * rotation[:, j]
            to_camera = camera_m - (centre + normal * half[j])
            facing = normal @ to_camera / np.linalg.norm(to_camera) > np.cos(grazing_angle_rad)
            on_face = local[within & (np.abs(local[:, j] - sign * half[j]) < FACE_TOLERANCE_M)]
            if not facing or len(on_face) < MIN_FACE_POINTS:
                continue
            for k in others:
                span = np.ptp(np.clip(on_face[:, k], -half[k], half[k])) / size[k]
                coverage[j, k] = max(coverage[j, k], float(span))
    return coverage


def visible_extents(coverage: np.ndarray, min_coverage: float = MIN_COVERAGE) -> np.ndarray:
    """(3,) whether each extent is visible: a seen face spans at least `min_coverage` of
    it (from the camera geometry: faces turned to the camera, not hidden by other objects);
    the rest are hidden (behind the box, under it, or occluded)."""
    return coverage.max(axis=0) >= min_coverage


def match_axes(true_rotation: np.ndarray, fitted_rotation: np.ndarray) -> np.ndarray:
    """(3,) the fitted box axis (column of `fitted_rotation`) paired with each true axis,
    maximising the total |cosine| between paired axes."""
    alignment = np.abs(true_rotation.T @ fitted_rotation)  # (true, fitted)
    rows, columns = linear_sum_assignment(-alignment)
    return columns[np.argsort(rows)]
