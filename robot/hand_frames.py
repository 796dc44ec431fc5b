"""Hand frames of ARMAR-6 and ARMAR-III: TCP rotations for a fingers-down hand or a hand
pointing along a direction, and the finger and palm corners relative to the TCP.

Fingers down (`fingers_down_rotation`): ARMAR-6's fingers hang vertically from a level
palm; ARMAR-III's hand is pitched 40 deg, fingertips forward (`FINGERS_DOWN_TILT_RAD`),
because its wrist cannot point the fingers straight down.
"""

from __future__ import annotations

import functools

import mujoco
import numpy as np

from perception.rotations import axis_angle_matrix_mujoco
from robot.models.hands import HAND_GEOMETRY, finger_box_corners_m, palm_box_corners_m
from robot.models.mjcf_builder import build_robot_spec
from robot.models.robot_data import RobotName, Side

# Hand axes (in the palm body frame) for a fingers-down hand: `down` points from the palm
# to the fingertips, `heading` is the horizontal axis that yaw 0 aligns with a direction.
FINGERS_DOWN_AXES: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    "armar6": ((0.0, -1.0, 0.0), (1.0, 0.0, 0.0)),  # fingers hang along -y, x distal
    "armar3": ((0.0, 0.0, 1.0), (-1.0, 0.0, 0.0)),  # fingers past the palm along z
}
FINGERS_DOWN_TILT_RAD: dict[str, float] = {"armar6": 0.0, "armar3": 0.70}
"""How far the `down` axis is pitched from the vertical towards the heading (fingertips ahead).

ARMAR-III's fingers extend along its hand's distal axis, and its wrist (Wrist 1 +-0.5 rad,
Wrist 2 -0.54..0.89 rad) cannot bend that axis vertical except at a wrist limit in a thin
band of arm postures: with the hand pointing straight down it reaches almost nothing at
table height. Pitched 40 deg (forearm pointing down-forward, wrist near its middle), the
hand reaches the table front; the data's own grasp frames (`GCP`, `TCP Power`) are turned
45 deg the same way. The pitch is about the gripper's closing axis, so the fingers still
close horizontally. ARMAR-6's fingers hang from the palm, so its hand stays level."""


@functools.cache
def robot_model(robot: RobotName) -> mujoco.MjModel:
    """The robot's own compiled model (no scene), built once per robot."""
    return build_robot_spec(robot).compile()


def fingers_down_rotation(robot: RobotName, side: Side, heading_rad: float) -> np.ndarray:
    """World rotation (3x3) of the `side` TCP site for a fingers-down hand.

    The hand's heading axis points along the horizontal direction `heading_rad`; for a
    robot with `FINGERS_DOWN_TILT_RAD` > 0 the hand is then pitched about the horizontal
    axis across the heading, fingertips forward (and the heading axis forward-up).
    """
    spec_model = robot_model(robot)
    site = spec_model.site(f"tcp_{side}")
    tcp_in_palm = np.zeros(9)
    mujoco.mju_quat2Mat(tcp_in_palm, site.quat)
    down, heading = (np.array(a) for a in FINGERS_DOWN_AXES[robot])
    world_heading = np.array([np.cos(heading_rad), np.sin(heading_rad), 0.0])
    # palm frame -> world: `down` -> -z, `heading` -> world_heading
    palm_axes = np.column_stack([heading, down, np.cross(heading, down)])
    world_axes = np.column_stack(
        [world_heading, [0.0, 0.0, -1.0], np.cross(world_heading, [0.0, 0.0, -1.0])]
    )
    palm_in_world = axis_angle_matrix_mujoco(np.cross(world_heading, [0.0, 0.0, 1.0]),
                                   FINGERS_DOWN_TILT_RAD[robot]) @ world_axes @ palm_axes.T
    return palm_in_world @ tcp_in_palm.reshape(3, 3)


def finger_points_m(
    robot: RobotName, side: Side, tcp_rotation: np.ndarray, closing_m: float | None = None
) -> np.ndarray:
    """Corners of both fingers relative to the TCP, in world axes, shape (16, 3) [m].

    `tcp_rotation` is the TCP site's world rotation (3x3); `closing_m` each finger's
    closing travel (default: closed). The support of the closed fingers' points along a
    direction is how far the finger paddle leads the TCP when pushing that way.
    """
    closing = HAND_GEOMETRY[robot].stroke_m if closing_m is None else closing_m
    return hand_frame_points_m(robot, side, tcp_rotation,
                               finger_box_corners_m(robot, side, closing))


def palm_points_m(robot: RobotName, side: Side, tcp_rotation: np.ndarray) -> np.ndarray:
    """Corners of the palm box relative to the TCP, in world axes, shape (8, 3) [m]."""
    return hand_frame_points_m(robot, side, tcp_rotation, palm_box_corners_m(robot, side))


def hand_frame_points_m(
    robot: RobotName, side: Side, tcp_rotation: np.ndarray, points_in_palm: np.ndarray
) -> np.ndarray:
    """Points (N, 3) given in the palm link frame, relative to the TCP in world axes [m]
    (the palm link's origin, [0, 0, 0], is the wrist)."""
    site = robot_model(robot).site(f"tcp_{side}")
    tcp_in_palm = np.zeros(9)
    mujoco.mju_quat2Mat(tcp_in_palm, site.quat)
    in_tcp = (points_in_palm - np.asarray(site.pos)) @ tcp_in_palm.reshape(3, 3)
    return in_tcp @ np.asarray(tcp_rotation, dtype=float).T


def tcp_rotation_from_palm(robot: RobotName, side: Side, palm_in_world: np.ndarray) -> np.ndarray:
    """World rotation (3x3) of the `side` TCP site when its palm link has `palm_in_world`."""
    site = robot_model(robot).site(f"tcp_{side}")
    tcp_in_palm = np.zeros(9)
    mujoco.mju_quat2Mat(tcp_in_palm, site.quat)
    return np.asarray(palm_in_world, dtype=float) @ tcp_in_palm.reshape(3, 3)


def hand_rotation(
    robot: RobotName, side: Side, approach: np.ndarray, closing: np.ndarray
) -> np.ndarray:
    """World rotation (3x3) of the TCP site for a hand whose fingers point along `approach`
    (the `FINGERS_DOWN_AXES` down axis) and close along `closing` (orthogonal unit vectors).
    """
    down = np.array(FINGERS_DOWN_AXES[robot][0])
    close = np.array(HAND_GEOMETRY[robot].closing_axis)
    a, c = np.asarray(approach, dtype=float), np.asarray(closing, dtype=float)
    palm_axes = np.column_stack([down, close, np.cross(down, close)])
    world_axes = np.column_stack([a, c, np.cross(a, c)])
    return tcp_rotation_from_palm(robot, side, world_axes @ palm_axes.T)

