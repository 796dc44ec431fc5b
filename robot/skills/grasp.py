"""Grasp and lift (thesis §5.1.2, "CalculateTargetPose" of a lift): grasp poses from the
object's primitive, IK along pre-grasp -> grasp -> lift, executed with the position
actuators and the parallel gripper.

Grasps (`grasp_candidates`), for boxes and upright cylinders (and spheres) whose width
across the gripper is 4-10 cm:

- top: the fingers-down hand of `robot.scene_world.fingers_down_rotation` (closing axis
  horizontal) above the object's centre, closing across a box face pair (two headings
  each) or a cylinder (`top_headings` headings). The TCP is as low as the palm (clear of
  the top) and the fingertips (clear of the object's support) allow; the hand comes
  straight down from `pre_grasp_m` above.
- side: fingers pointing horizontally at a box face (or at a cylinder's axis) from the
  robot's side, closing horizontally across it, at the object's mid height (raised as the
  fingertips and palm need to clear its support); the hand comes in along the fingers from
  `pre_grasp_m` back. Used when no top grasp fits the gripper or none is reachable (too
  high, too far).

Planning (`plan_grasp`) solves each candidate's path (pre-grasp, approach, lift by
`lift_m`) for each allowed arm, warm-started along the path, and keeps the one with the
largest distance to the joint limits (Δq_min, as for pushes); top grasps are preferred.
Execution (`execute_grasp_plan`): open, move to the pre-grasp, approach, close, lift,
hold `hold_s`, and check that the object rose with the hand and is held by both fingers.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

import mujoco
import numpy as np

from perception.pose import Pose
from perception.primitives import Box, Cylinder, Sphere
from perception.scene import TABLE, SceneObject
from robot.ik import IkOptions, arm_solver
from robot.models.hands import HAND_GEOMETRY
from robot.models.robot_data import SIDES, RobotName, Side, load_robot_data
from robot.scene_world import (
    RobotHandles,
    finger_points_m,
    fingers_down_rotation,
    hand_rotation,
    ik_spec,
    palm_points_m,
)
from robot.skills.motion import (
    MotionOptions,
    WorldClearance,
    best_path,
    follow,
    frozen_arrays,
    gripper_travel_m,
    hold,
    hold_on_target,
    pose,
    segment_m,
    set_gripper,
    track,
)
from robot.world import World

UP = np.array([0.0, 0.0, 1.0])


class GraspKind(StrEnum):
    TOP = "top"
    SIDE = "side"


class GraspStatus(StrEnum):
    SUCCEEDED = "succeeded"
    NO_GRASP = "no-grasp"
    """The primitive has no grasp that fits the gripper (too wide, too narrow, lying)."""
    NO_TRAJECTORY = "no-trajectory"
    """No grasp and arm has IK solutions along pre-grasp, approach and lift."""
    MISSED = "missed"
    """The gripper closed on nothing."""
    DROPPED = "dropped"
    """The object did not rise with the hand or left it during the hold."""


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
    """The fingers must reach this far past the object's top (top grasp) or near face."""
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
    move_check_steps: int = 12
    """Configurations of the joint-space move to the pre-grasp checked for clearance."""
    """Joint-space move from the current posture to the pre-grasp."""
    ik_limit_margin_rad: float = 0.05
    lifted_fraction: float = 0.9
    """A grasp succeeded when the object rose at least this fraction of `lift_m`."""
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


@dataclass(frozen=True)
class GraspPlan:
    candidate: GraspCandidate
    joint_names: tuple[str, ...]
    """The arm's joints."""
    joint_waypoints: np.ndarray
    """Arm joint values at each waypoint, shape (K, J)."""
    waypoints_m: np.ndarray
    """TCP positions pre-grasp -> grasp -> lift, shape (K, 3)."""
    grasp_index: int
    min_limit_distance_rad: float

    def __post_init__(self) -> None:
        frozen_arrays(self)


@dataclass(frozen=True)
class GraspOutcome:
    success: bool
    status: GraspStatus
    arm: Side | None
    kind: GraspKind | None
    object_poses: dict[str, Pose]
    """Every object at the end (the grasped one still in the hand on success)."""
    lift_m: float
    """How far the object's centre rose from before the grasp to the end of the hold."""
    reason: str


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
        if z + fingers[:, 2].min() > top - options.min_finger_overlap_m:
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


