"""Rotations in one place: quaternions are [w, x, y, z] (scalar first, MuJoCo's order),
rotation matrices 3x3 with the body axes as columns, batches in leading dimensions.

The conversions are scipy's `Rotation` where they were written on it (rotation vectors,
averaging), closed forms where every pose goes through them (`rotation_from_quat`,
`quat_from_rotation`), and MuJoCo's where the robot models are built with it. They are not
all on scipy yet because scipy's results differ in the last bits (93 % of 2,000 random
quaternions give another matrix), which changes simulated trajectories and so every run
record (docs/DESIGN.md §1.1).
"""

import numpy as np

__all__ = ["angle_between_quats_rad", "axis_angle_matrix", "axis_angle_matrix_mujoco",
           "exp_so3", "frame_from_axis", "log_so3", "matrix_to_quat", "quat_from_rotation",
           "quat_from_rotvecs", "quat_from_yaw", "quat_multiply", "quat_wxyz_from_rotation",
           "rotation_between", "rotation_from_quat", "rpy_to_matrix"]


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


def quat_wxyz_from_rotation(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion [w, x, y, z] (w >= 0) of a rotation matrix (3, 3)."""
    from scipy.spatial.transform import Rotation  # scipy.spatial: 0.7 s to import

    quat = Rotation.from_matrix(np.array(rotation, dtype=float)).as_quat(scalar_first=True)
    return quat if quat[0] >= 0.0 else -quat


def exp_so3(rotvec: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of rotation vectors (..., 3) [rad]."""
    from scipy.spatial.transform import Rotation  # scipy.spatial: 0.7 s to import

    rotvec = np.array(rotvec, dtype=float)  # a writable copy (SciPy rejects read-only input)
    flat = Rotation.from_rotvec(rotvec.reshape(-1, 3)).as_matrix()
    return flat.reshape(*rotvec.shape[:-1], 3, 3)


def log_so3(rotation: np.ndarray) -> np.ndarray:
    """Rotation vectors (..., 3) [rad] of rotation matrices (..., 3, 3)."""
    from scipy.spatial.transform import Rotation  # scipy.spatial: 0.7 s to import

    rotation = np.array(rotation, dtype=float)
    flat = Rotation.from_matrix(rotation.reshape(-1, 3, 3)).as_rotvec()
    return flat.reshape(*rotation.shape[:-2], 3)


def rotation_between(source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Smallest rotations (H, 3, 3) taking unit vectors `source` (H, 3) onto `target` (H, 3).

    Antiparallel pairs get a half turn about an axis perpendicular to `source`.
    """
    source = np.atleast_2d(source)
    target = np.atleast_2d(target)
    axis = np.cross(source, target)
    sin = np.linalg.norm(axis, axis=1)
    cos = np.clip(np.einsum("hi,hi->h", source, target), -1.0, 1.0)
    angle = np.arctan2(sin, cos)
    unit = np.divide(axis, sin[:, None], out=np.zeros_like(axis), where=sin[:, None] > 1e-12)
    # Antiparallel (or identical) vectors: any perpendicular axis serves.
    perpendicular = np.cross(source, np.array([1.0, 0.0, 0.0]))
    small = np.linalg.norm(perpendicular, axis=1) < 1e-6
    perpendicular[small] = np.cross(source[small], np.array([0.0, 1.0, 0.0]))
    perpendicular /= np.linalg.norm(perpendicular, axis=1, keepdims=True)
    unit = np.where((sin <= 1e-12)[:, None], perpendicular, unit)
    return exp_so3(unit * angle[:, None])


def frame_from_axis(axis: np.ndarray) -> np.ndarray:
    """Rotations (H, 3, 3) whose local z is `axis` (H, 3): the smallest turn from world z."""
    axis = np.atleast_2d(axis)
    world_z = np.broadcast_to(np.array([0.0, 0.0, 1.0]), axis.shape)
    return rotation_between(world_z, axis)


def quat_multiply(left: np.ndarray, right: np.ndarray) -> np.ndarray:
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


def quat_from_rotvecs(rotvec: np.ndarray) -> np.ndarray:
    """Quaternions (m, 4) of rotation vectors (m, 3); exactly [1, 0, 0, 0] for zero vectors."""
    angle = np.linalg.norm(rotvec, axis=1)
    scale = np.where(angle > 0.0, np.sin(angle / 2.0) / np.where(angle > 0, angle, 1.0), 0.0)
    return np.column_stack([np.cos(angle / 2.0), rotvec * scale[:, None]])


def angle_between_quats_rad(quat_a: np.ndarray, quat_b: np.ndarray) -> np.ndarray:
    """Angle between unit quaternions, row-wise for arrays of shape (N, 4)."""
    dots = np.abs(np.sum(quat_a * quat_b, axis=-1))
    return 2.0 * np.arccos(np.clip(dots, -1.0, 1.0))


def rpy_to_matrix(rpy: np.ndarray) -> np.ndarray:
    """R = Rz(yaw) · Ry(pitch) · Rx(roll)."""
    roll, pitch, yaw = rpy
    cr, sr, cp, sp, cy, sy = (
        np.cos(roll),
        np.sin(roll),
        np.cos(pitch),
        np.sin(pitch),
        np.cos(yaw),
        np.sin(yaw),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def axis_angle_matrix(axis: np.ndarray, angle_rad: float) -> np.ndarray:
    """Rotation by `angle_rad` about the unit vector `axis` (Rodrigues)."""
    x, y, z = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + np.sin(angle_rad) * k + (1.0 - np.cos(angle_rad)) * (k @ k)


def matrix_to_quat(rotation: np.ndarray) -> np.ndarray:
    """3x3 rotation -> unit quaternion [w, x, y, z] with w >= 0 (MuJoCo's mju_mat2Quat)."""
    import mujoco  # MuJoCo only where its conversions are used: perception needs none

    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rotation, dtype=float).ravel())
    return quat if quat[0] >= 0 else -quat


def axis_angle_matrix_mujoco(axis: np.ndarray, angle_rad: float) -> np.ndarray:
    """Rotation by `angle_rad` about `axis`, through MuJoCo's quaternion (the hand frames
    were built with it; `axis_angle_matrix` differs in the last bits)."""
    import mujoco

    quat = np.zeros(4)
    mujoco.mju_axisAngle2Quat(quat, np.asarray(axis, dtype=float), angle_rad)
    matrix = np.zeros(9)
    mujoco.mju_quat2Mat(matrix, quat)
    return matrix.reshape(3, 3)
