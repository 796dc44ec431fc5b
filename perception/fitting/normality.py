"""Henze–Zirkler test of multivariate normality (thesis Appendix C), for checking that
RANSAC hypotheses follow the Gaussians of eq. 3.6.

HZ_β = (1/n) Σ_jk e^{-β² D_jk / 2} - 2 (1 + β²)^{-d/2} Σ_j e^{-β² D_j / (2 (1 + β²))}
       + n (1 + 2β²)^{-d/2}
with Mahalanobis distances D_jk between samples and D_j to the mean (covariance with
1/n normalisation) and β = 2^{-1/2} ((2d + 1) n / 4)^{1/(d + 4)}. Under normality HZ_β
is approximately log-normal with the moments of Henze and Zirkler (1990); the p value
is its upper tail. Weighted samples use weighted moments and sums with n = 1 / Σ w²
(the effective sample size); with equal weights this is the standard test.
"""

import warnings
from dataclasses import dataclass

import numpy as np
from scipy import stats

from perception.errors import InputError
from perception.fitting.base import HypothesisSet


@dataclass(frozen=True)
class NormalityResult:
    statistic: float
    """HZ_β."""
    p_value: float
    beta: float
    """The smoothing parameter β of Appendix C."""
    sample_size: float
    """n (effective sample size for weighted samples)."""
    dimension: int
    """d: rank of the sample covariance (constant directions are left out)."""

    def rejects_normality(self, alpha: float = 0.05) -> bool:
        return self.p_value < alpha


def henze_zirkler(samples: np.ndarray, weights: np.ndarray | None = None) -> NormalityResult:
    """Henze–Zirkler test of samples (n, d), optionally with weights (n,) (normalised here)."""
    x = np.asarray(samples, dtype=float)
    if x.ndim != 2 or len(x) < 3 or not np.all(np.isfinite(x)):
        raise InputError(f"henze_zirkler: need finite samples of shape (n >= 3, d), got {x.shape}")
    if weights is None:
        w = np.full(len(x), 1.0 / len(x))
    else:
        w = np.asarray(weights, dtype=float)
        if w.shape != (len(x),) or np.any(w < 0.0) or w.sum() <= 0.0:
            raise InputError("henze_zirkler: weights must be non-negative, shape (n,), not all 0")
        keep = w > 0.0
        x, w = x[keep], w[keep] / w[keep].sum()
    n = 1.0 / float(np.sum(w**2))
    mean = w @ x
    centred = x - mean
    covariance = (w[:, None] * centred).T @ centred
    # Whiten in the covariance's range; constant directions carry no information.
    values, vectors = np.linalg.eigh(covariance)
    keep = values > 1e-12 * max(values.max(), 1e-300)
    if not keep.all():
        warnings.warn(
            f"henze_zirkler: {int((~keep).sum())} constant directions dropped",
            RuntimeWarning,
            stacklevel=2,
        )
    if not keep.any():
        raise InputError("henze_zirkler: samples are all equal")
    z = centred @ (vectors[:, keep] / np.sqrt(values[keep]))
    d = int(keep.sum())
    beta = (1.0 / np.sqrt(2.0)) * ((2 * d + 1) * n / 4.0) ** (1.0 / (d + 4))
    b2 = beta**2
    squared = np.sum(z**2, axis=1)  # D_j
    pairwise = squared[:, None] + squared[None, :] - 2.0 * z @ z.T  # D_jk
    term_pairs = n * float(w @ np.exp(-b2 / 2.0 * np.maximum(pairwise, 0.0)) @ w)
    term_single = (
        2.0 * n * (1.0 + b2) ** (-d / 2.0) * float(w @ np.exp(-b2 / (2.0 * (1.0 + b2)) * squared))
    )
    statistic = term_pairs - term_single + n * (1.0 + 2.0 * b2) ** (-d / 2.0)
    # Log-normal approximation of the null distribution (Henze & Zirkler 1990).
    a = 1.0 + 2.0 * b2
    mu = 1.0 - a ** (-d / 2.0) * (1.0 + d * b2 / a + d * (d + 2) * b2**2 / (2.0 * a**2))
    wb = (1.0 + b2) * (1.0 + 3.0 * b2)
    sigma2 = (
        2.0 * (1.0 + 4.0 * b2) ** (-d / 2.0)
        + 2.0
        * a ** (-d)
        * (1.0 + 2.0 * d * b2**2 / a**2 + 3.0 * d * (d + 2) * b2**4 / (4.0 * a**4))
        - 4.0
        * wb ** (-d / 2.0)
        * (1.0 + 3.0 * d * b2**2 / (2.0 * wb) + d * (d + 2) * b2**4 / (2.0 * wb**2))
    )
    log_mean = np.log(np.sqrt(mu**4 / (sigma2 + mu**2)))
    log_std = np.sqrt(np.log((sigma2 + mu**2) / mu**2))
    p_value = float(stats.lognorm.sf(statistic, s=log_std, scale=np.exp(log_mean)))
    return NormalityResult(float(statistic), p_value, float(beta), float(n), d)


def hypothesis_normality(hypotheses: HypothesisSet) -> NormalityResult:
    """The test of Appendix C on one type's Boltzmann-weighted RANSAC states."""
    if hypotheses.states is None or hypotheses.weights is None:
        raise InputError(f"{hypotheses.shape}: hypotheses carry no states (no valid hypothesis)")
    valid = hypotheses.valid
    return henze_zirkler(hypotheses.states[valid], hypotheses.weights[valid])
