"""Cylinder primitive."""

from dataclasses import dataclass

import numpy as np

from perception.primitives.base import Primitive


@dataclass(frozen=True)
class Cylinder(Primitive):
    """Cylinder with its axis along local z."""

    radius_m: float
    height_m: float
    shape = "cylinder"

    @property
    def volume_m3(self) -> float:
        return float(np.pi * self.radius_m**2 * self.height_m)

    @property
    def bounding_radius_m(self) -> float:
        return float(np.hypot(self.radius_m, self.height_m / 2.0))

    @property
    def bounding_size_m(self) -> tuple[float, float, float]:
        return (2.0 * self.radius_m, 2.0 * self.radius_m, float(self.height_m))

    def half_height_m(self, rotation: np.ndarray) -> float:
        axis_z = abs(float(rotation[2, 2]))
        return self.height_m / 2.0 * axis_z + self.radius_m * np.sqrt(max(0.0, 1.0 - axis_z**2))

    def surface_points_m(self, resolution: int = 24) -> np.ndarray:
        angles = np.linspace(0.0, 2.0 * np.pi, resolution, endpoint=False)
        rim = np.stack([np.cos(angles), np.sin(angles)], axis=1) * self.radius_m
        top = np.column_stack([rim, np.full(resolution, self.height_m / 2.0)])
        bottom = np.column_stack([rim, np.full(resolution, -self.height_m / 2.0)])
        return np.vstack([top, bottom])

    def mujoco_size(self) -> list[float]:
        return [self.radius_m, self.height_m / 2.0]

    def to_size_list(self) -> list[float]:
        return [self.radius_m, self.height_m]
