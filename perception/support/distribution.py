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


def _quat_multiply(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """Hamilton products of quaternions [w, x, y, z], shapes (m, 4) and (4,) -> (m, 4)."""
    w1, x1, y1, z1 = np.moveaxis(left, -1, 0)
    w2, x2, y2, z2 = right
    return np.stack(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ],
        axis=-1,
    )


def _quat_from_rotation_vectors(rotvec: np.ndarray) -> np.ndarray:
    """Quaternions (m, 4) of rotation vectors (m, 3); exactly [1, 0, 0, 0] for zero vectors."""
    angle = np.linalg.norm(rotvec, axis=1)
    scale = np.where(angle > 0.0, np.sin(angle / 2.0) / np.where(angle > 0, angle, 1.0), 0.0)
    return np.column_stack([np.cos(angle / 2.0), rotvec * scale[:, None]])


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
        quats = _quat_multiply(_quat_from_rotation_vectors(rotvec), np.asarray(self.pose.quat_wxyz))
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
