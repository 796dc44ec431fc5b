"""Rigid poses in the world frame."""

from dataclasses import dataclass

import numpy as np

from perception.rotations import rotation_from_quat


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class Pose:
    """Pose of a body frame in the world frame."""

    position_m: np.ndarray
    """Shape (3,)."""
    quat_wxyz: np.ndarray
    """Unit quaternion, shape (4,)."""

    def __post_init__(self) -> None:
        quat = np.asarray(self.quat_wxyz, dtype=float)
        object.__setattr__(self, "position_m", _frozen(self.position_m))
        object.__setattr__(self, "quat_wxyz", _frozen(quat / np.linalg.norm(quat)))

    @property
    def rotation(self) -> np.ndarray:
        """Rotation matrix, shape (3, 3), read-only (computed once: refinement asks every
        predicted object's many times)."""
        cached = self.__dict__.get("_rotation")
        if cached is None:
            cached = _frozen(rotation_from_quat(self.quat_wxyz))
            object.__setattr__(self, "_rotation", cached)  # frozen: a cache, not state
        return cached

    def transform_points(self, points_local_m: np.ndarray) -> np.ndarray:
        """Maps points (N, 3) from the body frame into the world frame."""
        return points_local_m @ self.rotation.T + self.position_m

    def with_position(self, position_m: np.ndarray) -> "Pose":
        return Pose(position_m, self.quat_wxyz)

    @property
    def yaw_rad(self) -> float:
        """Heading of the body's x axis about world z."""
        rotation = self.rotation
        return float(np.arctan2(rotation[1, 0], rotation[0, 0]))

