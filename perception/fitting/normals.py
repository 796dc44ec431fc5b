"""Surface normals of a point cloud by PCA over nearest neighbours."""

import numpy as np
from scipy.spatial import cKDTree


def pca_normals(
    points_m: np.ndarray, neighbours: int = 16, viewpoint_m: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals (N, 3) of points (N, 3) — the least-variance direction of each
    point's `neighbours` nearest neighbours — and the surface variation (N,)
    λ_min / (λ_0 + λ_1 + λ_2): near 0 on smooth surface, large at edges, where PCA
    normals blend two faces.

    Signs point toward `viewpoint_m` (3,) when given, else away from the centroid;
    the fitting never depends on the sign.
    """
    count = len(points_m)
    k = int(min(max(neighbours, 3), count))
    _, index = cKDTree(points_m).query(points_m, k=k)
    local = points_m[index.reshape(count, k)]  # (N, k, 3)
    local = local - local.mean(axis=1, keepdims=True)
    values, vectors = np.linalg.eigh(np.einsum("nki,nkj->nij", local, local))
    normals = vectors[:, :, 0]
    if viewpoint_m is not None:
        flip = np.einsum("ni,ni->n", normals, np.asarray(viewpoint_m) - points_m) < 0.0
    else:
        flip = np.einsum("ni,ni->n", normals, points_m - points_m.mean(axis=0)) < 0.0
    normals[flip] *= -1.0
    return normals, values[:, 0] / np.maximum(values.sum(axis=1), 1e-300)


def estimate_normals(
    points_m: np.ndarray, neighbours: int = 16, viewpoint_m: np.ndarray | None = None
) -> np.ndarray:
    """Unit normals (N, 3) of points (N, 3); see `pca_normals`."""
    return pca_normals(points_m, neighbours, viewpoint_m)[0]


MAX_NEIGHBOURS = 64
"""At most this many nearest points make up a radius neighbourhood in `pca_normals_at`."""


def pca_normals_at(
    query_m: np.ndarray,
    points_m: np.ndarray,
    neighbours: int = 16,
    radius_m: float = 0.01,
    viewpoint_m: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals (M, 3) and surface variation (M,) (as `pca_normals`) at query points
    (M, 3) from their neighbourhoods in the full cloud (N, 3): every point within
    `radius_m` (at most `MAX_NEIGHBOURS` nearest) and at least the `neighbours` nearest.
    A metric radius averages depth noise over the same surface area at any point density,
    so a subsample's normals are as good as the full cloud's."""
    count = len(points_m)
    k = int(min(max(MAX_NEIGHBOURS, neighbours, 3), count))
    distance, index = cKDTree(points_m).query(query_m, k=k)
    distance, index = distance.reshape(len(query_m), k), index.reshape(len(query_m), k)
    weights = ((distance <= radius_m) | (np.arange(k) < neighbours)).astype(float)  # (M, k)
    local = points_m[index]  # (M, k, 3)
    mean = np.einsum("mk,mki->mi", weights, local) / weights.sum(axis=1, keepdims=True)
    centred = local - mean[:, None, :]
    values, vectors = np.linalg.eigh(np.matmul(np.swapaxes(centred * weights[:, :, None], 1, 2),
                                               centred))
    normals = vectors[:, :, 0]
    if viewpoint_m is not None:
        flip = np.einsum("ni,ni->n", normals, np.asarray(viewpoint_m) - query_m) < 0.0
    else:
        flip = np.einsum("ni,ni->n", normals, query_m - points_m.mean(axis=0)) < 0.0
    normals[flip] *= -1.0
    return normals, values[:, 0] / np.maximum(values.sum(axis=1), 1e-300)
