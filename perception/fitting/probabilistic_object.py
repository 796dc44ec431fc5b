"""The probabilistic object representation P(t, x | o) = P(t | o) · N(x; μ_t, Σ_t)
(thesis §3.1, eqs. 3.1–3.7) and sampling concrete primitives from it (Algorithm 3)."""

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from perception.errors import InputError
from perception.fitting.base import PrimitiveModel
from perception.pose import Pose
from perception.primitives import Primitive


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class StateGaussian:
    """N(μ_t, Σ_t) over one primitive type's state vector (layout: the model's docstring,
    names in `state_names`); orientations are tangent vectors at `mean_rotation`."""

    model: PrimitiveModel
    mean: np.ndarray
    """μ_t, shape (D,)."""
    covariance: np.ndarray
    """Σ_t, shape (D, D)."""
    mean_rotation: np.ndarray
    """Rotation (3, 3) the state's orientation part is relative to (identity for spheres)."""
    effective_sample_size: float
    """1 / Σ w² of the Boltzmann weights behind the estimate."""
    min_size_m: float = 0.001
    """Sizes drawn below this are clipped to it."""

    def __post_init__(self) -> None:
        for name in ("mean", "covariance", "mean_rotation"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))

    @property
    def shape(self) -> str:
        return self.model.shape

    @property
    def state_names(self) -> tuple[str, ...]:
        return self.model.state_names

    @property
    def standard_deviations(self) -> dict[str, float]:
        """Marginal standard deviation of each state component, by name."""
        return dict(zip(self.state_names, np.sqrt(np.diag(self.covariance)).tolist(), strict=True))

    def realize(self, state: np.ndarray) -> tuple[Primitive, Pose]:
        """The primitive and pose of a state vector (D,)."""
        return self.model.realize(
            np.asarray(state, dtype=float), self.mean_rotation, self.min_size_m
        )

    def sample_states(self, rng: np.random.Generator, count: int) -> np.ndarray:
        """States (count, D) drawn from N(μ, Σ)."""
        return rng.multivariate_normal(self.mean, self.covariance, size=count, method="eigh")


@dataclass(frozen=True)
class ProbabilisticObject:
    """One object's distribution over primitive type and state.

    `type_probabilities` is P(t | o) (eq. 3.5) over the fitted types (summing to 1);
    `gaussians[t]` is P(x | t, o) (eq. 3.6) for every type that had a valid hypothesis.
    """

    type_probabilities: Mapping[str, float]
    gaussians: Mapping[str, StateGaussian]

    def __post_init__(self) -> None:
        probabilities = {k: float(v) for k, v in self.type_probabilities.items()}
        missing = [k for k, p in probabilities.items() if p > 0.0 and k not in self.gaussians]
        if missing:
            raise InputError(f"ProbabilisticObject: types {missing} have P > 0 but no Gaussian")
        total = sum(probabilities.values())
        if not np.isclose(total, 1.0):
            raise InputError(f"ProbabilisticObject: P(t) sums to {total}, expected 1")
        object.__setattr__(self, "type_probabilities", MappingProxyType(probabilities))
        object.__setattr__(self, "gaussians", MappingProxyType(dict(self.gaussians)))

    @property
    def most_probable_shape(self) -> str:
        return max(self.type_probabilities, key=self.type_probabilities.__getitem__)

    def mean_primitive(self, shape: str | None = None) -> tuple[Primitive, Pose]:
        """The primitive and pose at μ_t of `shape` (default: the most probable type)."""
        shape = self.most_probable_shape if shape is None else shape
        if shape not in self.gaussians:
            raise InputError(f"no Gaussian for shape {shape!r}; fitted: {sorted(self.gaussians)}")
        gaussian = self.gaussians[shape]
        return gaussian.realize(gaussian.mean)

    def sample(self, rng: np.random.Generator, m: int) -> list[tuple[Primitive, Pose]]:
        """m concrete primitives: t ~ P(t | o), then x ~ N(μ_t, Σ_t) (Algorithm 3)."""
        if m < 0:
            raise InputError(f"sample: m must be >= 0, got {m}")
        shapes = [s for s, p in self.type_probabilities.items() if p > 0.0]
        probabilities = np.array([self.type_probabilities[s] for s in shapes])
        drawn = rng.choice(len(shapes), size=m, p=probabilities / probabilities.sum())
        samples: list[tuple[Primitive, Pose] | None] = [None] * m
        for k, shape in enumerate(shapes):
            where = np.flatnonzero(drawn == k)
            if len(where) == 0:
                continue
            gaussian = self.gaussians[shape]
            for slot, state in zip(where, gaussian.sample_states(rng, len(where)), strict=True):
                samples[slot] = gaussian.realize(state)
        return samples  # type: ignore[return-value]
