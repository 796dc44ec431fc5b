"""Grasp and lift (thesis §5.1.2): IK along pre-grasp -> grasp -> lift for the grasp poses
of `robot.skills.grasp_poses`, executed with the position actuators and the parallel gripper.

Planning (`plan_grasp`) solves each candidate's path (pre-grasp, approach, lift by
`lift_m`) for each allowed arm, warm-started along the path, and keeps the one with the
largest distance to the joint limits (Δq_min, as for pushes); top grasps are preferred.
Execution (`execute_grasp_plan`): open, move to the pre-grasp, approach, close, lift,
hold `hold_s`, and check that the object rose with the hand and is held by both fingers.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import mujoco
import numpy as np

from perception.pose import Pose
from perception.scene import TABLE
from robot.ik import IkOptions, arm_solver
from robot.models.hands import HAND_GEOMETRY
from robot.models.robot_data import SIDES, RobotName, Side, load_robot_data
from robot.scene_world import RobotHandles, ik_spec
from robot.skills.grasp_poses import (
    GRASP,
    GraspCandidate,
    GraspKind,
    GraspOptions,
    grasp_candidates,
    grasp_path,
)
from robot.skills.motion import (
    WorldClearance,
    best_path,
    follow,
    frozen_arrays,
    gripper_travel_m,
    hold,
    hold_on_target,
    pose,
    set_gripper,
    track,
)
from robot.skills.self_clearance import SelfClearance, motion_poses
from robot.world import World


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
    """How far the hand lifted the object (the planned lift; 0 when it was not held). The
    robot knows it holds the object by its gripper's travel, not by where the object is."""
    reason: str
    grasp_tcp_m: np.ndarray | None = None
    """Where the TCP was when the gripper closed (the robot's forward kinematics)."""
    grasp_rotation: np.ndarray | None = None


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
        plan = GraspPlan(candidate, joints, found[0][:, adr], path, grasp_index, found[1])
        if clearance is not None and _touches_own_body(world, clearance, plan):
            continue  # IK does not see the robot's own body; MuJoCo stalls the arm on it
        best = plan
    return best


def _touches_own_body(world: World, clearance: tuple[mujoco.MjData, WorldClearance],
                      plan: GraspPlan) -> bool:
    """Whether the arm, its fingers open, would touch the rest of the robot on its move to
    the pre-grasp or along the grasp path (`robot.skills.self_clearance`)."""
    data, world_clearance = clearance
    check = SelfClearance(world.model, world_clearance.handles, plan.candidate.arm, 0.0)
    return check.first_contact(data, motion_poses(data, world_clearance.handles, plan,
                                                  back=False)) is not None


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
    model: tuple[World, mujoco.MjData] | None = None,
) -> GraspOutcome:
    """Plan and execute grasp-and-lift of `object_name` in `data` (a robot world's data);
    planned in `model` (the robot's model of the scene, posed as `data`) when given."""
    plan_world, plan_data = model or (world, data)
    plan, reason = plan_grasp(robot, plan_world, plan_data, object_name, arms, options, kinds)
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
    tcp = data.site(f"tcp_{side}")
    grasp_tcp_m, grasp_rotation = tcp.xpos.copy(), tcp.xmat.reshape(3, 3).copy()
    travel = gripper_travel_m(model, data, side)
    if travel > HAND_GEOMETRY[robot].stroke_m - options.missed_margin_m:
        return GraspOutcome(False, GraspStatus.MISSED, side, kind, world.object_poses(data), 0.0,
                            f"the {side} gripper closed on nothing ({travel:.3f} m travel)")
    follow(world, data, handles, plan.joint_names, plan.joint_waypoints[g:],
           plan.waypoints_m[g:], options.speed_m_s, motion, on_step)
    hold_on_target(world, data, handles, plan.joint_names, plan.joint_waypoints[-1],
                   options.hold_s, motion, on_step)
    # the robot knows it holds the object by its fingers, not by where the object is: a
    # gripper that closes fully after the lift has lost it
    travel = gripper_travel_m(model, data, side)
    poses = world.object_poses(data)
    if travel > HAND_GEOMETRY[robot].stroke_m - options.missed_margin_m:
        return GraspOutcome(False, GraspStatus.DROPPED, side, kind, poses, 0.0,
                            f"the {side} gripper closed ({travel:.3f} m travel) during the "
                            "lift: the object slipped out")
    lift = options.lift_m
    arm = load_robot_data(robot).arm_joints(side)
    torso = " and the torso" if set(plan.joint_names) - set(arm) else ""
    return GraspOutcome(True, GraspStatus.SUCCEEDED, side, kind, poses, lift,
                        f"{kind} grasp with the {side} arm{torso}, lifted {lift:.3f} m and held "
                        f"{options.hold_s} s (Δq_min {plan.min_limit_distance_rad:.3f} rad)",
                        grasp_tcp_m, grasp_rotation)
