"""One object's points seen from several viewpoints, fused into one cloud with normals.

Each view's points are already in the world frame (the camera poses are known from the
robot's kinematics). Each point keeps the position of the camera that saw it, so the fit
orients every normal toward its own camera: a face seen only from the second camera may
face away from the first, so one viewpoint cannot orient a fused cloud.

The clouds are concatenated, not thinned on a voxel grid: the fit subsamples every segment
to `FitParameters.max_points` anyway, and on 20 benchmark scenes (multi-support and
clutter-small, seed 0, a lowered second view) the concatenation gave prob F1 0.952 against
0.944 with one point per 3 mm voxel (docs/benchmarks.md, issue 21).
"""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ViewPoints:
    """Points (K, 3) of one object in one view, in the world frame, and that view's camera
    position (3,)."""

    points_m: np.ndarray
    viewpoint_m: np.ndarray


def fuse_views(views: Sequence[ViewPoints]) -> tuple[np.ndarray, np.ndarray]:
    """The fused points (N, 3) and the camera position that saw each (N, 3), for
    `fit_primitive(points, viewpoint_m=viewpoints)`: normals are then estimated over the
    whole fused cloud and each oriented toward its own camera."""
    if not views:
        return np.zeros((0, 3)), np.zeros((0, 3))
    points = np.concatenate([np.asarray(view.points_m, dtype=float).reshape(-1, 3)
                             for view in views])
    viewpoints = np.concatenate([np.broadcast_to(np.asarray(view.viewpoint_m, dtype=float),
                                                 (len(view.points_m), 3)) for view in views])
    return points, viewpoints
