"""Segmentation of single-view table-top clouds (N, 3) without ground truth: RANSAC table
plane, Euclidean clusters, LCCP convexity split (Stein et al. 2014); and matching segments
to labelled ground truth for evaluation."""

from perception.segmentation.clustering import Voxels, euclidean_clusters, voxelize
from perception.segmentation.lccp import (
    Supervoxels,
    build_supervoxels,
    convex_connections,
    lccp_segments,
)
from perception.segmentation.matching import SegmentMatch, match_segments
from perception.segmentation.parameters import (
    DEFAULT_SEGMENTATION_PARAMETERS,
    SegmentationParameters,
)
from perception.segmentation.plane import TablePlane, fit_table_plane, table_top_mask
from perception.segmentation.segment import (
    SEGMENT_PREFIX,
    Segmentation,
    SegmentationWarning,
    segment_cloud,
)

__all__ = [
    "DEFAULT_SEGMENTATION_PARAMETERS",
    "SEGMENT_PREFIX",
    "SegmentMatch",
    "Segmentation",
    "SegmentationParameters",
    "SegmentationWarning",
    "Supervoxels",
    "TablePlane",
    "Voxels",
    "build_supervoxels",
    "convex_connections",
    "euclidean_clusters",
    "fit_table_plane",
    "lccp_segments",
    "match_segments",
    "segment_cloud",
    "table_top_mask",
    "voxelize",
]
