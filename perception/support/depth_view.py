"""A depth image with its pinhole camera, for testing what the camera saw (free space)."""

from dataclasses import dataclass

import numpy as np

from perception.errors import InputError


@dataclass(frozen=True)
class DepthView:
    """A depth image and its pinhole camera, in the camera convention of MuJoCo (looking along
    the camera's -z, x right, y up; principal point at the image centre)."""

    depth_m: np.ndarray
    """(H, W) depth along the optical axis; NaN where nothing was measured."""
    focal_px: float
    position_m: np.ndarray
    """(3,) camera position in the world."""
    rotation: np.ndarray
    """(3, 3) camera-to-world rotation."""

    def __post_init__(self) -> None:
        for name, shape in (("depth_m", None), ("position_m", (3,)), ("rotation", (3, 3))):
            array = np.array(getattr(self, name), dtype=float)
            if (shape is not None and array.shape != shape) or (shape is None and array.ndim != 2):
                raise InputError(f"DepthView.{name}: expected shape {shape or '(H, W)'}, got "
                                 f"{array.shape}")
            array.setflags(write=False)
            object.__setattr__(self, name, array)

    def observed_and_predicted(self, points_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Observed depth at each point's pixel and the point's own depth, (N,) each; NaN
        observed depth for points outside the image or behind the camera."""
        local = (np.asarray(points_m) - self.position_m) @ self.rotation
        depth = -local[:, 2]
        height, width = self.depth_m.shape
        with np.errstate(divide="ignore", invalid="ignore"):
            column = np.floor(width / 2 + self.focal_px * local[:, 0] / depth)
            row = np.floor(height / 2 - self.focal_px * local[:, 1] / depth)
        inside = (depth > 0) & (column >= 0) & (column < width) & (row >= 0) & (row < height)
        observed = np.full(len(depth), np.nan)
        observed[inside] = self.depth_m[row[inside].astype(int), column[inside].astype(int)]
        return observed, depth

    def seen_and_free(self, points_m: np.ndarray,
                      depth_margin_m: float) -> tuple[np.ndarray, np.ndarray]:
        """Per point (N,): whether its pixel has a depth, and whether that depth lies more
        than `depth_margin_m` beyond the point (the ray went through it: free space)."""
        observed, predicted = self.observed_and_predicted(points_m)
        seen = np.isfinite(observed)
        free = np.zeros(len(seen), dtype=bool)
        free[seen] = observed[seen] > predicted[seen] + depth_margin_m
        return seen, free
