"""Safe manipulation with a securing hand: thesis Algorithm 5 end to end in simulation.

Lifting a target object T that may hold another object S in place from above
(SUPP(T, S), top-down support):

1. `choose_hands`: T right of the robot's base (y < 0) -> the right hand acts, else the
   left; the other hand secures.
2. CalculateSecurePose (`robot.skills.secure.secure_pose_candidates`): under the part of
   S that overhangs its supporters; CalculateTargetPose / CalculatePrePose: a grasp of T
   (`robot.skills.grasp`, top grasps first) and its pre-grasp.
3. SolveBimanualIK (`robot.ik.bimanual_solver`, torso + both arms): the action hand at
   its pre-grasp and the securing hand at the start of its slide-in, then the slide-in
   under S with the action hand kept still, then the action (approach, close, lift)
   with the securing hand kept at its pose; every configuration up to the grasp is
   checked to keep the robot off the world.
4. MoveBody, hold the secure pose with the position actuators, then ExecuteAction (grasp,
   lift `lift_m`, hold) while recording the securing hand's wrist force along gravity
   every control period (`robot.fall_detection.wrist_force_along_gravity_n`).
5. `detect_fall` (median-derivative filter, F_max) and `apply_fall_outcome`: fired ->
   G_new = G + (H_S, S); quiet -> the uncertain edge (T, S) is removed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

import mujoco
import numpy as np

from perception.parameters import FALL_DETECTION, FallDetectionParameters
from perception.support_graph import SupportGraph
from robot.fall_detection import (
    FallDetection,
    apply_fall_outcome,
    detect_fall,
    wrist_force_along_gravity_n,
)
from robot.ik import IkOptions, arm_solver, bimanual_solver
from robot.models.robot_data import RobotName, Side
from robot.scene_world import RobotHandles, ik_spec
from robot.skills.grasp import GraspOutcome, GraspPlan, execute_grasp_plan
from robot.skills.grasp_poses import (
    GRASP,
    GraspCandidate,
    GraspOptions,
    grasp_candidates,
    grasp_path,
)
from robot.skills.motion import (
    MotionOptions,
    WorldClearance,
    best_path,
    follow,
    frozen_arrays,
    hold,
    hold_on_target,
    limit_distance_rad,
    pose,
    set_gripper,
    solve_path,
    track,
)
from robot.skills.secure import (
    SECURE,
    SecureOptions,
    SecurePose,
    secure_path,
    secure_pose_candidates,
)
from robot.world import World


class BimanualStatus(StrEnum):
    EXECUTED = "executed"
    """The action ran; `detection` says whether S fell into the securing hand."""
    NO_SECURE_POSE = "no-secure-pose"
    NO_GRASP = "no-grasp"
    NO_BIMANUAL_IK = "no-bimanual-ik"
    """No pair of grasp and secure pose has collision-free IK for both hands and the action."""
    ACTION_FAILED = "action-failed"
    """The grasp or lift failed (the detector still ran on the recording)."""


@dataclass(frozen=True)
class BimanualOptions:
    grasp: GraspOptions = GRASP
    secure: SecureOptions = SECURE
    fall: FallDetectionParameters = FALL_DETECTION
    max_secure_candidates: int = 8
    max_grasp_candidates: int = 8
    max_pairs: int = 24
    """(secure pose, grasp) pairs tried by SolveBimanualIK before giving up."""
    move_time_s: float = 2.0
    """Joint-space move of the whole body to the bimanual pre-poses."""
    move_check_steps: int = 12
    """Configurations of that move checked to keep the robot off the world."""
    settle_s: float = 0.5
    """Secure pose held (and its sag corrected) before the action and the recording."""
    record_after_s: float = 1.0
    """Recording continues this long after the action's hold."""
    ik_limit_margin_rad: float = 0.05
    ik_attempts: int = 3
    motion: MotionOptions = field(default_factory=lambda: MotionOptions(
        waypoint_spacing_m=0.02, first_waypoint_starts=3, first_waypoint_solutions=2))


BIMANUAL = BimanualOptions()


@dataclass(frozen=True)
class BimanualPlan:
    action_hand: Side
    securing_hand: Side
    grasp: GraspCandidate
    secure: SecurePose
    body_joint_names: tuple[str, ...]
    """Torso and both arms."""
    body_waypoints: np.ndarray
    """Body joints at the pre-poses, then along the securing hand's slide-in, shape (K, J)."""
    secure_waypoints_m: np.ndarray
    """Securing hand TCP along the slide-in, shape (K, 3)."""
    action: GraspPlan
    """Approach, grasp and lift from the last body waypoint, solved for the whole body
    with the securing hand held at its pose."""
    min_limit_distance_rad: float

    def __post_init__(self) -> None:
        frozen_arrays(self)