def plan_candidates(
    robot: RobotName,
    world: World,
    candidates: list[GraspCandidate],
    posture: dict[str, float],
    options: GraspOptions = GRASP,
    clearance: tuple[mujoco.MjData, WorldClearance] | None = None,
    with_torso: bool = False,
) -> GraspPlan | None:
    """The candidate path with the largest Δq_min (None if none has IK everywhere).

    `clearance` (the world's data and a `WorldClearance` leaving out the grasped object):
    the joint-space move from `posture` to the pre-grasp must keep the arm off the world
    (it would otherwise sweep through a pile on its way). `with_torso`: the torso's joints
    move with the arm (ARMAR-III's arm alone ends below a grasp on top of a stack).
    """
    spec = ik_spec(world.scene, robot)
    ik_options = IkOptions(max_attempts=2, limit_margin_rad=options.ik_limit_margin_rad)
    rng = np.random.default_rng(0)
    solvers = {}
    best: GraspPlan | None = None
    for candidate in candidates:
        side = candidate.arm
        if side not in solvers:
            solvers[side] = arm_solver(robot, side, with_torso, spec=spec, posture=posture,
                                       options=ik_options)
        solver = solvers[side]
        path, grasp_index = grasp_path(candidate, options)
        targets = [{side: pose(p, candidate.rotation)} for p in path]
        found = best_path(robot, solver, targets, rng, options.motion)
        if found is None or (best is not None and found[1] <= best.min_limit_distance_rad):
            continue
        if clearance is not None and not clearance[1].move_clear(
                clearance[0], solver, posture, found[0][0], options.move_check_steps):
            continue  # the joint-space move to the pre-grasp would sweep through the world
        joints = solver.active
        adr = np.array([solver.full_model.joint(j).qposadr[0] for j in joints])
        best = GraspPlan(candidate, joints, found[0][:, adr], path, grasp_index, found[1])
    return best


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


def plan_grasp(
    robot: RobotName,
    world: World,
    data: mujoco.MjData,
    object_name: str,
    arms: tuple[Side, ...] = SIDES,
    options: GraspOptions = GRASP,
    kinds: tuple[GraspKind, ...] = (GraspKind.TOP, GraspKind.SIDE),
) -> tuple[GraspPlan | None, str]:
    """Best top grasp, else best side grasp, of `object_name` in `data`; and why if none.

    `kinds` restricts (and orders) the kinds of grasp tried.
    """
    handles = RobotHandles.from_model(world.model, robot)
    obj = world.current_scene(data).object(object_name)
    top, side = grasp_candidates(robot, world, data, obj, arms, options)
    top = top if GraspKind.TOP in kinds else []
    side = side if GraspKind.SIDE in kinds else []
    if not top and not side:
        return None, f"no top or side grasp of {object_name} fits a {options.min_width_m}-" \
                     f"{options.max_width_m} m gripper"
    posture = handles.posture(data)
    by_kind = {GraspKind.TOP: top, GraspKind.SIDE: side}
    grippers = {arm: 0.0 for arm in arms}
    # first keep the move off everything; failing that off the other objects only: a low
    # side grasp's joint-space move may graze the table top, which the arm slides over,
    # while sweeping through a pile knocks it over
    clearances = [(data, WorldClearance(world, handles, ignore=(object_name,),
                                        grippers=grippers)),
                  (data, WorldClearance(world, handles, ignore=(object_name, TABLE),
                                        grippers=grippers))]
    # the arm alone first (the torso stays still, as the push skill keeps it); the torso
    # joins only where the arm alone reaches no grasp
    for with_torso in (False, True):
        for kind in kinds:
            plan = None
            for clearance in clearances:
                plan = plan or plan_candidates(robot, world, by_kind[kind], posture, options,
                                               clearance, with_torso)
            if plan is not None:
                torso = " and the torso" if with_torso else ""
                return plan, f"{kind} grasp with the {plan.candidate.arm} arm{torso}"
    return None, f"no IK along the {len(top)} top and {len(side)} side grasps with " \
                 f"{list(arms)}, with or without the torso"


