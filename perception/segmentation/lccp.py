"""Locally convex connected patches (Stein, Schoeler, Papon, Wörgötter, "Object
Partitioning using Local Convexity", CVPR 2014), on a voxel grid.

1. Supervoxels (after VCCS, Papon et al. 2013): seeds every `seed_resolution_m` in each
   Euclidean cluster; every voxel joins the seed nearest along the voxel adjacency graph,
   where a step costs its length / R_seed plus `normal_weight` · (1 − |n_a·n_b|), so patch
   borders follow creases; seeds move to their patch centroids and patches regrow.
2. Patch adjacency graph; an edge (i, j) is convex when CC_b ∧ SC hold (Stein et al.,
   eqs. 3–7): with d = (x_i − x_j) / |x_i − x_j| and β = ∠(n_i, n_j), the basic criterion
   CC_b holds when (n_i − n_j)·d > 0 (convex) or β < β_thresh (the concavity tolerance);
   the sanity criterion SC holds when ϑ = min(∠(d, s), ∠(d, −s)), s = n_i × n_j, exceeds
   ϑ_thresh(β) = ϑ_max / (1 + exp(−a (β − β_off))) (rejects steps seen edge-on).
3. Segments: connected components of the patches over convex edges; segments smaller
   than `min_segment_points` merge into their largest adjacent segment (or are dropped).
"""

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from perception.fitting.normals import pca_normals
from perception.segmentation.clustering import Voxels, components
from perception.segmentation.parameters import SegmentationParameters


@dataclass(frozen=True)
class Supervoxels:
    """Patches of voxels with their centroid, normal and adjacency."""

    voxel_patch: np.ndarray
    """(V,) patch of each voxel; −1 for voxels outside every cluster."""
    centroids_m: np.ndarray
    """(P, 3) point-weighted centroid of each patch."""
    normals: np.ndarray
    """(P, 3) unit normal of each patch, toward the viewpoint."""
    counts: np.ndarray
    """(P,) points per patch."""
    edges: np.ndarray
    """(A, 2) adjacent patches (i < j)."""


def _seeds(centroids_m: np.ndarray, cluster: np.ndarray, resolution_m: float) -> np.ndarray:
    """Per (cluster, seed cell): the voxel nearest the mean of its voxels there."""
    active = np.flatnonzero(cluster >= 0)
    cells = np.floor(centroids_m[active] / resolution_m).astype(np.int64)
    keys = np.column_stack([cluster[active], cells])
    _, group = np.unique(keys, axis=0, return_inverse=True)
    return _nearest_to_group_means(centroids_m[active], group.ravel(), np.ones(len(active)),
                                   active)


def _nearest_to_group_means(
    points_m: np.ndarray, group: np.ndarray, weights: np.ndarray, ids: np.ndarray
) -> np.ndarray:
    """For each group: the id of its member (from `ids`) nearest its weighted mean."""
    groups = int(group.max()) + 1
    totals = np.bincount(group, weights=weights, minlength=groups)
    means = np.stack([np.bincount(group, weights=weights * points_m[:, k], minlength=groups)
                      for k in range(3)], axis=1) / totals[:, None]
    distance = np.sum((points_m - means[group]) ** 2, axis=1)
    order = np.lexsort((distance, group))  # by group, nearest first
    first = np.ones(len(order), dtype=bool)
    first[1:] = group[order][1:] != group[order][:-1]
    return ids[order[first]]


def build_supervoxels(
    voxels: Voxels,
    edges: np.ndarray,
    cluster: np.ndarray,
    viewpoint_m: np.ndarray,
    parameters: SegmentationParameters,
) -> Supervoxels:
    """Supervoxels of the clustered voxels (`cluster` >= 0) joined by `edges` (E, 2)."""
    count = len(voxels.counts)
    active = cluster >= 0
    centroids = voxels.centroids_m
    normals = np.zeros((count, 3))
    normals[active] = pca_normals(centroids[active], parameters.normal_neighbours,
                                  viewpoint_m)[0]
    edges = edges[active[edges[:, 0]] & active[edges[:, 1]]]
    a, b = edges[:, 0], edges[:, 1]
    cost = (np.linalg.norm(centroids[a] - centroids[b], axis=1) / parameters.seed_resolution_m
            + parameters.normal_weight * (1.0 - np.abs(np.einsum("ei,ei->e", normals[a],
                                                                  normals[b]))))
    graph = coo_matrix((cost + 1e-9, (a, b)), shape=(count, count)).tocsr()
    seeds = _seeds(centroids, cluster, parameters.seed_resolution_m)
    voxel_patch = np.full(count, -1, dtype=np.int64)
    for iteration in range(parameters.supervoxel_iterations):
        _, _, sources = dijkstra(graph, directed=False, indices=seeds, min_only=True,
                                 return_predecessors=True)
        patch_of_seed = np.full(count, -1, dtype=np.int64)
        patch_of_seed[seeds] = np.arange(len(seeds))
        voxel_patch = np.where(active & (sources >= 0), patch_of_seed[np.maximum(sources, 0)],
                               -1)
        if iteration + 1 < parameters.supervoxel_iterations:
            members = np.flatnonzero(voxel_patch >= 0)
            seeds = _nearest_to_group_means(centroids[members], voxel_patch[members],
                                            voxels.counts[members].astype(float), members)
    return _patches(voxels, normals, voxel_patch, edges, viewpoint_m)


