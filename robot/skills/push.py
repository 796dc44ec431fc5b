"""Push execution (thesis §5.2.3): choose arm and hand yaw, then follow IK waypoints in MuJoCo.

A push a = (d, e) is a horizontal direction d and the point e where the TCP stops. The
Cartesian trajectory goes from a pre-pose above the start point down to the start point
(the hand's leading face `approach_offset_m` = 10 cm before the object along d), along d
to e, and back the same way to the pre-pose. The hand is fingers down with the gripper
closed (a 4 x 4.4 cm finger paddle) and yawed about z by `yaw` relative to d; for each
yaw sample in [-pi/2, pi/2] and each arm the waypoints are solved by IK (warm-started
along the path) and the pair maximizing the minimal joint-limit distance over the
trajectory is chosen (Δq_min of §5.2.3). Execution feeds the interpolated joint
waypoints as position-actuator targets (ctrl = q) and lets the objects settle.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import mujoco
import numpy as np

from perception.pose import Pose
from perception.scene import SceneObject
from robot.ik import IkOptions, IkSolver, arm_solver
from robot.kinematics import robot_kinematics
from robot.models.robot_data import SIDES, RobotName, Side, load_robot_data
from robot.scene_world import RobotHandles, fingers_down_rotation, ik_spec, tcp_pose
from robot.settle import RestCriteria, settle
from robot.world import World


class PushStatus(StrEnum):
    SUCCEEDED = "succeeded"
    NO_TRAJECTORY = "no-trajectory"
    """No arm and yaw sample had IK solutions along the whole trajectory."""
    TRACKING_FAILED = "tracking-failed"
    """The hand did not reach the endpoint (blocked, or the actuators saturated)."""


@dataclass(frozen=True)
class PushOptions:
    approach_offset_m: float = 0.10
    """Gap between the hand's leading face and the object at the start point (§5.2.3)."""
    pre_height_m: float = 0.12
    """Pre-pose and retreat height above the push line."""
    hand_half_width_m: float = 0.022
    """Half width of the closed finger paddle (its leading face is this far from the TCP)."""
    tcp_height_above_support_m: float = 0.075
    """TCP height above the object's bottom for `push_for_displacement` (ARMAR-6 fingertips
    hang 6 cm below the TCP, so they clear the table by 1.5 cm)."""
    yaw_samples: int = 5
    """Hand yaws linspace(-pi/2, pi/2, yaw_samples) relative to d."""
    waypoint_spacing_m: float = 0.02
    max_joint_step_rad: float = 0.35
    """A larger jump between consecutive waypoints means IK switched branch: reject."""
    speed_m_s: float = 0.10
    move_time_s: float = 1.0
    """Joint-space move from the current posture to the pre-pose (and back)."""
    hold_s: float = 0.3
    gripper_closed_m: float = 0.05
    tracking_tolerance_m: float = 0.015
    control_every_steps: int = 5


PUSH = PushOptions()


@dataclass(frozen=True)
class PushPlan:
    arm: Side
    yaw_rad: float
    """Hand rotation about z relative to d."""
    waypoints_m: np.ndarray
    """TCP positions, shape (K, 3)."""
    joint_waypoints: np.ndarray
    """Arm joint values at each waypoint, shape (K, J), ordered as `joint_names`."""
    joint_names: tuple[str, ...]
    end_index: int
    """Index of the endpoint e in the waypoints."""
    min_limit_distance_rad: float
    """Δq_min: the minimal distance to a joint limit over the trajectory."""


@dataclass(frozen=True)
class PushOutcome:
    success: bool
    status: PushStatus
    arm: Side | None
    yaw_rad: float | None
    object_poses: dict[str, Pose]
    """Every object after the push, once settled."""
    reason: str
    end_error_m: float | None = None
    """TCP distance to e when the hand stopped."""


def _unit_horizontal(direction) -> np.ndarray:
    d = np.asarray(direction, dtype=float).copy()
    d[2] = 0.0
    norm = np.linalg.norm(d)
    if norm < 1e-9:
        raise ValueError(f"push direction must have a horizontal component, got {direction}")
    return d / norm


def extent_along_m(obj: SceneObject, direction: np.ndarray) -> float:
    """Distance from the object's centre to its footprint's farthest point along `direction`."""
    corners = np.asarray(obj.footprint().exterior.coords)[:, :2]
    center = np.asarray(obj.pose.position_m[:2])
    return float(np.max((corners - center) @ direction[:2]))


def push_for_displacement(
    obj: SceneObject, direction, distance_m: float, options: PushOptions = PUSH
) -> np.ndarray:
    """Endpoint e that pushes `obj` by `distance_m` along `direction` (TCP height from options)."""
    d = _unit_horizontal(direction)
    center = np.asarray(obj.pose.position_m, dtype=float)
    # at e the hand's leading face touches the object's rear face, moved by distance_m
    end = center + d * (distance_m - extent_along_m(obj, -d) - options.hand_half_width_m)
    end[2] = obj.bottom_z_m + options.tcp_height_above_support_m
    return end


def push_waypoints(
    obj: SceneObject, direction, end_m, options: PushOptions = PUSH
) -> tuple[np.ndarray, int]:
    """TCP path pre -> start -> e -> start -> pre, shape (K, 3), and the index of e."""
    d = _unit_horizontal(direction)
    end = np.asarray(end_m, dtype=float)
    center = np.asarray(obj.pose.position_m, dtype=float)
    back = extent_along_m(obj, -d) + options.hand_half_width_m + options.approach_offset_m
    start = end - d * float((end - center) @ d + back)  # on the push line through e
    pre = start + [0.0, 0.0, options.pre_height_m]

    def segment(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / options.waypoint_spacing_m)))
        return a + (b - a) * (np.arange(1, n + 1) / n)[:, None]

    forward = np.vstack([pre[None], segment(pre, start), segment(start, end)])
    path = np.vstack([forward, segment(end, start), segment(start, pre)])
    return path, len(forward) - 1