@dataclass(frozen=True)
class BimanualOutcome:
    status: BimanualStatus
    action_hand: Side | None
    securing_hand: Side | None
    reason: str
    grasp: GraspOutcome | None = None
    detection: FallDetection | None = None
    force_z_n: np.ndarray | None = None
    """Securing hand's wrist force along gravity during the action, shape (K,) [N]."""
    rate_hz: float | None = None
    graph_new: SupportGraph | None = None
    """G_new of Algorithm 5 (None when the action did not run)."""
    graph_corrected: SupportGraph | None = None
    """G_corr of Algorithm 5."""


class SecuringHandWatch:
    """Records the securing hand's wrist force along gravity (call it every control period,
    e.g. as a skill's `on_step`) and gives Algorithm 5's verdict on the recording."""

    def __init__(self, model: mujoco.MjModel, side: Side) -> None:
        self.model, self.side = model, side
        self.forces: list[float] = []

    def __call__(self, step_data: mujoco.MjData) -> None:
        self.forces.append(wrist_force_along_gravity_n(self.model, step_data, self.side))

    def outcome(self, status: BimanualStatus, action_hand: Side, action_reason: str,
                graph: SupportGraph, target: str, supporting: str, rate_hz: float,
                fall: FallDetectionParameters, grasp: GraspOutcome | None = None
                ) -> BimanualOutcome:
        """`detect_fall` on the recording and `apply_fall_outcome` on `graph`."""
        force = np.asarray(self.forces)
        force.setflags(write=False)
        detection = detect_fall(force, rate_hz, fall)
        graph_new, graph_corrected = apply_fall_outcome(graph, hand_name(self.side), target,
                                                        supporting, detection)
        verdict = (f"{supporting} fell into the {self.side} hand" if detection.fired
                   else f"{supporting} stayed")
        return BimanualOutcome(
            status, action_hand, self.side,
            f"{action_reason}; {verdict} (peak filtered force {detection.peak_n:.3f} N)",
            grasp, detection, force, rate_hz, graph_new, graph_corrected,
        )


def hand_name(side: Side) -> str:
    """The securing hand's vertex in support graphs."""
    return f"{side}_hand"


def choose_hands(target_position_m: np.ndarray) -> tuple[Side, Side]:
    """(action hand, securing hand): the hand on the target's side of the robot's base acts."""
    return ("right", "left") if float(target_position_m[1]) < 0.0 else ("left", "right")


def _posture_of(model: mujoco.MjModel, q_full: np.ndarray, names) -> dict[str, float]:
    return {name: float(q_full[model.joint(name).qposadr[0]]) for name in names}


def plan_bimanual(
    robot: RobotName,
    world: World,
    data: mujoco.MjData,
    target: str,
    supporting: str,
    options: BimanualOptions = BIMANUAL,
) -> tuple[BimanualPlan | None, BimanualStatus, str]:
    """Algorithm 5's poses and SolveBimanualIK for lifting `target` while securing
    `supporting`; the first feasible (secure pose, grasp) pair, both in preference order.
    The hands of `choose_hands` are tried first, then the other way round (an overhang on
    the target's side may only be reachable by the hand of that side)."""
    first = choose_hands(world.current_scene(data).object(target).pose.position_m)
    misses = []
    for hands in (first, first[::-1]):
        plan, status, reason = _plan_with_hands(robot, world, data, target, supporting, hands,
                                                options)
        if plan is not None:
            return plan, status, reason
        misses.append((status, reason))
    return None, misses[0][0], "; ".join(reason for _, reason in misses)