def _patches(
    voxels: Voxels, voxel_normals: np.ndarray, voxel_patch: np.ndarray, edges: np.ndarray,
    viewpoint_m: np.ndarray,
) -> Supervoxels:
    members = np.flatnonzero(voxel_patch >= 0)
    _, patch = np.unique(voxel_patch[members], return_inverse=True)  # renumber 0..P-1
    patch = patch.ravel()
    renumbered = np.full(len(voxel_patch), -1, dtype=np.int64)
    renumbered[members] = patch
    count = int(patch.max()) + 1 if len(patch) else 0
    weights = voxels.counts[members].astype(float)
    points = voxels.centroids_m[members]
    counts = np.bincount(patch, weights=weights, minlength=count)
    centroids = np.stack([np.bincount(patch, weights=weights * points[:, k], minlength=count)
                          for k in range(3)], axis=1) / np.maximum(counts, 1e-300)[:, None]
    # Patch normal: least-variance direction of its weighted voxel scatter (as LCCP's
    # supervoxel normals); patches of one or two voxels keep their mean voxel normal.
    centred = points - centroids[patch]
    scatter = np.zeros((count, 3, 3))
    np.add.at(scatter, patch, weights[:, None, None] * centred[:, :, None] * centred[:, None, :])
    values, vectors = np.linalg.eigh(scatter)
    normals = vectors[:, :, 0]
    summed = np.zeros((count, 3))
    np.add.at(summed, patch, weights[:, None] * voxel_normals[members])
    voxel_count = np.bincount(patch, minlength=count)
    flat = (voxel_count < 3) | (values[:, 1] <= 1e-12)
    normals[flat] = summed[flat] / np.maximum(np.linalg.norm(summed[flat], axis=1), 1e-300)[
        :, None]
    facing = np.einsum("pi,pi->p", normals, viewpoint_m - centroids) < 0.0
    normals[facing] *= -1.0
    pa, pb = renumbered[edges[:, 0]], renumbered[edges[:, 1]]
    between = (pa >= 0) & (pb >= 0) & (pa != pb)
    pairs = np.unique(np.sort(np.column_stack([pa[between], pb[between]]), axis=1), axis=0)
    return Supervoxels(renumbered, centroids, normals, counts.astype(np.int64),
                       pairs.reshape(-1, 2))


def convex_connections(
    centroids_m: np.ndarray, normals: np.ndarray, edges: np.ndarray,
    parameters: SegmentationParameters,
) -> np.ndarray:
    """Whether each patch adjacency (A, 2) is convex (CC_b ∧ SC of Stein et al. 2014)."""
    i, j = edges[:, 0], edges[:, 1]
    offset = centroids_m[i] - centroids_m[j]
    d = offset / np.maximum(np.linalg.norm(offset, axis=1), 1e-300)[:, None]
    ni, nj = normals[i], normals[j]
    beta = np.arccos(np.clip(np.einsum("ai,ai->a", ni, nj), -1.0, 1.0))
    basic = (np.einsum("ai,ai->a", ni - nj, d) > 0.0) | (beta < parameters.concavity_tolerance_rad)
    s = np.cross(ni, nj)
    s_length = np.linalg.norm(s, axis=1)
    cosine = np.abs(np.einsum("ai,ai->a", s, d)) / np.maximum(s_length, 1e-300)
    theta = np.arccos(np.clip(cosine, 0.0, 1.0))
    threshold = parameters.sanity_max_rad / (
        1.0 + np.exp(-parameters.sanity_slope_per_rad * (beta - parameters.sanity_offset_rad)))
    sane = (s_length < 1e-9) | (theta > threshold)
    return basic & sane


def lccp_segments(patches: Supervoxels, parameters: SegmentationParameters) -> np.ndarray:
    """Segment (P,) of each patch: components over convex edges, small ones merged into
    their largest neighbour; −1 for dropped ones. Segments numbered 0..S-1."""
    count = len(patches.counts)
    if count == 0:
        return np.zeros(0, dtype=np.int64)
    convex = convex_connections(patches.centroids_m, patches.normals, patches.edges, parameters)
    segment = components(count, patches.edges[convex])
    while True:
        sizes = np.bincount(segment[segment >= 0], weights=patches.counts[segment >= 0],
                            minlength=int(segment.max()) + 1)
        small = [s for s in np.argsort(sizes, kind="stable")
                 if 0 < sizes[s] < parameters.min_segment_points]
        if not small:
            break
        target = small[0]
        sa, sb = segment[patches.edges[:, 0]], segment[patches.edges[:, 1]]
        touching = np.concatenate([sb[sa == target], sa[sb == target]])
        neighbours = np.unique(touching[(touching != target) & (touching >= 0)])
        if len(neighbours):
            segment[segment == target] = neighbours[np.argmax(sizes[neighbours])]
        else:
            segment[segment == target] = -1
    kept = segment >= 0
    _, renumbered = np.unique(segment[kept], return_inverse=True)
    result = np.full(count, -1, dtype=np.int64)
    result[kept] = renumbered.ravel()
    return result
