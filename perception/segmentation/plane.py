"""The table plane: RANSAC over near-horizontal planes, least-squares refinement, and the
table-top region (points above the plane, over the table's convex hull)."""

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from perception.segmentation.parameters import SegmentationParameters


@dataclass(frozen=True)
class TablePlane:
    """The plane n·x + offset = 0 (n unit, pointing up) and how its points scatter."""

    normal: np.ndarray
    """(3,) unit normal, n_z > 0."""
    offset_m: float
    residual_std_m: float
    """Robust standard deviation (1.4826 · MAD) of the inliers' distances to the plane."""
    inlier_count: int
    hull_equations: np.ndarray | None
    """(F, 3) half-planes [a, b, c] (a x + b y + c <= 0 inside) of the inliers' convex hull
    in world x, y; None when the inliers have no 2-D hull."""

    def heights_m(self, points_m: np.ndarray) -> np.ndarray:
        """Signed distances (N,) of points (N, 3) above the plane."""
        return points_m @ self.normal + self.offset_m

    def over_table(self, points_m: np.ndarray, margin_m: float) -> np.ndarray:
        """Whether each point (N, 3) lies over the hull of the table's inliers, up to
        `margin_m` outside it (all True without a hull)."""
        if self.hull_equations is None:
            return np.ones(len(points_m), dtype=bool)
        signed = points_m[:, :2] @ self.hull_equations[:, :2].T + self.hull_equations[:, 2]
        return np.all(signed <= margin_m, axis=1)


def _plane_through(points_m: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares plane (unit normal pointing up, offset) of points (K, 3)."""
    centroid = points_m.mean(axis=0)
    _, vectors = np.linalg.eigh(np.cov((points_m - centroid).T))
    normal = vectors[:, 0]
    normal = normal if normal[2] >= 0.0 else -normal
    return normal, float(-normal @ centroid)


def fit_table_plane(
    points_m: np.ndarray, rng: np.random.Generator, parameters: SegmentationParameters
) -> TablePlane | None:
    """The near-horizontal plane with most inliers among finite points (N, 3), or None
    when no hypothesis is near horizontal (or there are fewer than 3 points)."""
    count = len(points_m)
    if count < 3:
        return None
    sample_size = min(count, parameters.plane_sample_points)
    sample = points_m[rng.choice(count, size=sample_size, replace=False)]
    triples = sample[rng.integers(0, sample_size, size=(parameters.plane_iterations, 3))]
    normals = np.cross(triples[:, 1] - triples[:, 0], triples[:, 2] - triples[:, 0])  # (H, 3)
    lengths = np.linalg.norm(normals, axis=1)
    valid = lengths > 1e-9
    normals = normals / np.maximum(lengths, 1e-300)[:, None]
    normals *= np.where(normals[:, 2] < 0.0, -1.0, 1.0)[:, None]
    valid &= normals[:, 2] >= np.cos(parameters.plane_max_tilt_rad)
    if not valid.any():
        return None
    offsets = -np.einsum("hi,hi->h", normals, triples[:, 0])
    distances = np.abs(sample @ normals[valid].T + offsets[valid])  # (S, H_valid)
    counts = (distances < parameters.plane_threshold_m).sum(axis=0)
    best = np.flatnonzero(valid)[int(np.argmax(counts))]
    normal, offset = normals[best], float(offsets[best])
    for _ in range(2):  # least squares on the sample's inliers, then re-select them
        inliers = np.abs(sample @ normal + offset) < parameters.plane_threshold_m
        if inliers.sum() < 3:
            return None
        normal, offset = _plane_through(sample[inliers])
    inliers = np.flatnonzero(np.abs(points_m @ normal + offset) < parameters.plane_threshold_m)
    if len(inliers) < 3 or normal[2] < np.cos(parameters.plane_max_tilt_rad):
        return None
    residuals = points_m[inliers] @ normal + offset
    spread = 1.4826 * float(np.median(np.abs(residuals - np.median(residuals))))
    # The hull of a random subset of the inliers: within about their spacing of the full
    # hull, well inside `table_margin_m`, at a fraction of the cost.
    subset = rng.choice(inliers, size=min(len(inliers), HULL_POINTS), replace=False)
    return TablePlane(normal, offset, spread, len(inliers), _hull_equations(points_m[subset, :2]))


HULL_POINTS = 20000
"""Inliers spanning the table's hull."""


def _hull_equations(points_xy: np.ndarray) -> np.ndarray | None:
    try:
        return ConvexHull(points_xy).equations
    except (QhullError, ValueError):
        return None


def table_top_mask(
    points_m: np.ndarray, plane: TablePlane, parameters: SegmentationParameters
) -> np.ndarray:
    """Points (N, 3) of objects on the table: above the table band (3 σ of the plane's
    residuals), below `max_object_height_m`, over the table's hull."""
    band = max(parameters.min_table_band_m, parameters.table_band_sigmas * plane.residual_std_m)
    heights = plane.heights_m(points_m)
    mask = (heights > band) & (heights < parameters.max_object_height_m)
    mask[mask] = plane.over_table(points_m[mask], parameters.table_margin_m)
    return mask
