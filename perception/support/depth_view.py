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


@dataclass(frozen=True)
class DepthViews:
    """Several registered depth views of one scene: a point is seen where any view saw its
    pixel, and free where any view's ray went through it."""

    views: tuple[DepthView, ...]

    def __post_init__(self) -> None:
        if not self.views:
            raise InputError("DepthViews: at least one view expected")

    def seen_and_free(self, points_m: np.ndarray,
                      depth_margin_m: float) -> tuple[np.ndarray, np.ndarray]:
        """`DepthView.seen_and_free` of every view, or-ed."""
        seen, free = self.views[0].seen_and_free(points_m, depth_margin_m)
        for view in self.views[1:]:
            more_seen, more_free = view.seen_and_free(points_m, depth_margin_m)
            seen, free = seen | more_seen, free | more_free
        return seen, free


def each_view(view: "DepthView | DepthViews") -> tuple[DepthView, ...]:
    """The single views of `view`."""
    return view.views if isinstance(view, DepthViews) else (view,)


Views = DepthView | DepthViews
"""What the free-space tests accept: one view or several registered ones."""
