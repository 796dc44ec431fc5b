"""Distributions over one object's geometry (thesis §3.1) that the Monte-Carlo estimate samples.

The perception pipeline's RANSAC fitting provides its own distributions; `GaussianGeometry`
perturbs a known (ground-truth) geometry, for simulated perception noise and for tests.
"""

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from perception.errors import InputError
from perception.pose import Pose
from perception.primitives import Primitive, primitive_from_size
from perception.rotations import quat_from_rotvecs, quat_multiply
from perception.scene import SceneObject
from perception.support.samples import PosedPrimitive

_SIZE_MIN_M = 1e-3
"""Sampled sizes are clipped to at least this, so a noisy primitive stays a solid."""


@runtime_checkable
class GeometryDistribution(Protocol):
    """P(t, x | o) of one object: draws concrete primitives with poses (thesis Alg. 3)."""

    def sample(self, rng: np.random.Generator, m: int) -> Sequence[PosedPrimitive]:
        """m independent samples of the object's geometry; `(Primitive, Pose)` pairs also do."""
        ...


@dataclass(frozen=True)
class GeometryNoise:
    """Independent Gaussian noise on an object's pose and size (standard deviations)."""

    position_std_m: float = 0.0
    """Per world axis."""
    yaw_std_rad: float = 0.0
    """Rotation about world z."""
    tilt_std_rad: float = 0.0
    """Rotation about world x and about world y, each."""
    size_std_m: float = 0.0
    """Per size entry (box extents; cylinder radius and height; sphere radius)."""

    def __post_init__(self) -> None:
        values = (self.position_std_m, self.yaw_std_rad, self.tilt_std_rad, self.size_std_m)
        if not all(np.isfinite(v) and v >= 0.0 for v in values):
            raise InputError(f"geometry noise standard deviations must be >= 0; got {self}")


SINGLE_VIEW_NOISE = GeometryNoise(
    position_std_m=0.004, yaw_std_rad=0.03, tilt_std_rad=0.01, size_std_m=0.004
)
"""Noise put on true geometry when no perception runs: about the centre and extent errors
of single-view fitting (thesis §3.4), so `prob` has uncertainty to integrate over."""


@dataclass(frozen=True)
class GaussianGeometry:
    """A primitive at a pose, perturbed by `noise`; the type never changes."""

    primitive: Primitive
    pose: Pose
    noise: GeometryNoise = GeometryNoise()

    @classmethod
    def from_object(
        cls, obj: SceneObject, noise: GeometryNoise = GeometryNoise()
    ) -> "GaussianGeometry":
        return cls(obj.primitive, obj.pose, noise)

    def sample(self, rng: np.random.Generator, m: int) -> list[PosedPrimitive]:
        noise = self.noise
        positions = self.pose.position_m + rng.normal(0.0, noise.position_std_m, (m, 3))
        rotvec = np.column_stack(
            [rng.normal(0.0, noise.tilt_std_rad, (m, 2)), rng.normal(0.0, noise.yaw_std_rad, m)]
        )
        # World-frame perturbation: q_sample = q_noise * q_mean.
        quats = quat_multiply(quat_from_rotvecs(rotvec), np.asarray(self.pose.quat_wxyz))
        size = np.asarray(self.primitive.to_size_list(), dtype=float)
        sizes = np.maximum(size + rng.normal(0.0, noise.size_std_m, (m, size.size)), _SIZE_MIN_M)
        if noise.size_std_m == 0.0:
            primitives = [self.primitive] * m
        else:
            primitives = [primitive_from_size(self.primitive.shape, list(s)) for s in sizes]
        return [
            PosedPrimitive(p, Pose(x, q))
            for p, x, q in zip(primitives, positions, quats, strict=True)
        ]
