"""Push execution (thesis §5.2.3): choose arm and hand yaw, then follow IK waypoints in MuJoCo.

A push a = (d, e) is a horizontal direction d and the point e where the TCP stops. The
Cartesian trajectory goes from a pre-pose above the start point down to the start point
(the hand's leading face `approach_offset_m` = 10 cm before the object along d), along d
to e, and back the same way to the pre-pose. The hand is fingers down with the gripper
closed (a 4 x 4.4 cm finger paddle) and yawed about z by `yaw` relative to d; for each
yaw sample in [-pi/2, pi/2] and each arm the waypoints are solved by IK of the arm and
the torso (`PushOptions.use_torso`; warm-started along the path) and the pair maximizing
the minimal joint-limit distance over the trajectory is chosen (Δq_min of §5.2.3); IK
keeps `ik_limit_margin_rad` from the limits, and the first waypoint is solved from
several starts so that a yaw is not lost to one bad start. The hand's lead (how far the
closed fingers reach ahead of the TCP along d) comes from the hand model for each yaw: it
sets the start point and, for `execute_push_by` (a push commanded by the object's
displacement), the endpoint. Execution feeds the interpolated joint waypoints as
position-actuator targets (ctrl = q) and lets the objects settle.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum

import mujoco
import numpy as np

from perception.pose import Pose
from perception.scene import SceneObject
from robot.hand_frames import finger_points_m, fingers_down_rotation
from robot.ik import IkOptions, arm_solver
from robot.models.robot_data import SIDES, RobotName, Side, load_robot_data
from robot.scene_world import ik_spec, tcp_pose
from robot.skills.motion import (
    MotionOptions,
    feasible_paths,
    segment_m,
)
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
    transit_clearance_m: float | None = 0.04
    """The closed fingers' clearance over the tallest object when the hand goes from its
    posture to above the pre-pose (`transit_height_m`): up, over and down, so that the
    arm keeps off the objects on its way; None: a joint-space move to the pre-pose."""
    transit_speed_m_s: float = 0.3
    hand_half_width_m: float = 0.022
    """Half width of ARMAR-6's closed finger paddle (its leading face is this far from the
    TCP); the reference hand of `push_for_displacement` and `push_waypoints`."""
    tcp_height_above_support_m: float = 0.075
    """TCP height above the object's bottom for `push_for_displacement` (ARMAR-6 fingertips
    hang 6 cm below the TCP, so they clear the table by 1.5 cm)."""
    fingertip_clearance_m: float = 0.015
    """`execute_push_by`: the closed fingers' lowest point this far above the object's bottom."""
    ik_limit_margin_rad: float = 0.05
    ik_max_iterations: int = 30
    """IK iterations per attempt of a push plan (the solver's default is 60). In 60
    recorded push plannings (default seeds 0 and 2-4, four random tasks), 81 % of the
    iterations went to attempts that failed, 2,004 of 5,764 of them running on to 60, while
    of 35,026 successful attempts 6 took more than 30 (at most 51; 99.9 % took ≤ 16)."""
    ik_stall_step_rad: float = 3e-3
    """A push plan's IK attempt whose step moves no joint more than this [rad] stops (the
    solver's default: 1e-8); one of those 35,026 successful attempts took so small a step
    before it succeeded. With both, an attempt that would have succeeded fails in 7 of
    35,026 and planning takes 56 % of the iterations (docs/benchmarks.md, Run speed)."""
    use_torso: bool = True
    """The arm's IK moves the torso too (ARMAR-6's lift, ARMAR-III's hip: pitch, roll,
    yaw), as thesis §5.2.3 allows; the other arm rides along, and the sweep check of the
    robot's plan (`planner.execution.robot_push_plan`) sees it. A secured push keeps it still: the
    second hand holds an object meanwhile."""
    first_waypoint_starts: int = 4
    """IK solves for the pre-pose (from the start posture, then from random starts; each
    solve makes two attempts), stopping at `paths_per_yaw` distinct solutions; the path
    is tried from each of them."""
    paths_per_yaw: int = 2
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
    lead_m: float = PUSH.hand_half_width_m
    """How far the closed fingers reach ahead of the TCP along d."""
    pre_index: int = 0
    """Index of the pre-pose: the waypoints before it (and as many at the end) are the
    transit from the posture and back."""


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
    obj: SceneObject,
    direction,
    distance_m: float,
    options: PushOptions = PUSH,
    lead_m: float | None = None,
    tcp_height_m: float | None = None,
) -> np.ndarray:
    """Endpoint e that pushes `obj` by `distance_m` along `direction`.

    The hand leads the TCP by `lead_m` along the direction (default: ARMAR-6's paddle,
    `options.hand_half_width_m`); the TCP is `tcp_height_m` above the object's bottom
    (default `options.tcp_height_above_support_m`).
    """
    d = _unit_horizontal(direction)
    lead = options.hand_half_width_m if lead_m is None else lead_m
    center = np.asarray(obj.pose.position_m, dtype=float)
    # at e the hand's leading face touches the object's rear face, moved by distance_m
    end = center + d * (distance_m - extent_along_m(obj, -d) - lead)
    end[2] = obj.bottom_z_m + (
        options.tcp_height_above_support_m if tcp_height_m is None else tcp_height_m
    )
    return end


@functools.cache  # the hand model's geometry: asked per candidate in refinement
def push_tcp_height_m(robot: RobotName, options: PushOptions = PUSH) -> float:
    """TCP height above the pushed object's bottom that keeps `robot`'s closed, fingers-down
    fingers `fingertip_clearance_m` above it (ARMAR-6 0.075 m, ARMAR-III 0.085 m; the same
    for every arm and yaw)."""
    return max(
        -float(np.min(finger_points_m(robot, side, fingers_down_rotation(robot, side, 0.0))[:, 2]))
        for side in SIDES
    ) + options.fingertip_clearance_m


def push_waypoints(
    obj: SceneObject, direction, end_m, options: PushOptions = PUSH, lead_m: float | None = None
) -> tuple[np.ndarray, int]:
    """TCP path pre -> start -> e -> start -> pre, shape (K, 3), and the index of e.

    At the start point the hand's leading face (`lead_m` ahead of the TCP, default
    `options.hand_half_width_m`) is `options.approach_offset_m` before the object.
    """
    d = _unit_horizontal(direction)
    end = np.asarray(end_m, dtype=float)
    center = np.asarray(obj.pose.position_m, dtype=float)
    lead = options.hand_half_width_m if lead_m is None else lead_m
    back = extent_along_m(obj, -d) + lead + options.approach_offset_m
    start = end - d * float((end - center) @ d + back)  # on the push line through e
    pre = start + [0.0, 0.0, options.pre_height_m]
    spacing = options.waypoint_spacing_m
    forward = np.vstack([pre[None], segment_m(pre, start, spacing), segment_m(start, end, spacing)])
    path = np.vstack([forward, segment_m(end, start, spacing), segment_m(start, pre, spacing)])
    return path, len(forward) - 1


def push_ik_options(options: PushOptions) -> IkOptions:
    """The IK settings of a push plan's solvers (two attempts per solve, the push's limits)."""
    return IkOptions(max_attempts=2, limit_margin_rad=options.ik_limit_margin_rad,
                     max_iterations=options.ik_max_iterations,
                     stall_step_rad=options.ik_stall_step_rad)


EndFor = Callable[[Side, np.ndarray, float], np.ndarray]
"""(arm, TCP rotation, lead [m]) -> endpoint e, shape (3,)."""


def motion_options(options: PushOptions) -> MotionOptions:
    return MotionOptions(
        waypoint_spacing_m=options.waypoint_spacing_m,
        max_joint_step_rad=options.max_joint_step_rad,
        first_waypoint_starts=options.first_waypoint_starts,
        first_waypoint_solutions=options.paths_per_yaw,
        control_every_steps=options.control_every_steps,
    )


def _plans(
    robot: RobotName, world: World, obj: SceneObject, d: np.ndarray, end_for: EndFor,
    posture: dict[str, float], options: PushOptions, arms: tuple[Side, ...] = SIDES,
) -> list[PushPlan]:
    """Every plan found over `arms`, yaw samples and the first waypoint's IK solutions,
    the largest Δq_min first (ties: arm, then yaw order). With a transit height
    (`options.transit_clearance_m`), each arm's hand goes up from its posture, over to the
    pre-pose and down, and back the same way; where IK cannot follow that, the arm moves
    to the pre-pose directly."""
    spec = ik_spec(world.scene, robot)
    heading = float(np.arctan2(d[1], d[0]))
    plans: list[PushPlan] = []
    ik_options = push_ik_options(options)
    motion = motion_options(options)
    rng = np.random.default_rng(0)
    torso = load_robot_data(robot).chains["torso"] if options.use_torso else ()
    for side in arms:
        solver = arm_solver(robot, side, with_torso=options.use_torso, spec=spec,
                            posture=posture, options=ik_options)
        arm = (*torso, *load_robot_data(robot).arm_joints(side))
        arm_adr = np.array([solver.full_model.joint(j).qposadr[0] for j in arm])
        home = _tcp_at_m(world, side, posture)
        for yaw in np.linspace(-np.pi / 2, np.pi / 2, options.yaw_samples):
            rotation = fingers_down_rotation(robot, side, heading + yaw)
            lead = float(np.max(finger_points_m(robot, side, rotation) @ d))
            path, end_index = push_waypoints(obj, d, end_for(side, rotation, lead), options, lead)
            for rising in _transits(robot, world.scene, home, path[0], options):
                whole = np.vstack([rising, path, rising[::-1]]) if len(rising) else path
                found = feasible_paths(robot, solver,
                                       [{side: tcp_pose(p, rotation)} for p in whole], rng, motion)
                for qs, margin in found:
                    plans.append(PushPlan(side, float(yaw), whole, qs[:, arm_adr], arm,
                                          end_index + len(rising), margin, lead,
                                          len(rising)))
                if found:
                    break
    # stable: among equal margins the earlier arm and yaw, as the arg max always took
    return sorted(plans, key=lambda plan: -plan.min_limit_distance_rad)


def _transits(robot: RobotName, scene, home_m: np.ndarray, pre_m: np.ndarray,
              options: PushOptions) -> list[np.ndarray]:
    """The ways to the pre-pose to try, in order: up from `home_m` to the transit height
    (or the posture's, if higher), over and down to just above `pre_m` (K, 3); then none
    (straight to the pre-pose)."""
    if options.transit_clearance_m is None:
        return [np.empty((0, 3))]
    height = max(transit_height_m(robot, scene, options), float(pre_m[2]), float(home_m[2]))
    corners = [np.asarray(home_m, float), np.array([home_m[0], home_m[1], height]),
               np.array([pre_m[0], pre_m[1], height]), np.asarray(pre_m, float)]
    rising = [corners[0][None]]
    for a, b in itertools.pairwise(corners):
        if np.linalg.norm(b - a) > 1e-3:
            rising.append(segment_m(a, b, options.waypoint_spacing_m))
    return [np.vstack(rising)[:-1], np.empty((0, 3))]  # the pre-pose starts the push path


def transit_height_m(robot: RobotName, scene, options: PushOptions = PUSH) -> float:
    """TCP height at which the closed fingers pass `options.transit_clearance_m` over the
    tallest object of `scene`."""
    fingers_below_m = push_tcp_height_m(robot, options) - options.fingertip_clearance_m
    tops = [obj.pose.position_m[2] + obj.primitive.half_height_m(obj.pose.rotation)
            for obj in scene.objects]
    return max(tops, default=scene.table.top_z_m) + fingers_below_m + \
        options.transit_clearance_m


def _tcp_at_m(world: World, side: Side, posture: dict[str, float]) -> np.ndarray:
    """The `side` TCP position with the robot at `posture` in `world`."""
    data = mujoco.MjData(world.model)
    for name, value in posture.items():
        data.qpos[world.model.joint(name).qposadr[0]] = value
    mujoco.mj_kinematics(world.model, data)
    return data.site(f"tcp_{side}").xpos.copy()


def _plan(
    robot: RobotName, world: World, obj: SceneObject, d: np.ndarray, end_for: EndFor,
    posture: dict[str, float], options: PushOptions, arms: tuple[Side, ...] = SIDES,
) -> PushPlan | None:
    plans = _plans(robot, world, obj, d, end_for, posture, options, arms)
    return plans[0] if plans else None


def push_plans(
    robot: RobotName,
    world: World,
    obj: SceneObject,
    direction,
    end_m,
    posture: dict[str, float],
    options: PushOptions = PUSH,
    arms: tuple[Side, ...] = SIDES,
) -> list[PushPlan]:
    """Every feasible plan over `arms`, yaw samples and IK solutions, best Δq_min first
    (§5.2.3): for a caller that must also check something else, e.g. what the arm sweeps."""
    end = np.asarray(end_m, dtype=float)
    return _plans(robot, world, obj, _unit_horizontal(direction), lambda *_: end, posture,
                  options, arms)


def plan_push(
    robot: RobotName,
    world: World,
    obj: SceneObject,
    direction,
    end_m,
    posture: dict[str, float],
    options: PushOptions = PUSH,
    arms: tuple[Side, ...] = SIDES,
) -> PushPlan | None:
    """§5.2.3's arg max over `arms` and yaw samples of Δq_min; None if nothing is feasible."""
    plans = push_plans(robot, world, obj, direction, end_m, posture, options, arms)
    return plans[0] if plans else None


def plan_push_by(
    robot: RobotName,
    world: World,
    obj: SceneObject,
    direction,
    distance_m: float,
    posture: dict[str, float],
    options: PushOptions = PUSH,
) -> PushPlan | None:
    """As `plan_push`, with e chosen per arm and yaw so that `obj` moves `distance_m` along d.

    The hand's lead and the TCP height (lowest finger corner `fingertip_clearance_m`
    above the object's bottom) come from the hand model at each yaw.
    """
    d = _unit_horizontal(direction)

    def end_for(side: Side, rotation: np.ndarray, lead: float) -> np.ndarray:
        points = finger_points_m(robot, side, rotation)
        end = push_for_displacement(obj, d, distance_m, options, lead,
                                    push_tcp_height_m(robot, options))
        # the hand touches with its leading face (or edge, or corner): put its centre, not
        # the TCP, on the line through the object's centre
        leading = points[points @ d >= lead - 1e-3].mean(axis=0)
        sideways = leading - (leading @ d) * d
        sideways[2] = 0.0
        return end - sideways

    return _plan(robot, world, obj, d, end_for, posture, options)
