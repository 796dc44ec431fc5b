"""The rotation nearest to a 3x3 matrix (symmetric orthogonalization, thesis §4.1.3): the
push model's decoder outputs nine numbers per object, made a proper rotation here."""

import torch
from torch import Tensor


def orthogonalize_svd(matrix: Tensor) -> Tensor:
    """The rotation nearest (Frobenius) to each matrix [..., 3, 3]: U diag(1, 1, ±1) Vᵀ.

    Symmetric orthogonalization (thesis §4.1.3): Σ is replaced by I; where det(U Vᵀ) < 0
    the last singular direction is flipped, which keeps det = +1 and, unlike negating the
    whole product, gives the nearest rotation.
    """
    u, _, vh = torch.linalg.svd(matrix)
    sign = torch.sign(torch.linalg.det(u @ vh))
    sign = torch.where(sign == 0, torch.ones_like(sign), sign)
    u = torch.cat([u[..., :2], u[..., 2:] * sign[..., None, None]], dim=-1)
    return u @ vh


def _det3(m: Tensor) -> Tensor:
    """Determinants [n] of 3x3 matrices [n, 3, 3] (cofactor expansion, elementwise)."""
    return (m[:, 0, 0] * (m[:, 1, 1] * m[:, 2, 2] - m[:, 1, 2] * m[:, 2, 1])
            - m[:, 0, 1] * (m[:, 1, 0] * m[:, 2, 2] - m[:, 1, 2] * m[:, 2, 0])
            + m[:, 0, 2] * (m[:, 1, 0] * m[:, 2, 1] - m[:, 1, 1] * m[:, 2, 0]))


def orthogonalize(matrix: Tensor, iterations: int = 6, tolerance: float | None = None
                  ) -> Tensor:
    """`orthogonalize_svd`, computed fast for matrices near a rotation.

    The orthogonal polar factor U Vᵀ is the limit of the Newton-Schulz iteration
    X ← X (3I − XᵀX) / 2 (matrix products only, quadratic convergence for singular values
    in (0, √3)). Matrices that have not converged after `iterations` steps (max |XᵀX − I|
    above `tolerance`, default 100 ulp of the dtype), or whose determinant is not
    positive, go through the SVD.
    """
    if tolerance is None:
        tolerance = 100 * torch.finfo(matrix.dtype).eps
    flat = matrix.reshape(-1, 3, 3)
    eye = torch.eye(3, dtype=flat.dtype, device=flat.device)
    # Scaled to a Frobenius norm of √3 (a rotation's): every singular value is then <= √3.
    x = flat * (3 ** 0.5 / torch.linalg.matrix_norm(flat).clamp_min(1e-12))[:, None, None]
    for _ in range(iterations):
        x = 0.5 * x @ (3 * eye - x.transpose(-1, -2) @ x)
    residual = (x.transpose(-1, -2) @ x - eye).abs().amax(dim=(-2, -1))
    bad = (residual > tolerance) | (_det3(flat) <= 0) | ~torch.isfinite(residual)
    if bad.any():
        x = x.clone()
        x[bad] = orthogonalize_svd(flat[bad])
    return x.reshape(matrix.shape)
