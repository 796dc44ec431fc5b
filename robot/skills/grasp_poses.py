"""Grasp poses from an object's primitive (thesis §5.1.2, "CalculateTargetPose" of a lift)
and the TCP path pre-grasp -> grasp -> lift of each; planning and execution are in
`robot.skills.grasp`.

Grasps (`grasp_candidates`), for boxes and upright cylinders (and spheres) whose width
across the gripper is 4-10 cm:

- top: the fingers-down hand of `robot.hand_frames.fingers_down_rotation` (closing axis
  horizontal) above the object's centre, closing across a box face pair (two headings
  each) or a cylinder (`top_headings` headings). The TCP is as low as the palm (clear of
  the top) and the fingertips (clear of the object's support) allow; the hand comes
  straight down from `pre_grasp_m` above.
- side: fingers pointing horizontally at a box face (or at a cylinder's axis) from the
  robot's side, closing horizontally across it, at the object's mid height (raised as the
  fingertips and palm need to clear its support); the hand comes in along the fingers from
  `pre_grasp_m` back. Used when no top grasp fits the gripper or none is reachable (too
  high, too far).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

import mujoco
import numpy as np

from perception.primitives import Box, Cylinder, Sphere
from perception.scene import SceneObject
from robot.hand_frames import finger_points_m, fingers_down_rotation, hand_rotation, palm_points_m
from robot.models.robot_data import SIDES, RobotName, Side, load_robot_data
from robot.skills.motion import MotionOptions, frozen_arrays, segment_m
from robot.world import World

UP = np.array([0.0, 0.0, 1.0])


class GraspKind(StrEnum):
    TOP = "top"
    SIDE = "side"



@dataclass(frozen=True)
class GraspOptions:
    min_width_m: float = 0.04
    max_width_m: float = 0.10
    """Object widths across the gripper that it grasps (it opens to 12 cm)."""
    palm_clearance_m: float = 0.005
    """Gap between the palm and the object's top (top grasp) or near face (side grasp)."""
    fingertip_clearance_m: float = 0.01
    """Gap between the lowest finger (or palm) point and the object's support."""
    min_finger_overlap_m: float = 0.02
    """The fingers must reach this far past the object's top (top grasp; or half the
    object's height, if less) or near face."""
    top_headings: int = 8
    """Hand headings tried for a top grasp of a cylinder or sphere."""
    side_spread_rad: float = np.pi / 6
    """Side grasps of round objects: approach headings within this of shoulder -> object."""
    pre_grasp_m: float = 0.10
    lift_m: float = 0.10
    hold_s: float = 2.0
    settle_s: float = 0.3
    """At the grasp pose before closing (the arm lags its targets by a few mm at speed)."""
    close_s: float = 0.8
    gripper_closed_m: float = 0.05
    """Commanded closing travel: the fingers stop on the object and squeeze it."""
    missed_margin_m: float = 0.004
    """The gripper 'closed on nothing' when its travel is within this of fully closed."""
    speed_m_s: float = 0.10
    move_time_s: float = 1.2
    """Joint-space move from the current posture to the pre-grasp."""
    move_check_steps: int = 12
    """Configurations of the joint-space move to the pre-grasp checked for clearance."""
    ik_limit_margin_rad: float = 0.05
    motion: MotionOptions = field(default_factory=lambda: MotionOptions(waypoint_spacing_m=0.02))


GRASP = GraspOptions()


@dataclass(frozen=True)
class GraspCandidate:
    kind: GraspKind
    arm: Side
    tcp_m: np.ndarray
    """TCP position at the grasp, shape (3,)."""
    rotation: np.ndarray
    """TCP world rotation, shape (3, 3)."""
    approach: np.ndarray
    """Unit direction of the hand's motion from the pre-grasp to the grasp, shape (3,)."""
    width_m: float
    """Object width across the gripper."""

    def pre_grasp_m(self, options: GraspOptions = GRASP) -> np.ndarray:
        return self.tcp_m - options.pre_grasp_m * self.approach

    def lift_m(self, options: GraspOptions = GRASP) -> np.ndarray:
        return self.tcp_m + options.lift_m * UP

    def __post_init__(self) -> None:
        frozen_arrays(self)


def _horizontal_axes(obj: SceneObject) -> list[tuple[np.ndarray, float]]:
    """(horizontal unit axis, object extent along it) of a box's horizontal local axes."""
    rotation = obj.pose.rotation
    axes = []
    for i, size in enumerate(obj.primitive.size_m):
        axis = rotation[:, i]
        if abs(axis[2]) < 0.1:
            flat = np.array([axis[0], axis[1], 0.0])
            axes.append((flat / np.linalg.norm(flat), float(size)))
    return axes


def _heading(direction: np.ndarray) -> float:
    return float(np.arctan2(direction[1], direction[0]))


def _round(obj: SceneObject) -> float | None:
    """Diameter of an upright cylinder or a sphere, else None."""
    primitive = obj.primitive
    if isinstance(primitive, Sphere):
        return 2.0 * primitive.radius_m
    if isinstance(primitive, Cylinder) and obj.pose.rotation[2, 2] > 0.99:
        return 2.0 * primitive.radius_m
    return None


def _top_height(obj: SceneObject) -> float:
    return float(2.0 * obj.pose.position_m[2] - obj.bottom_z_m)


