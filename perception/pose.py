"""Rigid poses in the world frame."""

from dataclasses import dataclass

import numpy as np


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array


def quat_from_yaw(yaw_rad: float) -> np.ndarray:
    """Quaternion [w, x, y, z] of a rotation by `yaw_rad` about world z."""
    return np.array([np.cos(yaw_rad / 2.0), 0.0, 0.0, np.sin(yaw_rad / 2.0)])


def rotation_from_quat(quat_wxyz: np.ndarray) -> np.ndarray:
    """3x3 rotation matrix of a unit quaternion [w, x, y, z]."""
    w, x, y, z = quat_wxyz / np.linalg.norm(quat_wxyz)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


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


def quat_from_rotation(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion [w, x, y, z] of a 3x3 rotation matrix (w >= 0)."""
    # Shepperd's method: pick the largest diagonal term for numerical stability.
    m = rotation
    trace = np.trace(m)
    if trace > 0:
        s = 2.0 * np.sqrt(1.0 + trace)
        quat = [s / 4, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        quat = [(m[2, 1] - m[1, 2]) / s, s / 4, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        quat = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, s / 4, (m[1, 2] + m[2, 1]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        quat = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, s / 4]
    quat = np.array(quat)
    return quat if quat[0] >= 0 else -quat
