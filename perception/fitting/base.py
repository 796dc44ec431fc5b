"""What every RANSAC primitive model provides, and the hypotheses it produces.

A model turns minimal sample sets into hypotheses (Algorithm 1's `fitModel`), measures
point-to-surface distances (`computePointError`), and maps its hypotheses to a state
vector in which weighted means and covariances are meaningful (§3.2).
"""

import abc
from dataclasses import dataclass

import numpy as np

from perception.fitting.parameters import FitParameters
from perception.pose import Pose
from perception.primitives import Primitive


@dataclass(frozen=True)
class Cloud:
    """A validated segment: finite points (N, 3) [m] and unit normals (N, 3)."""

    points_m: np.ndarray
    normals: np.ndarray
    smooth: np.ndarray
    """Points (N,) away from edges (low PCA surface variation), whose normals are
    trusted by guided sampling."""


@dataclass(frozen=True)
class HypothesisSet:
    """All hypotheses of one primitive type, one per RANSAC iteration (H = j_max).

    Every hypothesis is a posed shape: `centres_m` (H, 3), `rotations` (H, 3, 3) with
    the local axes as columns (box: face normals; cylinder: local z is the axis;
    sphere: identity) and `sizes_m` (H, k) (box: full extents along local x, y, z;
    cylinder: radius, height; sphere: radius). Rows with `valid` False (degenerate
    samples) carry no shape and have infinite error.
    """

    shape: str
    sample_indices: np.ndarray
    """Indices into the scored cloud of each minimal sample set, (H, n_MSS)."""
    centres_m: np.ndarray
    rotations: np.ndarray
    sizes_m: np.ndarray
    valid: np.ndarray
    errors: np.ndarray | None = None
    """ε per hypothesis (H,): mean over all points of min(d², δ²) / δ², in [0, 1]."""
    inlier_counts: np.ndarray | None = None
    """Points within δ of each hypothesis' surface, (H,)."""
    states: np.ndarray | None = None
    """Canonical state vectors (H, D) (NaN rows where invalid); see the model."""
    weights: np.ndarray | None = None
    """Normalised Boltzmann weights (H,), zero where invalid."""


class PrimitiveModel(abc.ABC):
    """One primitive type's RANSAC hypothesis generator and state parametrisation."""

    shape: str
    sample_size: int
    state_names: tuple[str, ...]

    @abc.abstractmethod
    def sample(
        self, cloud: Cloud, count: int, rng: np.random.Generator, parameters: FitParameters
    ) -> tuple[np.ndarray, np.ndarray]:
        """Minimal sample sets: indices (count, sample_size) and a drawable mask (count,)."""

    @abc.abstractmethod
    def propose(
        self, cloud: Cloud, indices: np.ndarray, ok: np.ndarray, parameters: FitParameters
    ) -> HypothesisSet:
        """One hypothesis per sample set; degenerate ones are marked invalid."""

    @abc.abstractmethod
    def distances_m(self, hypotheses: HypothesisSet, points_m: np.ndarray) -> np.ndarray:
        """Unsigned distances (H, N) of points (N, 3) to each hypothesis' surface."""

    @abc.abstractmethod
    def states(
        self, hypotheses: HypothesisSet, weights: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Canonical states (H, D) of the valid hypotheses (NaN elsewhere) and the mean
        rotation (3, 3) their orientation parts are relative to (orientation mean 0)."""

    @abc.abstractmethod
    def realize(
        self, state: np.ndarray, mean_rotation: np.ndarray, min_size_m: float
    ) -> tuple[Primitive, Pose]:
        """The concrete primitive and pose of a state vector (D,)."""


def draw_from_masks(
    masks: np.ndarray, rng: np.random.Generator, count: int = 1
) -> tuple[np.ndarray, np.ndarray]:
    """For each row of `masks` (H, N), `count` (1 or 2) distinct column indices drawn
    uniformly among the True entries: indices (H, count) and whether the row had enough
    (H,). Rows without enough entries get arbitrary indices."""
    if count not in (1, 2):
        raise ValueError(f"count must be 1 or 2, got {count}")
    rows, n = masks.shape
    cumulative = np.cumsum(masks, axis=1)  # (H, N)
    available = cumulative[:, -1]
    ranks = [np.floor(rng.random(rows) * available).astype(np.int64)]
    if count == 2:
        second = np.floor(rng.random(rows) * np.maximum(available - 1, 0)).astype(np.int64)
        ranks.append(second + (second >= ranks[0]))
    # Rows shifted apart so one sorted search finds the (rank + 1)-th True of every row.
    offsets = np.arange(rows) * (n + 1)
    flat = (cumulative + offsets[:, None]).ravel()
    chosen = [np.searchsorted(flat, rank + 1 + offsets) - np.arange(rows) * n for rank in ranks]
    indices = np.clip(np.column_stack(chosen), 0, n - 1)
    return indices, available >= count


def draw_uniform(
    point_count: int, rows: int, count: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """`count` indices out of `point_count` for each of `rows` sample sets, and whether
    they are distinct (H,); sets with repeats are to be skipped."""
    indices = rng.integers(0, point_count, size=(rows, count))
    ordered = np.sort(indices, axis=1)
    return indices, np.all(ordered[:, 1:] != ordered[:, :-1], axis=1)


def weighted_mean_covariance(
    states: np.ndarray, weights: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Weighted mean (D,) and unbiased weighted covariance (D, D) of states (H, D) with
    normalised weights (H,) (§3.2): Σ w (x - μ)(x - μ)^T / (1 - Σ w²).

    A single dominating hypothesis (Σ w² = 1) gives a zero covariance.
    """
    mean = weights @ states
    centred = states - mean
    scatter = (weights[:, None] * centred).T @ centred
    denominator = 1.0 - float(np.sum(weights**2))
    if denominator <= 1e-12:
        return mean, np.zeros_like(scatter)
    covariance = scatter / denominator
    return mean, 0.5 * (covariance + covariance.T)
