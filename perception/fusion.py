"""One object's points seen from several viewpoints, fused into one cloud with normals.

Each view's points are already in the world frame (the camera poses are known from the
robot's kinematics). Normals are estimated per view, from that view's own points and
oriented toward its own camera: a face seen only from the second camera may face away from
the first, so one viewpoint cannot orient a fused cloud.

The clouds are concatenated, not thinned on a voxel grid: the fit subsamples every segment
to `FitParameters.max_points` anyway, and on 20 benchmark scenes (multi-support and
clutter-small, seed 0, a lowered second view) the concatenation gave prob F1 0.952 against
0.944 with one point per 3 mm voxel (docs/benchmarks.md, issue 21).
"""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from perception.fitting.normals import pca_normals_at
from perception.fitting.parameters import DEFAULT_FIT_PARAMETERS, FitParameters


@dataclass(frozen=True)
class ViewPoints:
    """Points (K, 3) of one object in one view, in the world frame, and that view's camera
    position (3,)."""

    points_m: np.ndarray
    viewpoint_m: np.ndarray


def view_normals(view: ViewPoints, parameters: FitParameters = DEFAULT_FIT_PARAMETERS
                 ) -> np.ndarray:
    """Unit normals (K, 3) of one view's points, toward its camera (as the fit estimates
    them for a single view)."""
    points = np.asarray(view.points_m, dtype=float)
    normals, _ = pca_normals_at(points, points, parameters.normal_neighbours,
                                parameters.normal_radius_m, view.viewpoint_m)
    return normals


def fuse_views(views: Sequence[ViewPoints], parameters: FitParameters = DEFAULT_FIT_PARAMETERS,
               min_points: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """The fused points (N, 3) and their normals (N, 3): every view's points, with normals
    toward its own camera. Views with fewer than `min_points` points contribute none (no
    normals from them)."""
    kept = [view for view in views if len(view.points_m) >= min_points]
    if not kept:
        return np.zeros((0, 3)), np.zeros((0, 3))
    points = np.concatenate([np.asarray(view.points_m, dtype=float) for view in kept])
    normals = np.concatenate([view_normals(view, parameters) for view in kept])
    return points, normals