def top_grasps(
    robot: RobotName, side: Side, obj: SceneObject, options: GraspOptions = GRASP
) -> list[GraspCandidate]:
    """Fingers-down grasps from above, closing across the object (see module docstring)."""
    headings: list[tuple[float, float]] = []  # (heading, width)
    diameter = _round(obj)
    if diameter is not None:
        headings = [(2 * np.pi * k / options.top_headings, diameter)
                    for k in range(options.top_headings)]
    elif isinstance(obj.primitive, Box):
        for axis, width in _horizontal_axes(obj):
            normal = np.cross(UP, axis)  # the heading is across the closing axis
            headings += [(_heading(normal), width), (_heading(-normal), width)]
    center = np.asarray(obj.pose.position_m, dtype=float)
    top, bottom = _top_height(obj), obj.bottom_z_m
    out = []
    for heading, width in headings:
        if not options.min_width_m <= width <= options.max_width_m:
            continue
        rotation = fingers_down_rotation(robot, side, heading)
        palm = palm_points_m(robot, side, rotation)
        fingers = finger_points_m(robot, side, rotation, 0.0)
        z = max(top + options.palm_clearance_m - palm[:, 2].min(),
                bottom + options.fingertip_clearance_m - fingers[:, 2].min())
        # a thin object (a 3 cm board) is held by half its height: asking the full
        # overlap made its grasp hang on a millimetre of perceived thickness
        overlap = min(options.min_finger_overlap_m, 0.5 * (top - bottom))
        if z + fingers[:, 2].min() > top - overlap:
            continue  # the palm keeps the fingers from reaching far enough down
        tcp = np.array([center[0], center[1], z])
        out.append(GraspCandidate(GraspKind.TOP, side, tcp, rotation, -UP, width))
    return out


def side_grasps(
    robot: RobotName,
    side: Side,
    obj: SceneObject,
    shoulder_xy_m: np.ndarray,
    options: GraspOptions = GRASP,
) -> list[GraspCandidate]:
    """Horizontal grasps from the robot's side of the object (see module docstring)."""
    center = np.asarray(obj.pose.position_m, dtype=float)
    towards = center[:2] - np.asarray(shoulder_xy_m, dtype=float)
    towards = np.array([*towards / np.linalg.norm(towards), 0.0])
    approaches: list[tuple[np.ndarray, float, float]] = []  # (approach, width, half depth)
    diameter = _round(obj)
    if diameter is not None:
        for angle in np.linspace(-options.side_spread_rad, options.side_spread_rad, 3):
            c, s = np.cos(angle), np.sin(angle)
            a = np.array([c * towards[0] - s * towards[1], s * towards[0] + c * towards[1], 0.0])
            approaches.append((a, diameter, diameter / 2))
    elif isinstance(obj.primitive, Box):
        axes = _horizontal_axes(obj)
        for i, (axis, depth) in enumerate(axes):
            width = axes[1 - i][1] if len(axes) == 2 else 0.0
            for a in (axis, -axis):
                if a @ towards > 0.3:  # come from the robot's side
                    approaches.append((a, width, depth / 2))
    bottom = obj.bottom_z_m
    out = []
    for a, width, half_depth in approaches:
        if not options.min_width_m <= width <= options.max_width_m:
            continue
        for sign in (1.0, -1.0):
            closing = sign * np.cross(UP, a)
            rotation = hand_rotation(robot, side, a, closing)
            palm = palm_points_m(robot, side, rotation)
            fingers = finger_points_m(robot, side, rotation, 0.0)
            near = center @ a - half_depth
            depth = min(center @ a, near - options.palm_clearance_m - float(np.max(palm @ a)))
            if depth + float(np.max(fingers @ a)) < near + options.min_finger_overlap_m:
                continue
            z = max(center[2],
                    bottom + options.fingertip_clearance_m - fingers[:, 2].min(),
                    bottom + options.fingertip_clearance_m - palm[:, 2].min())
            tcp = center + (depth - center @ a) * a
            tcp[2] = z
            out.append(GraspCandidate(GraspKind.SIDE, side, tcp, rotation, a, width))
    return out


def grasp_path(
    candidate: GraspCandidate, options: GraspOptions = GRASP
) -> tuple[np.ndarray, int]:
    """TCP positions pre-grasp -> grasp -> lift, shape (K, 3), and the grasp's index."""
    pre, grasp, lift = (candidate.pre_grasp_m(options), candidate.tcp_m,
                        candidate.lift_m(options))
    spacing = options.motion.waypoint_spacing_m
    approach = np.vstack([pre[None], segment_m(pre, grasp, spacing)])
    return np.vstack([approach, segment_m(grasp, lift, spacing)]), len(approach) - 1


def grasp_candidates(
    robot: RobotName,
    world: World,
    data: mujoco.MjData,
    obj: SceneObject,
    arms: tuple[Side, ...] = SIDES,
    options: GraspOptions = GRASP,
) -> tuple[list[GraspCandidate], list[GraspCandidate]]:
    """(top, side) grasp candidates of `obj` for `arms`."""
    top, side = [], []
    for arm in arms:
        shoulder = data.xanchor[world.model.joint(load_robot_data(robot).arm_joints(arm)[0]).id]
        top += top_grasps(robot, arm, obj, options)
        side += side_grasps(robot, arm, obj, shoulder[:2], options)
    return top, side
