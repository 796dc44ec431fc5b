"""Sphere primitive."""

from dataclasses import dataclass

import numpy as np

from perception.primitives.base import Primitive


@dataclass(frozen=True)
class Sphere(Primitive):
    radius_m: float
    shape = "sphere"

    @property
    def volume_m3(self) -> float:
        return float(4.0 / 3.0 * np.pi * self.radius_m**3)

    @property
    def bounding_radius_m(self) -> float:
        return self.radius_m

    @property
    def bounding_size_m(self) -> tuple[float, float, float]:
        return (2.0 * self.radius_m,) * 3

    def half_height_m(self, rotation: np.ndarray) -> float:
        return self.radius_m

    def surface_points_m(self, resolution: int = 24) -> np.ndarray:
        # Latitude-longitude points; enough for footprints and hulls.
        polar = np.linspace(0.0, np.pi, resolution // 2 + 1)
        azimuth = np.linspace(0.0, 2.0 * np.pi, resolution, endpoint=False)
        polar, azimuth = np.meshgrid(polar, azimuth)
        directions = np.stack(
            [np.sin(polar) * np.cos(azimuth), np.sin(polar) * np.sin(azimuth), np.cos(polar)],
            axis=-1,
        ).reshape(-1, 3)
        return directions * self.radius_m

    def mujoco_size(self) -> list[float]:
        return [self.radius_m]

    def to_size_list(self) -> list[float]:
        return [self.radius_m]