def fingers_touching(
    model: mujoco.MjModel, data: mujoco.MjData, side: Side, object_name: str
) -> bool:
    """Both fingers of the `side` gripper touch the object's geom."""
    target = model.geom(object_name).id
    fingers = {model.geom(f"finger_{side}_{s}").id for s in "ab"}
    touching = set()
    for contact in data.contact[:data.ncon]:
        pair = {int(contact.geom1), int(contact.geom2)}
        if target in pair:
            touching |= pair & fingers
    return touching == fingers


def execute_grasp(
    world: World,
    data: mujoco.MjData,
    robot: RobotName,
    object_name: str,
    arms: tuple[Side, ...] = SIDES,
    options: GraspOptions = GRASP,
    kinds: tuple[GraspKind, ...] = (GraspKind.TOP, GraspKind.SIDE),
) -> GraspOutcome:
    """Plan and execute grasp-and-lift of `object_name` in `data` (a robot world's data)."""
    plan, reason = plan_grasp(robot, world, data, object_name, arms, options, kinds)
    if plan is None:
        status = GraspStatus.NO_GRASP if reason.startswith("no top or side") else \
            GraspStatus.NO_TRAJECTORY
        return GraspOutcome(False, status, None, None, world.object_poses(data), 0.0, reason)
    return execute_grasp_plan(world, data, robot, object_name, plan, options)


def execute_grasp_plan(
    world: World,
    data: mujoco.MjData,
    robot: RobotName,
    object_name: str,
    plan: GraspPlan,
    options: GraspOptions = GRASP,
    on_step=None,
) -> GraspOutcome:
    """Open, move to the pre-grasp, approach, close, lift, hold; `on_step(data)` each period."""
    model, motion = world.model, options.motion
    handles = RobotHandles.from_model(model, robot)
    side, kind = plan.candidate.arm, plan.candidate.kind
    z0 = float(world.object_poses(data)[object_name].position_m[2])
    set_gripper(data, handles, side, 0.0)
    q_now = handles.q_of(data, plan.joint_names)
    track(world, data, handles, plan.joint_names, q_now, plan.joint_waypoints[0],
          options.move_time_s, motion, on_step)
    g = plan.grasp_index
    follow(world, data, handles, plan.joint_names, plan.joint_waypoints[:g + 1],
           plan.waypoints_m[:g + 1], options.speed_m_s, motion, on_step)
    hold_on_target(world, data, handles, plan.joint_names, plan.joint_waypoints[g],
                   options.settle_s, motion, on_step)  # let the arm catch up before closing
    set_gripper(data, handles, side, options.gripper_closed_m)
    hold(world, data, options.close_s, motion, on_step)
    travel = gripper_travel_m(model, data, side)
    if travel > HAND_GEOMETRY[robot].stroke_m - options.missed_margin_m:
        return GraspOutcome(False, GraspStatus.MISSED, side, kind, world.object_poses(data), 0.0,
                            f"the {side} gripper closed on nothing ({travel:.3f} m travel)")
    follow(world, data, handles, plan.joint_names, plan.joint_waypoints[g:],
           plan.waypoints_m[g:], options.speed_m_s, motion, on_step)
    hold_on_target(world, data, handles, plan.joint_names, plan.joint_waypoints[-1],
                   options.hold_s, motion, on_step)
    poses = world.object_poses(data)
    lift = float(poses[object_name].position_m[2] - z0)
    held = fingers_touching(model, data, side, object_name)
    if lift < options.lifted_fraction * options.lift_m or not held:
        return GraspOutcome(False, GraspStatus.DROPPED, side, kind, poses, lift,
                            f"object rose {lift:.3f} m, fingers touching: {held}")
    arm = load_robot_data(robot).arm_joints(side)
    torso = " and the torso" if set(plan.joint_names) - set(arm) else ""
    return GraspOutcome(True, GraspStatus.SUCCEEDED, side, kind, poses, lift,
                        f"{kind} grasp with the {side} arm{torso}, lifted {lift:.3f} m and held "
                        f"{options.hold_s} s (Δq_min {plan.min_limit_distance_rad:.3f} rad)")
