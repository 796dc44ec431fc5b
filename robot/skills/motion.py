"""Shared motion pieces of the skills: Cartesian paths by IK, joint tracking, contact checks.

A skill plans a TCP path (4x4 poses), solves it waypoint by waypoint with a single-arm
or bimanual `IkSolver` (warm-started along the path, rejecting IK branch switches), and
executes it by feeding interpolated joint targets to the position actuators
(ctrl = q). The first waypoint is solved from several starts and the solutions farthest
from the joint limits (Δq_min, thesis §5.2.3) are tried first.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from robot.ik import IkSolver
from robot.models.hands import gripper_joint_names
from robot.models.robot_data import RobotName, Side
from robot.scene_world import RobotHandles, arm_limit_distance_rad
from robot.step_observers import notify
from robot.world import World


@dataclass(frozen=True)
class MotionOptions:
    waypoint_spacing_m: float = 0.01
    max_joint_step_rad: float = 0.35
    """A larger jump between consecutive waypoints means IK switched branch: reject."""
    first_waypoint_starts: int = 4
    """IK solves for the first waypoint (from the solver's posture, then random starts)."""
    first_waypoint_solutions: int = 2
    """Stop after this many distinct first-waypoint solutions; the path is tried from each."""
    control_every_steps: int = 5
    hold_integral_gain: float = 0.05
    """`hold_on_target`: fraction of the joint error added to ctrl every control period."""


MOTION = MotionOptions()


def frozen_arrays(instance) -> None:
    """In a frozen dataclass's `__post_init__`: make every ndarray field a read-only copy."""
    for name, value in vars(instance).items():
        if isinstance(value, np.ndarray):
            array = np.array(value, dtype=float)
            array.setflags(write=False)
            object.__setattr__(instance, name, array)


def segment_m(a: np.ndarray, b: np.ndarray, spacing_m: float) -> np.ndarray:
    """Points from a (excluded) to b (included), at most `spacing_m` apart, shape (n, 3)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    n = max(1, int(np.ceil(np.linalg.norm(b - a) / spacing_m)))
    return a + (b - a) * (np.arange(1, n + 1) / n)[:, None]


def pose(position_m: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = rotation, position_m
    return out


def solve_path(
    solver: IkSolver,
    targets: Sequence[dict[Side, np.ndarray]],
    options: MotionOptions = MOTION,
    q_first: np.ndarray | None = None,
) -> np.ndarray | None:
    """Full robot q at each waypoint, shape (K, nq), or None if IK fails or jumps.

    `targets[k]` maps each hand of the solver to its 4x4 TCP pose at waypoint k;
    `q_first` (full robot q) is a known solution of the first waypoint.
    """
    qs, q_prev = [], q_first
    for k, target in enumerate(targets):
        if k == 0 and q_first is not None:
            qs.append(q_first)
            continue
        result = solver.solve(target, None if q_prev is None else solver.active_q(q_prev))
        if not result.success:
            return None
        if q_prev is not None and np.abs(result.q - q_prev).max() > options.max_joint_step_rad:
            return None
        qs.append(result.q)
        q_prev = result.q
    return np.array(qs)


def limit_distance_rad(robot: RobotName, solver: IkSolver, q: np.ndarray) -> float:
    """Δq_min over the solver's hands at one full robot q."""
    return min(arm_limit_distance_rad(robot, side, solver.full_model, q) for side in solver.sides)


def first_waypoint_solutions(
    robot: RobotName,
    solver: IkSolver,
    target: dict[Side, np.ndarray],
    rng: np.random.Generator,
    options: MotionOptions = MOTION,
) -> list[np.ndarray]:
    """Distinct IK solutions (full robot q) of `target`, farthest from the joint limits first."""
    found: list[tuple[float, np.ndarray]] = []
    for start in range(options.first_waypoint_starts):
        result = solver.solve(target, None if start == 0 else solver.random_q(rng))
        if not result.success or any(np.abs(result.q - q).max() < 0.05 for _, q in found):
            continue
        found.append((limit_distance_rad(robot, solver, result.q), result.q))
        if len(found) == options.first_waypoint_solutions:
            break
    found.sort(key=lambda item: -item[0])
    return [q for _, q in found]


def feasible_paths(
    robot: RobotName,
    solver: IkSolver,
    targets: Sequence[dict[Side, np.ndarray]],
    rng: np.random.Generator,
    options: MotionOptions = MOTION,
    accept: Callable[[np.ndarray], bool] | None = None,
) -> list[tuple[np.ndarray, float]]:
    """Every path (K, nq) found from the first waypoint's distinct IK solutions, with its
    Δq_min over the waypoints. `accept(q_full)`, if given, must hold at every waypoint
    (e.g. a clearance check)."""
    paths = []
    for q_first in first_waypoint_solutions(robot, solver, targets[0], rng, options):
        if accept is not None and not accept(q_first):
            continue
        qs = solve_path(solver, targets, options, q_first)
        if qs is None or (accept is not None and not all(accept(q) for q in qs[1:])):
            continue
        paths.append((qs, min(limit_distance_rad(robot, solver, q) for q in qs)))
    return paths


def best_path(
    robot: RobotName,
    solver: IkSolver,
    targets: Sequence[dict[Side, np.ndarray]],
    rng: np.random.Generator,
    options: MotionOptions = MOTION,
    accept: Callable[[np.ndarray], bool] | None = None,
) -> tuple[np.ndarray, float] | None:
    """The path (K, nq) with the largest Δq_min over its waypoints, and that Δq_min
    (`feasible_paths`' first of the largest)."""
    best: tuple[np.ndarray, float] | None = None
    for qs, margin in feasible_paths(robot, solver, targets, rng, options, accept):
        if best is None or margin > best[1]:
            best = (qs, margin)
    return best


def smooth_step(fraction: np.ndarray | float) -> np.ndarray | float:
    """Cosine time scaling 0 -> 1 with zero velocity at both ends."""
    return 0.5 * (1.0 - np.cos(np.pi * np.clip(fraction, 0.0, 1.0)))


def _ramp(
    world: World, data: mujoco.MjData, actuators: np.ndarray, joint_waypoints: np.ndarray,
    arc: np.ndarray, duration_s: float, options: MotionOptions, on_step,
) -> None:
    """Actuator targets along piecewise-linear joint waypoints (K, J), parametrized by
    `arc` (K,) increasing from 0, with cosine time scaling over `duration_s`."""
    model = world.model
    n = max(1, int(np.ceil(duration_s / (model.opt.timestep * options.control_every_steps))))
    s = smooth_step(np.arange(1, n + 1) / n) * arc[-1]  # all targets at once: the same floats
    targets = np.stack([np.interp(s, arc, column) for column in joint_waypoints.T], axis=1)
    for target in targets:
        data.ctrl[actuators] = target
        mujoco.mj_step(model, data, nstep=options.control_every_steps)
        notify(data)
        if on_step is not None:
            on_step(data)


def _actuators(handles: RobotHandles, names: Sequence[str]) -> np.ndarray:
    index = {n: i for i, n in enumerate(handles.joint_names)}
    return handles.actuator_ids[[index[n] for n in names]]


def track(
    world: World,
    data: mujoco.MjData,
    handles: RobotHandles,
    names: Sequence[str],
    q_from: np.ndarray,
    q_to: np.ndarray,
    duration_s: float,
    options: MotionOptions = MOTION,
    on_step=None,
) -> None:
    """Joint-space move of the `names` actuator targets from q_from to q_to (smooth start
    and stop). `on_step(data)` runs after every control period (e.g. to record a sensor)."""
    waypoints = np.vstack([np.asarray(q_from, dtype=float), np.asarray(q_to, dtype=float)])
    _ramp(world, data, _actuators(handles, names), waypoints, np.array([0.0, 1.0]),
          duration_s, options, on_step)


def hold(
    world: World, data: mujoco.MjData, duration_s: float, options: MotionOptions = MOTION,
    on_step=None,
) -> None:
    """Step with the current actuator targets for `duration_s`."""
    n = max(1, int(np.ceil(duration_s / (world.model.opt.timestep * options.control_every_steps))))
    for _ in range(n):
        mujoco.mj_step(world.model, data, nstep=options.control_every_steps)
        notify(data)
        if on_step is not None:
            on_step(data)


def hold_on_target(
    world: World,
    data: mujoco.MjData,
    handles: RobotHandles,
    names: Sequence[str],
    q_target: np.ndarray,
    duration_s: float,
    options: MotionOptions = MOTION,
    on_step=None,
) -> None:
    """Hold `names` at `q_target` for `duration_s`, integrating the joint error into ctrl.

    Position actuators sag under a payload (an object in the hand, one resting on the
    palm); the integral term (gain `hold_integral_gain` per control period) removes the
    static error within a few tenths of a second.
    """
    index = {n: i for i, n in enumerate(handles.joint_names)}
    rows = np.array([index[n] for n in names])
    actuators = handles.actuator_ids[rows]
    q_target = np.asarray(q_target, dtype=float)
    n = max(1, int(np.ceil(duration_s / (world.model.opt.timestep * options.control_every_steps))))
    for _ in range(n):
        error = q_target - handles.q(data)[rows]
        data.ctrl[actuators] += options.hold_integral_gain * error
        mujoco.mj_step(world.model, data, nstep=options.control_every_steps)
        notify(data)
        if on_step is not None:
            on_step(data)


def follow(
    world: World,
    data: mujoco.MjData,
    handles: RobotHandles,
    names: Sequence[str],
    joint_waypoints: np.ndarray,
    tcp_waypoints_m: np.ndarray,
    speed_m_s: float,
    options: MotionOptions = MOTION,
    on_step=None,
) -> None:
    """Track joint waypoints (K, J) along the TCP path, smoothly started and stopped, at a
    mean TCP speed of `speed_m_s`.

    `tcp_waypoints_m` (K, 3) or (K, H, 3) are the TCP positions of the waypoints (for H
    hands, the longest hand move sets each segment's length).
    """
    joints = np.asarray(joint_waypoints, dtype=float)
    if len(joints) < 2:
        return
    tcp = np.asarray(tcp_waypoints_m, dtype=float).reshape(len(joints), -1, 3)
    lengths = np.max(np.linalg.norm(np.diff(tcp, axis=0), axis=2), axis=1)
    lengths = np.maximum(lengths, 1e-6)
    arc = np.concatenate([[0.0], np.cumsum(lengths)])
    _ramp(world, data, _actuators(handles, names), joints, arc,
          max(arc[-1] / speed_m_s, world.model.opt.timestep), options, on_step)


def set_gripper(data: mujoco.MjData, handles: RobotHandles, side: Side, closing_m: float) -> None:
    data.ctrl[handles.gripper_actuators[side]] = closing_m


def gripper_travel_m(model: mujoco.MjModel, data: mujoco.MjData, side: Side) -> float:
    """Closing travel of the `side` gripper's first finger [m]."""
    return float(data.qpos[model.joint(gripper_joint_names(side)[0]).qposadr[0]])


def robot_geom_ids(model: mujoco.MjModel, handles: RobotHandles) -> set[int]:
    """Every geom on a robot body (the bodies below the robot's root)."""
    joint_bodies = {int(model.jnt_bodyid[model.joint(n).id]) for n in handles.joint_names}
    roots = {int(model.body_rootid[b]) for b in joint_bodies}
    return {g for g in range(model.ngeom) if int(model.body_rootid[model.geom_bodyid[g]]) in roots}


class WorldClearance:
    """Distance checks between the robot's geoms and the world's (objects, table)."""

    def __init__(
        self, world: World, handles: RobotHandles, ignore: Sequence[str] = (),
        grippers: dict[Side, float] | None = None,
    ):
        """`ignore`: world bodies (e.g. the object being grasped) left out of the checks;
        `grippers`: closing travel [m] to check each listed hand's fingers at."""
        model = world.model
        self.world, self.handles = world, handles
        self.grippers = dict(grippers or {})
        robot = robot_geom_ids(model, handles)
        skip = {model.body(name).id for name in ignore}
        self.pairs = [
            (g1, g2) for g1 in sorted(robot) for g2 in range(model.ngeom)
            if g2 not in robot and model.geom_bodyid[g2] != 0  # not the robot, not the floor
            and model.geom_bodyid[g2] not in skip
            and (model.geom_contype[g1] & model.geom_conaffinity[g2]
                 or model.geom_contype[g2] & model.geom_conaffinity[g1])
        ]
        self._scratch = mujoco.MjData(model)

    def contacts(
        self, data: mujoco.MjData, qpos_robot: dict[str, float], margin_m: float = 0.0
    ) -> list[tuple[str, str]]:
        """(robot geom, world geom) pairs closer than `margin_m` with the robot at `qpos_robot`.

        The objects (and the grippers, unless `grippers` set them) stay where `data` has
        them; `data` itself is not changed.
        """
        model, scratch = self.world.model, self._scratch
        scratch.qpos[:] = data.qpos
        for name, value in qpos_robot.items():
            scratch.qpos[model.joint(name).qposadr[0]] = value
        for side, travel in self.grippers.items():
            for joint in gripper_joint_names(side):
                scratch.qpos[model.joint(joint).qposadr[0]] = travel
        mujoco.mj_kinematics(model, scratch)
        return [
            (model.geom(g1).name or str(g1), model.geom(g2).name or str(g2))
            for g1, g2 in self.pairs
            if mujoco.mj_geomDistance(model, scratch, g1, g2, margin_m + 0.01, None) < margin_m
        ]

    def contacts_at(self, data: mujoco.MjData, solver: IkSolver, q_full: np.ndarray,
                    margin_m: float = 0.0) -> list[tuple[str, str]]:
        """`contacts` with the robot at the solver's full robot q."""
        model = solver.full_model
        posture = {name: float(q_full[model.joint(name).qposadr[0]])
                   for name in self.handles.joint_names}
        return self.contacts(data, posture, margin_m)

    def clear(self, data: mujoco.MjData, solver: IkSolver, q_full: np.ndarray,
              margin_m: float = 0.0) -> bool:
        """No robot geom within `margin_m` of the world at the solver's full robot q."""
        return not self.contacts_at(data, solver, q_full, margin_m)

    def joint_move_clear(self, data: mujoco.MjData, names: Sequence[str], q_from: np.ndarray,
                         q_to: np.ndarray, steps: int, margin_m: float = 0.0) -> bool:
        """Whether a straight move of the joints `names` from `q_from` to `q_to` (`steps`
        configurations along it, and its end) keeps the robot `margin_m` off the world."""
        q_from, q_to = np.asarray(q_from, float), np.asarray(q_to, float)
        return not any(self.contacts(data, dict(zip(names, q_from + (q_to - q_from) * t,
                                                   strict=True)), margin_m)
                       for t in np.linspace(0.0, 1.0, steps + 2)[1:])

    def move_clear(self, data: mujoco.MjData, solver: IkSolver, posture: dict[str, float],
                   q_to: np.ndarray, steps: int) -> bool:
        """Whether a straight joint-space move from `posture` to the solver's full q `q_to`
        (`steps` configurations along it, and its end) keeps the robot off the world."""
        names = self.handles.joint_names
        model = solver.full_model

        def robot_q(q_full: np.ndarray) -> np.ndarray:
            return np.array([q_full[model.joint(name).qposadr[0]] for name in names])

        return self.joint_move_clear(data, names, robot_q(full_q(solver, posture)),
                                     robot_q(q_to), steps)


def full_q(solver: IkSolver, posture: dict[str, float]) -> np.ndarray:
    """The solver's full robot configuration holding `posture` (other joints zero)."""
    q = np.zeros(solver.full_model.nq)
    for name, value in posture.items():
        q[solver.full_model.joint(name).qposadr[0]] = value
    return q


def robot_world_contacts(
    world: World,
    data: mujoco.MjData,
    handles: RobotHandles,
    qpos_robot: dict[str, float],
    margin_m: float = 0.0,
) -> list[tuple[str, str]]:
    """`WorldClearance.contacts` for one configuration."""
    return WorldClearance(world, handles).contacts(data, qpos_robot, margin_m)
