"""Voxel pooling and Euclidean clustering (connected components of the voxels' radius
graph, as PCL's EuclideanClusterExtraction on a voxel grid)."""

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree


@dataclass(frozen=True)
class Voxels:
    """Points pooled into a voxel grid."""

    centroids_m: np.ndarray
    """(V, 3) mean of each voxel's points."""
    counts: np.ndarray
    """(V,) points per voxel."""
    point_voxel: np.ndarray
    """(N,) voxel of each input point."""


def voxelize(points_m: np.ndarray, voxel_size_m: float) -> Voxels:
    """Pools points (N, 3) into cubes of edge `voxel_size_m` (grid at the origin)."""
    keys = np.floor(points_m / voxel_size_m).astype(np.int64)
    _, point_voxel, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    point_voxel = point_voxel.ravel()
    sums = np.zeros((len(counts), 3))
    np.add.at(sums, point_voxel, points_m)
    return Voxels(sums / counts[:, None], counts, point_voxel)


def adjacency_edges(centroids_m: np.ndarray, tolerance_m: float) -> np.ndarray:
    """Pairs (E, 2) (i < j) of centroids (V, 3) closer than `tolerance_m`."""
    if len(centroids_m) < 2:
        return np.zeros((0, 2), dtype=np.int64)
    return cKDTree(centroids_m).query_pairs(tolerance_m, output_type="ndarray").astype(np.int64)


def components(count: int, edges: np.ndarray) -> np.ndarray:
    """Connected component (V,) of each of `count` nodes of the graph with `edges` (E, 2)."""
    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(count, count))
    return connected_components(graph, directed=False)[1]


def euclidean_clusters(
    voxels: Voxels, edges: np.ndarray, min_points: int
) -> np.ndarray:
    """Cluster index (V,) of each voxel — connected components of the adjacency `edges`
    (E, 2) with at least `min_points` points, numbered by decreasing size — or −1 for
    voxels of smaller components."""
    component = components(len(voxels.counts), edges)
    sizes = np.bincount(component, weights=voxels.counts)
    kept = np.flatnonzero(sizes >= min_points)
    kept = kept[np.argsort(-sizes[kept], kind="stable")]
    renumber = np.full(len(sizes), -1, dtype=np.int64)
    renumber[kept] = np.arange(len(kept))
    return renumber[component]