def _solve_path(
    solver: IkSolver, side: Side, path: np.ndarray, rotation: np.ndarray, options: PushOptions
) -> np.ndarray | None:
    """Full robot q at each waypoint, shape (K, nq), or None if IK fails or jumps."""
    qs, q_prev = [], None
    index = solver._full_index
    for point in path:
        result = solver.solve({side: tcp_pose(point, rotation)},
                              q_init=None if q_prev is None else q_prev[index])
        if not result.success:
            return None
        if q_prev is not None and np.abs(result.q - q_prev).max() > options.max_joint_step_rad:
            return None
        qs.append(result.q)
        q_prev = result.q
    return np.array(qs)


def plan_push(
    robot: RobotName,
    world: World,
    obj: SceneObject,
    direction,
    end_m,
    posture: dict[str, float],
    options: PushOptions = PUSH,
) -> PushPlan | None:
    """§5.2.3's arg max over arms and yaw samples of Δq_min; None if nothing is feasible."""
    d = _unit_horizontal(direction)
    path, end_index = push_waypoints(obj, d, end_m, options)
    spec = ik_spec(world.scene, robot)
    kinematics = robot_kinematics(robot)
    heading = float(np.arctan2(d[1], d[0]))
    best: PushPlan | None = None
    ik_options = IkOptions(max_attempts=2)
    for side in SIDES:
        solver = arm_solver(robot, side, spec=spec, posture=posture, options=ik_options)
        arm = load_robot_data(robot).arm_joints(side)
        pin_adr = kinematics.qpos_indices(solver.full_model)
        arm_in_pin = kinematics.index(arm)
        arm_adr = np.array([solver.full_model.joint(j).qposadr[0] for j in arm])
        for yaw in np.linspace(-np.pi / 2, np.pi / 2, options.yaw_samples):
            rotation = fingers_down_rotation(robot, side, heading + yaw)
            qs = _solve_path(solver, side, path, rotation, options)
            if qs is None:
                continue
            margin = min(
                float(np.min(kinematics.distance_to_limits(q[pin_adr])[arm_in_pin])) for q in qs
            )
            if best is None or margin > best.min_limit_distance_rad:
                best = PushPlan(side, float(yaw), path, qs[:, arm_adr], arm, end_index, margin)
    return best


def _track(
    world: World, data: mujoco.MjData, handles: RobotHandles, names: tuple[str, ...],
    q_from: np.ndarray, q_to: np.ndarray, duration_s: float, options: PushOptions,
) -> None:
    model = world.model
    index = {n: i for i, n in enumerate(handles.joint_names)}
    actuators = handles.actuator_ids[[index[n] for n in names]]
    step_s = model.opt.timestep * options.control_every_steps
    n = max(1, int(np.ceil(duration_s / step_s)))
    for k in range(1, n + 1):
        data.ctrl[actuators] = q_from + (q_to - q_from) * (k / n)
        mujoco.mj_step(model, data, nstep=options.control_every_steps)


def execute_push(
    world: World,
    data: mujoco.MjData,
    robot: RobotName,
    object_name: str,
    direction,
    end_m,
    options: PushOptions = PUSH,
) -> PushOutcome:
    """Plan (§5.2.3) and execute a push of `object_name` in `data` (a robot world's data)."""
    handles = RobotHandles.from_model(world.model, robot)
    scene = world.current_scene(data)
    obj = scene.object(object_name)
    posture = handles.posture(data)
    plan = plan_push(robot, world, obj, direction, end_m, posture, options)
    if plan is None:
        return PushOutcome(False, PushStatus.NO_TRAJECTORY, None, None, world.object_poses(data),
                           "no arm and hand yaw reach every waypoint")
    data.ctrl[handles.gripper_actuators[plan.arm]] = options.gripper_closed_m
    index = {n: i for i, n in enumerate(handles.joint_names)}
    q_now = handles.q(data)[[index[n] for n in plan.joint_names]]
    q_home = q_now.copy()
    _track(world, data, handles, plan.joint_names, q_now, plan.joint_waypoints[0],
           options.move_time_s, options)
    end_error = None
    site = data.site(f"tcp_{plan.arm}")
    for k in range(1, len(plan.waypoints_m)):
        length = float(np.linalg.norm(plan.waypoints_m[k] - plan.waypoints_m[k - 1]))
        _track(world, data, handles, plan.joint_names, plan.joint_waypoints[k - 1],
               plan.joint_waypoints[k], length / options.speed_m_s, options)
        if k == plan.end_index:
            mujoco.mj_step(world.model, data, nstep=int(options.hold_s / world.model.opt.timestep))
            end_error = float(np.linalg.norm(site.xpos - plan.waypoints_m[k]))
    _track(world, data, handles, plan.joint_names, plan.joint_waypoints[-1], q_home,
           options.move_time_s, options)
    settle(world, data, RestCriteria(max_time_s=2.0))
    poses = world.object_poses(data)
    if end_error is None or end_error > options.tracking_tolerance_m:
        return PushOutcome(False, PushStatus.TRACKING_FAILED, plan.arm, plan.yaw_rad, poses,
                           f"TCP stopped {end_error} m from the endpoint", end_error)
    return PushOutcome(True, PushStatus.SUCCEEDED, plan.arm, plan.yaw_rad, poses,
                       f"pushed with the {plan.arm} arm, yaw {plan.yaw_rad:.3f} rad, "
                       f"Δq_min {plan.min_limit_distance_rad:.3f} rad", end_error)