def _plan_with_hands(
    robot: RobotName,
    world: World,
    data: mujoco.MjData,
    target: str,
    supporting: str,
    hands: tuple[Side, Side],
    options: BimanualOptions,
) -> tuple[BimanualPlan | None, BimanualStatus, str]:
    handles = RobotHandles.from_model(world.model, robot)
    scene = world.current_scene(data)
    action_hand, securing_hand = hands
    spec = ik_spec(scene, robot)
    posture = handles.posture(data)
    ik_options = IkOptions(max_attempts=options.ik_attempts,
                           limit_margin_rad=options.ik_limit_margin_rad)
    secures = _reachable(
        robot, spec, posture, ik_options, securing_hand,
        [(c, [pose(c.tcp_m, c.rotation)]) for c in
         secure_pose_candidates(robot, securing_hand, scene, supporting, options.secure)],
        options.max_secure_candidates,
    )
    if not secures:
        return None, BimanualStatus.NO_SECURE_POSE, \
            f"no {securing_hand} hand pose under {supporting}'s overhang is free and reachable"
    top, side = grasp_candidates(robot, world, data, scene.object(target), (action_hand,),
                                 options.grasp)
    grasps = _reachable(
        robot, spec, posture, ik_options, action_hand,
        [(c, [pose(c.pre_grasp_m(options.grasp), c.rotation), pose(c.tcp_m, c.rotation)])
         for c in top + side],
        options.max_grasp_candidates,
    )
    if not grasps:
        return None, BimanualStatus.NO_GRASP, \
            f"no grasp of {target} ({len(top)} top, {len(side)} side) is reachable"
    body = bimanual_solver(robot, spec=spec, posture=posture, options=ik_options)
    grippers = {action_hand: 0.0, securing_hand: options.grasp.gripper_closed_m}
    everything = WorldClearance(world, handles, grippers=grippers)
    but_target = WorldClearance(world, handles, ignore=(target,), grippers=grippers)
    rng = np.random.default_rng(0)
    names = body.active
    adr = np.array([body.full_model.joint(n).qposadr[0] for n in names])
    tried = 0
    for secure in secures:
        slide = secure_path(secure, options.secure)
        held = pose(secure.tcp_m, secure.rotation)
        for grasp in grasps:
            if tried == options.max_pairs:
                break
            tried += 1
            pre = pose(grasp.pre_grasp_m(options.grasp), grasp.rotation)
            targets = [{action_hand: pre, securing_hand: pose(p, secure.rotation)} for p in slide]
            found = best_path(robot, body, targets, rng, options.motion,
                              lambda q, s=body: everything.clear(data, s, q))
            if found is None or not everything.move_clear(data, body, posture, found[0][0],
                                                          options.move_check_steps):
                continue  # MoveBody, a joint-space move, would sweep an arm through the world
            path, grasp_index = grasp_path(grasp, options.grasp)
            action_targets = [{action_hand: pose(p, grasp.rotation), securing_hand: held}
                              for p in path]
            qs = solve_path(body, action_targets, options.motion, q_first=found[0][-1])
            if qs is None or not all(but_target.clear(data, body, q)
                                     for q in qs[1:grasp_index + 1]):
                continue
            margin = min(limit_distance_rad(robot, body, q) for q in qs)
            action = GraspPlan(grasp, names, qs[:, adr], path, grasp_index, margin)
            return (
                BimanualPlan(action_hand, securing_hand, grasp, secure, names,
                             found[0][:, adr], slide, action, min(found[1], margin)),
                BimanualStatus.EXECUTED,
                f"{grasp.kind} grasp with the {action_hand} hand, {secure.face} face of the "
                f"{securing_hand} hand up under {supporting}",
            )
    return None, BimanualStatus.NO_BIMANUAL_IK, \
        f"none of {tried} pairs of {len(secures)} secure poses and {len(grasps)} grasps " \
        f"has collision-free IK"


def _reachable(robot: RobotName, spec, posture, ik_options: IkOptions, side: Side,
               candidates: list, limit: int) -> list:
    """The first `limit` candidates whose poses the `side` arm and the torso reach (a cheap
    filter before the bimanual search); `candidates` are (candidate, [4x4 poses])."""
    solver = arm_solver(robot, side, with_torso=True, posture=posture, spec=spec,
                        options=ik_options)
    kept = []
    for candidate, poses in candidates:
        if all(solver.solve({side: p}).success for p in poses):
            kept.append(candidate)
            if len(kept) == limit:
                break
    return kept


def execute_bimanual(
    world: World,
    data: mujoco.MjData,
    robot: RobotName,
    target: str,
    supporting: str,
    graph: SupportGraph,
    options: BimanualOptions = BIMANUAL,
    model: tuple[World, mujoco.MjData] | None = None,
) -> BimanualOutcome:
    """Algorithm 5: secure `supporting`, lift `target`, detect a fall, correct `graph`;
    planned in `model` (the robot's model of the scene, posed as `data`) when given."""
    plan_world, plan_data = model or (world, data)
    plan, status, reason = plan_bimanual(robot, plan_world, plan_data, target, supporting,
                                         options)
    if plan is None:
        return BimanualOutcome(status, None, None, reason)
    return execute_bimanual_plan(world, data, robot, target, supporting, graph, plan, options)


def execute_bimanual_plan(
    world: World,
    data: mujoco.MjData,
    robot: RobotName,
    target: str,
    supporting: str,
    graph: SupportGraph,
    plan: BimanualPlan,
    options: BimanualOptions = BIMANUAL,
) -> BimanualOutcome:
    model, motion = world.model, options.motion
    handles = RobotHandles.from_model(model, robot)
    set_gripper(data, handles, plan.action_hand, 0.0)
    set_gripper(data, handles, plan.securing_hand, options.grasp.gripper_closed_m)
    q_now = handles.q_of(data, plan.body_joint_names)
    track(world, data, handles, plan.body_joint_names, q_now, plan.body_waypoints[0],
          options.move_time_s, motion)  # MoveBody
    follow(world, data, handles, plan.body_joint_names, plan.body_waypoints,
           plan.secure_waypoints_m, options.secure.speed_m_s, motion)
    hold_on_target(world, data, handles, plan.body_joint_names, plan.body_waypoints[-1],
                   options.settle_s, motion)
    watch = SecuringHandWatch(model, plan.securing_hand)
    grasp = execute_grasp_plan(world, data, robot, target, plan.action, options.grasp, watch)
    hold(world, data, options.record_after_s, motion, watch)
    status = BimanualStatus.EXECUTED if grasp.success else BimanualStatus.ACTION_FAILED
    return watch.outcome(status, plan.action_hand, grasp.reason, graph, target, supporting,
                         1.0 / (model.opt.timestep * motion.control_every_steps), options.fall,
                         grasp)
