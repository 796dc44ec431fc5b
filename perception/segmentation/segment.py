"""Table-top segmentation without ground truth: table plane removal, Euclidean clusters,
LCCP split of touching objects (thesis §3.2, "we segment the input point cloud using the
LCCP algorithm")."""

import warnings
from dataclasses import dataclass

import numpy as np

from perception.errors import InputError
from perception.segmentation.clustering import adjacency_edges, euclidean_clusters, voxelize
from perception.segmentation.lccp import build_supervoxels, lccp_segments
from perception.segmentation.parameters import (
    DEFAULT_SEGMENTATION_PARAMETERS,
    SegmentationParameters,
)
from perception.segmentation.plane import TablePlane, fit_table_plane, table_top_mask

SEGMENT_PREFIX = "segment_"


class SegmentationWarning(RuntimeWarning):
    """The cloud was repaired (non-finite points dropped) or holds no objects / no table."""


@dataclass(frozen=True)
class Segmentation:
    """One segment index per input point, segments numbered by decreasing size."""

    labels: np.ndarray
    """(N,) segment of each input point; −1 for table, background, dropped and non-finite
    points."""
    plane: TablePlane | None
    """The table plane, when one was found."""
    cluster_count: int
    """Euclidean clusters before the convexity split."""

    def __post_init__(self) -> None:
        labels = np.asarray(self.labels, dtype=np.int64)
        labels.setflags(write=False)
        object.__setattr__(self, "labels", labels)

    @property
    def count(self) -> int:
        return int(self.labels.max()) + 1 if len(self.labels) and self.labels.max() >= 0 else 0

    @property
    def names(self) -> tuple[str, ...]:
        """`segment_0`, `segment_1`, ... (largest first)."""
        return tuple(f"{SEGMENT_PREFIX}{k}" for k in range(self.count))

    def indices_of(self, segment: int) -> np.ndarray:
        """Indices (K,) of the input points in `segment`."""
        return np.flatnonzero(self.labels == segment)


def _warn(message: str) -> None:
    warnings.warn(message, SegmentationWarning, stacklevel=3)


def segment_cloud(
    points_m: np.ndarray,
    viewpoint_m: np.ndarray,
    rng: np.random.Generator,
    parameters: SegmentationParameters = DEFAULT_SEGMENTATION_PARAMETERS,
) -> Segmentation:
    """Segments of the objects on the table in a single-view cloud (N, 3) [m, world frame,
    z up] seen from `viewpoint_m` (3,). Non-finite rows are ignored (with a warning); an
    empty cloud or one without objects gives no segments (with a warning)."""
    points = np.asarray(points_m, dtype=float)
    viewpoint = np.asarray(viewpoint_m, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3:
        raise InputError(f"segment_cloud: points must have shape (N, 3), got {points.shape}")
    if viewpoint.shape != (3,) or not np.all(np.isfinite(viewpoint)):
        raise InputError(f"segment_cloud: viewpoint must be 3 finite numbers, got {viewpoint_m}")
    labels = np.full(len(points), -1, dtype=np.int64)
    finite = np.flatnonzero(np.all(np.isfinite(points), axis=1))
    if len(finite) < len(points):
        _warn(f"ignored {len(points) - len(finite)} of {len(points)} points with non-finite "
              "coordinates")
    if len(finite) < parameters.min_cluster_points:
        _warn(f"cloud has {len(finite)} finite points (< {parameters.min_cluster_points}); "
              "no segments")
        return Segmentation(labels, None, 0)
    plane = fit_table_plane(points[finite], rng, parameters)
    if plane is None:
        _warn("no near-horizontal table plane found; clustering every point")
        candidates = finite
    else:
        candidates = finite[table_top_mask(points[finite], plane, parameters)]
    if len(candidates) < parameters.min_cluster_points:
        _warn(f"{len(candidates)} points above the table (< {parameters.min_cluster_points}); "
              "no segments")
        return Segmentation(labels, plane, 0)
    voxels = voxelize(points[candidates], parameters.voxel_size_m)
    edges = adjacency_edges(voxels.centroids_m, parameters.cluster_tolerance_m)
    cluster = euclidean_clusters(voxels, edges, parameters.min_cluster_points)
    cluster_count = int(cluster.max()) + 1
    if cluster_count == 0:
        _warn(f"no cluster of >= {parameters.min_cluster_points} points above the table; "
              "no segments")
        return Segmentation(labels, plane, 0)
    patches = build_supervoxels(voxels, edges, cluster, viewpoint, parameters)
    patch_segment = lccp_segments(patches, parameters)
    voxel_segment = np.where(patches.voxel_patch >= 0,
                             patch_segment[np.maximum(patches.voxel_patch, 0)], -1)
    labels[candidates] = voxel_segment[voxels.point_voxel]
    return Segmentation(_by_size(labels), plane, cluster_count)


def _by_size(labels: np.ndarray) -> np.ndarray:
    """Labels renumbered so that segment 0 is the largest (ties: lower old index first)."""
    kept = labels >= 0
    if not kept.any():
        return labels
    sizes = np.bincount(labels[kept])
    order = np.argsort(-sizes, kind="stable")
    rank = np.empty(len(sizes), dtype=np.int64)
    rank[order] = np.arange(len(sizes))
    rank[sizes == 0] = -1
    result = labels.copy()
    result[kept] = rank[labels[kept]]
    return result
