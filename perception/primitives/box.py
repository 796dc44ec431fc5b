"""Box primitive."""

import itertools
from dataclasses import dataclass

import numpy as np

from perception.primitives.base import Primitive


@dataclass(frozen=True)
class Box(Primitive):
    """Box with full extents `size_m` along its local x, y, z."""

    size_m: tuple[float, float, float]
    shape = "box"

    @property
    def volume_m3(self) -> float:
        return float(np.prod(self.size_m))

    @property
    def bounding_radius_m(self) -> float:
        return float(np.linalg.norm(self.size_m) / 2.0)

    @property
    def bounding_size_m(self) -> tuple[float, float, float]:
        return tuple(float(s) for s in self.size_m)

    def half_height_m(self, rotation: np.ndarray) -> float:
        return float(np.abs(rotation[2]) @ np.asarray(self.size_m) / 2.0)

    def surface_points_m(self, resolution: int = 24) -> np.ndarray:
        corners = np.array(list(itertools.product((-0.5, 0.5), repeat=3)))
        return corners * np.asarray(self.size_m)

    def mujoco_size(self) -> list[float]:
        return [s / 2.0 for s in self.size_m]

    def to_size_list(self) -> list[float]:
        return list(self.size_m)
