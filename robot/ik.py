"""Inverse kinematics with mink: single-arm pose targets and bimanual targets (arms + torso).

A solver works on a reduced MuJoCo model in which only its joints move (every other
joint is folded into the body frames at the given posture), so each mink step
solves a QP over 7-8 (single arm) or ~17 (bimanual) velocities with daqp. Limits:
joint limits, and collision avoidance between the two forearms/hands and of the moving
robot with a geom named `table` when the model has one (a converged solution that
penetrates is rejected). A posture task regularizes towards the
start posture. Unreachable targets give `IkResult(success=False, ...)`, never an
exception.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import mink
import mujoco
import numpy as np

from robot.models.mjcf_builder import PROFILES, build_robot_spec
from robot.models.robot_data import SIDES, RobotName, Side, load_robot_data

QP_SOLVER = "daqp"
PENETRATION_TOLERANCE_M = 1e-3
"""A converged solution whose collision pairs overlap deeper than this is not a solution."""


@dataclass(frozen=True)
class IkOptions:
    """Solver settings; tolerances in [m] and [rad]."""

    position_tolerance_m: float = 1e-3
    orientation_tolerance_rad: float = 1e-2
    max_iterations: int = 60  # per attempt
    stall_step_rad: float = 1e-8
    """An attempt whose step moves no joint more than this [rad] has converged where the
    tolerances do not hold (a local minimum, or a limit in the way) and stops there: such
    attempts took 88 % of the iterations running on to `max_iterations`; of 481
    successful attempts of a push plan, none took a step this small before it succeeded."""
    max_attempts: int = 10  # first from the start posture, then from random seeds
    orientation_cost: float = 0.5
    posture_cost: float = 1e-3
    lm_damping: float = 1e-2
    collision_margin_m: float = 0.01
    collision_detection_m: float = 0.08
    limit_margin_rad: float = 0.0
    """Keep limited joints this far inside their range [rad] (or [m] for slides); a start
    inside the margin is pushed out. 0 allows solutions on the limits."""
    seed: int = 0


@dataclass(frozen=True)
class IkResult:
    """Outcome of one solve; `q` is the full robot qpos (robot model order), read-only."""

    success: bool
    position_error_m: float
    orientation_error_rad: float
    iterations: int
    q: np.ndarray


def _fold_joint(body: mujoco.MjsBody, joint: mujoco.MjsJoint, value: float) -> None:
    """Make `joint` rigid at `value` by moving its motion into the body frame."""
    if np.any(np.asarray(joint.pos) != 0.0):
        raise ValueError(f"joint {joint.name!r} is not at its body origin; cannot fold it")
    quat = np.asarray(body.quat, dtype=float)
    if joint.type == mujoco.mjtJoint.mjJNT_HINGE:
        motion = np.zeros(4)
        mujoco.mju_axisAngle2Quat(motion, np.asarray(joint.axis, dtype=float), value)
        out = np.zeros(4)
        mujoco.mju_mulQuat(out, quat / np.linalg.norm(quat), motion)
        body.quat = out
    elif joint.type == mujoco.mjtJoint.mjJNT_SLIDE:
        shift = np.zeros(3)
        mujoco.mju_rotVecQuat(
            shift, np.asarray(joint.axis, dtype=float) * value, quat / np.linalg.norm(quat)
        )
        body.pos = np.asarray(body.pos) + shift


def reduced_model(spec: mujoco.MjSpec, active: Sequence[str], posture: Mapping[str, float]):
    """Compile a copy of `spec` in which only `active` joints move (others fixed at `posture`)."""
    spec = spec.copy()
    for collection in (spec.keys, spec.actuators, spec.equalities, spec.sensors, spec.tendons):
        for element in list(collection):
            spec.delete(element)
    for joint in list(spec.joints):
        if joint.name not in active:
            if joint.type != mujoco.mjtJoint.mjJNT_FREE:
                _fold_joint(joint.parent, joint, posture.get(joint.name, 0.0))
            spec.delete(joint)
    return spec.compile()


def _geoms_of_class_bits(model: mujoco.MjModel, contype: int) -> list[int]:
    return [g for g in range(model.ngeom) if model.geom_contype[g] == contype]


class IkSolver:
    """mink IK for fixed `active` joints and TCP sites of `robot`, around a start posture."""

    def __init__(
        self,
        robot: RobotName,
        sides: Sequence[Side],
        active: Sequence[str],
        posture: Mapping[str, float] | None = None,
        spec: mujoco.MjSpec | None = None,
        options: IkOptions = IkOptions(),
    ):
        self.robot, self.sides, self.options = robot, tuple(sides), options
        self.spec = spec if spec is not None else build_robot_spec(robot)
        self.full_model = self.spec.compile()
        self.posture = {**home_posture(robot), **(posture or {})}
        self.model = reduced_model(self.spec, active, self.posture)
        self.active = tuple(self.model.joint(j).name for j in range(self.model.njnt))
        self.configuration = mink.Configuration(self.model)
        self.q_start = np.array([self.posture.get(n, 0.0) for n in self.active])
        self.frame_tasks = {
            side: mink.FrameTask(
                f"tcp_{side}",
                "site",
                position_cost=1.0,
                orientation_cost=options.orientation_cost,
                lm_damping=options.lm_damping,
            )
            for side in self.sides
        }
        self.posture_task = mink.PostureTask(self.model, cost=options.posture_cost)
        self.posture_task.set_target(self.q_start)
        self.tasks = [*self.frame_tasks.values(), self.posture_task]
        self.limits: list[mink.Limit] = [
            mink.ConfigurationLimit(self.model, min_distance_from_limits=options.limit_margin_rad)
        ]
        pairs = self._collision_pairs()
        if pairs:
            self.limits.append(
                mink.CollisionAvoidanceLimit(
                    self.model,
                    pairs,
                    minimum_distance_from_collisions=options.collision_margin_m,
                    collision_detection_distance=options.collision_detection_m,
                )
            )
        self._lower = np.where(self.model.jnt_limited, self.model.jnt_range[:, 0], -np.pi)
        self._upper = np.where(self.model.jnt_limited, self.model.jnt_range[:, 1], np.pi)
        self._rng = np.random.default_rng(options.seed)
        qpos_adr = [self.full_model.jnt_qposadr[self.full_model.joint(n).id] for n in self.active]
        self._full_index = np.array(qpos_adr, dtype=int)
        self._full_q = np.zeros(self.full_model.nq)
        for name, value in self.posture.items():
            self._full_q[self.full_model.jnt_qposadr[self.full_model.joint(name).id]] = value

    def _collision_pairs(self) -> list[tuple[list[int], list[int]]]:
        left = _geoms_of_class_bits(self.model, 4)
        right = _geoms_of_class_bits(self.model, 8)
        pairs = [(left, right)] if left and right else []
        table = [g for g in range(self.model.ngeom) if self.model.geom(g).name == "table"]
        if table:
            pairs.append((left + right, table))
            # the rest of the robot that the active joints move (upper arms, and the torso
            # when it is active) must not lean into the table either
            hands = set(left + right) | set(table)
            moving = [
                g for g in range(self.model.ngeom)
                if g not in hands and self.model.body_weldid[self.model.geom_bodyid[g]] != 0
                and self.model.geom_conaffinity[g] & 1
            ]
            if moving:
                pairs.append((moving, table))
        return pairs

    def _errors(self) -> tuple[float, float]:
        pos, rot = 0.0, 0.0
        for task in self.frame_tasks.values():
            error = task.compute_error(self.configuration)
            pos = max(pos, float(np.linalg.norm(error[:3])))
            rot = max(rot, float(np.linalg.norm(error[3:])))
        return pos, rot

    def _attempt(self, q0: np.ndarray) -> tuple[bool, int]:
        options = self.options
        self.configuration.update(q0)
        for iteration in range(1, options.max_iterations + 1):
            try:
                velocity = mink.solve_ik(
                    self.configuration, self.tasks, 1.0, QP_SOLVER, damping=1e-6, limits=self.limits
                )
            except mink.NoSolutionFound:
                return False, iteration
            self.configuration.integrate_inplace(velocity, 1.0)
            if self._within_tolerance():
                # a step from a random start can carry a limb through the thin table top,
                # where the distance constraint no longer pushes it out: reject that
                if self._penetration_m() > PENETRATION_TOLERANCE_M:
                    return False, iteration
                return True, iteration
            if np.abs(velocity).max() <= options.stall_step_rad:
                return False, iteration
        return False, options.max_iterations

    def _within_tolerance(self) -> bool:
        pos, rot = self._errors()
        return pos <= self.options.position_tolerance_m and \
            rot <= self.options.orientation_tolerance_rad

    def _penetration_m(self) -> float:
        """Deepest penetration among the collision-avoidance pairs at the current q [m]."""
        deepest = 0.0
        for limit in self.limits:
            if isinstance(limit, mink.CollisionAvoidanceLimit):
                for g1, g2 in limit.geom_id_pairs:
                    distance = mujoco.mj_geomDistance(
                        self.model, self.configuration.data, g1, g2, 0.0, None
                    )
                    deepest = max(deepest, -distance)
        return deepest

    def random_q(self, rng: np.random.Generator) -> np.ndarray:
        """Uniform in-limit values of the active joints (continuous ones in +-pi), shape (n,)."""
        return rng.uniform(self._lower, self._upper)

    def active_q(self, q_full: np.ndarray) -> np.ndarray:
        """The active joints' values, shape (n,), of a full robot qpos (robot model order)."""
        return np.asarray(q_full, dtype=float)[self._full_index]

    def solve(
        self, targets: Mapping[Side, np.ndarray], q_init: np.ndarray | None = None
    ) -> IkResult:
        """Reach 4x4 world poses `targets[side]` for the TCP sites."""
        for side, pose in targets.items():
            if side not in self.frame_tasks:
                raise KeyError(f"solver has no {side!r} hand; it solves for {list(self.sides)}")
            self.frame_tasks[side].set_target(mink.SE3.from_matrix(np.asarray(pose, dtype=float)))
        start = self.q_start if q_init is None else np.asarray(q_init, dtype=float)
        iterations, best = 0, None
        for attempt in range(self.options.max_attempts):
            q0 = start if attempt == 0 else self._rng.uniform(self._lower, self._upper)
            ok, used = self._attempt(q0)
            iterations += used
            pos, rot = self._errors()
            if best is None or ok or (not best[0] and pos + rot < best[1] + best[2]):
                best = (ok, pos, rot, self.configuration.q.copy())
            if ok:
                break
        success, pos, rot, q = best
        full = self._full_q.copy()
        full[self._full_index] = q
        full.setflags(write=False)
        return IkResult(bool(success), pos, rot, iterations, full)


