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