def home_posture(robot: RobotName) -> dict[str, float]:
    """IK start posture: the zero configuration unless the robot profile names one."""
    return dict(PROFILES[robot].home)


def arm_solver(robot: RobotName, side: Side, with_torso: bool = False, **kwargs) -> IkSolver:
    """Single-arm solver: the arm's joints move (and the torso's, `with_torso`), the rest
    stays at the posture."""
    if side not in SIDES:
        raise ValueError(f"side must be one of {list(SIDES)}, got {side!r}")
    data = load_robot_data(robot)
    torso = data.chains["torso"] if with_torso else ()
    return IkSolver(robot, (side,), (*torso, *data.arm_joints(side)), **kwargs)


def bimanual_solver(robot: RobotName, **kwargs) -> IkSolver:
    """Both arms and the torso (thesis Algorithm 5, SolveBimanualIK)."""
    data = load_robot_data(robot)
    torso = data.chains["torso"]
    return IkSolver(
        robot, SIDES, (*torso, *data.arm_joints("left"), *data.arm_joints("right")), **kwargs
    )


def sample_reachable_targets(
    solver: IkSolver, n: int, seed: int = 0
) -> list[dict[Side, np.ndarray]]:
    """`n` TCP target sets from FK of random in-limit configurations of the solver's joints.

    Configurations whose robot geoms touch each other (or the world) are redrawn.
    """
    rng = np.random.default_rng(seed)
    data = mujoco.MjData(solver.model)
    targets: list[dict[Side, np.ndarray]] = []
    while len(targets) < n:
        data.qpos[:] = rng.uniform(solver._lower, solver._upper)
        mujoco.mj_kinematics(solver.model, data)
        mujoco.mj_collision(solver.model, data)
        if data.ncon:
            continue
        poses = {}
        for side in solver.sides:
            site = data.site(f"tcp_{side}")
            pose = np.eye(4)
            pose[:3, :3], pose[:3, 3] = site.xmat.reshape(3, 3), site.xpos
            poses[side] = pose
        targets.append(poses)
    return targets
