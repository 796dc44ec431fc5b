"""A scene's world with the robot in it: table, objects and ARMAR-6 / ARMAR-III at the origin.

The robot spec (`robot.models.mjcf_builder.build_robot_spec`) is attached to the scene's
world spec (`robot.world.build_world_spec`) with an empty prefix, so every robot name
(`tcp_left`, `ft_right_force`, actuators named after joints, ...) and every world name
(`table`, `table_top`, objects) resolves unchanged; a scene object named like a robot
element is rejected. The robot stands at the origin facing +x (its model's own frame).

The compiled model has a keyframe `start`: objects as placed and the robot in its start
posture (both hands 20 cm above the table top, fingers down, in front of the shoulders,
the IK solution over a few hand headings and starts that is farthest from the joint
limits; ARMAR-III leans its hip 0.3 rad towards the table; for an arm that cannot hold
that pose, its home posture if its hand is above the table) with `ctrl` equal to that
posture, so the position actuators hold it while the objects settle. `new_robot_data`
resets to it.

Hand frames (fingers down, finger and palm points) are in `robot.hand_frames`.

Reach (measured with `reachable_mask`, fingers down, fingertips 1.5 cm above a 0.85 m
table): ARMAR-6 reaches x 0.3-0.9 m in front of it with either hand; ARMAR-III x 0.3-0.7 m
with each hand from its own side to the midline (y 0 to +-0.3 m), less at 20 cm above
the table. Use `reachable_mask` to check a scenario's points.
"""

from __future__ import annotations

import contextlib
import functools
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from perception.scene import TABLE, Scene
from robot.hand_frames import fingers_down_rotation, robot_model
from robot.ik import IkOptions, arm_solver, home_posture
from robot.models.hands import (
    gripper_joint_names,
)
from robot.models.mjcf_builder import build_robot_spec
from robot.models.robot_data import SIDES, RobotName, Side, load_robot_data
from robot.physics import PHYSICS, PhysicsConfig
from robot.world import World, build_world_spec

START_KEY = "start"
IK_TABLE_GEOM = "table"
"""Name `robot.ik` looks for; the IK spec carries a copy of the table top under it."""
START_HEIGHT_ABOVE_TABLE_M = 0.20
START_TCP_XY_M: dict[str, tuple[float, float]] = {"left": (0.35, 0.30), "right": (0.35, -0.30)}
START_HEADINGS_RAD = (0.0, np.pi / 4, -np.pi / 4, np.pi / 2, -np.pi / 2)
"""Hand headings tried for the start posture; the one farthest from the joint limits wins."""
START_LIMIT_MARGIN_RAD = 0.1
START_SEEDS = 3
"""IK starts per heading (home posture, then random); the start posture is the solution
farthest from the joint limits (Δq_min of §5.2.3), so later IK warm-started from it and
regularized towards it does not begin on a limit."""
START_TORSO_POSTURE: dict[str, dict[str, float]] = {"armar6": {}, "armar3": {"Hip Pitch": -0.3}}
"""Torso joints of the start posture: ARMAR-III leans 17 deg towards the table (its shoulders
are 0.5 m above the table top and its forearm is 0.24 m long)."""

@dataclass(frozen=True)
class RobotHandles:
    """Where the robot lives in a compiled world model (resolved once by name)."""

    name: RobotName
    joint_names: tuple[str, ...]
    """Every robot joint with a position actuator, in model order (grippers excluded)."""
    qpos_addresses: np.ndarray
    """qpos address of each of `joint_names`, shape (J,)."""
    qvel_addresses: np.ndarray
    """qvel address of each of `joint_names`, shape (J,)."""
    actuator_ids: np.ndarray
    """Actuator (named after the joint) of each of `joint_names`, shape (J,)."""
    gripper_actuators: dict[str, int]
    """side -> id of actuator `gripper_{side}` (closing travel per finger [m])."""

    @classmethod
    def from_model(cls, model: mujoco.MjModel, name: RobotName) -> RobotHandles:
        grippers = {j for side in SIDES for j in gripper_joint_names(side)}
        joints = [
            model.joint(i).name for i in range(model.njnt)
            if int(model.jnt_type[i]) in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)
            and model.joint(i).name not in grippers
        ]
        ids = [model.joint(j).id for j in joints]
        for side in SIDES:  # raises KeyError with MuJoCo's message if absent
            model.site(f"tcp_{side}")
        arrays = (
            np.array([model.jnt_qposadr[i] for i in ids], dtype=int),
            np.array([model.jnt_dofadr[i] for i in ids], dtype=int),
            np.array([model.actuator(j).id for j in joints], dtype=int),
        )
        for array in arrays:
            array.setflags(write=False)
        return cls(
            name, tuple(joints), *arrays,
            gripper_actuators={side: model.actuator(f"gripper_{side}").id for side in SIDES},
        )

    def q(self, data: mujoco.MjData) -> np.ndarray:
        """Robot joint positions, ordered as `joint_names`, shape (J,)."""
        return data.qpos[self.qpos_addresses].copy()

    def q_of(self, data: mujoco.MjData, names: Sequence[str]) -> np.ndarray:
        """Positions of the robot joints `names`, in that order, shape (len(names),)."""
        index = {name: i for i, name in enumerate(self.joint_names)}
        return self.q(data)[[index[name] for name in names]]

    def posture(self, data: mujoco.MjData) -> dict[str, float]:
        return dict(zip(self.joint_names, self.q(data).tolist(), strict=True))

    def set_targets(self, data: mujoco.MjData, posture: Mapping[str, float]) -> None:
        """Position-actuator targets (ctrl) for the joints named in `posture`."""
        index = {name: i for i, name in enumerate(self.joint_names)}
        for name, value in posture.items():
            data.ctrl[self.actuator_ids[index[name]]] = value


def ik_spec(scene: Scene, robot: RobotName) -> mujoco.MjSpec:
    """The robot's spec plus a static copy of the table top as geom `table` (for `robot.ik`)."""
    spec = build_robot_spec(robot)
    table = scene.table
    (cx, cy), (sx, sy, thickness) = table.center_xy_m, table.size_m
    body = spec.worldbody.add_body(name="ik_table", pos=[cx, cy, table.top_z_m - thickness / 2])
    body.add_geom(name=IK_TABLE_GEOM, type=mujoco.mjtGeom.mjGEOM_BOX,
                  size=[sx / 2, sy / 2, thickness / 2], contype=1, conaffinity=1)
    return spec


def tcp_pose(position_m: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = rotation, position_m
    return pose


class StartPostureError(RuntimeError):
    """No start posture with both hands above the table was found."""


def start_posture(scene: Scene, robot: RobotName) -> dict[str, float]:
    """Joint values with both hands `START_HEIGHT_ABOVE_TABLE_M` above the table, fingers down."""
    return dict(_start_posture_cached(robot, scene.table))


@functools.cache
def _start_posture_cached(robot: RobotName, table) -> tuple[tuple[str, float], ...]:
    scene = Scene(table, ())
    spec = ik_spec(scene, robot)
    posture = {**home_posture(robot), **START_TORSO_POSTURE[robot]}
    z = table.top_z_m + START_HEIGHT_ABOVE_TABLE_M
    options = IkOptions(max_attempts=4, limit_margin_rad=START_LIMIT_MARGIN_RAD)
    for side in SIDES:
        solver = arm_solver(robot, side, spec=spec, posture=posture, options=options)
        x, y = START_TCP_XY_M[side]
        best: tuple[float, np.ndarray] | None = None
        rng = np.random.default_rng(0)
        for heading in START_HEADINGS_RAD:
            target = tcp_pose(np.array([x, y, z]), fingers_down_rotation(robot, side, heading))
            for seed in range(START_SEEDS):
                result = solver.solve({side: target}, None if seed == 0 else solver.random_q(rng))
                if result.success:
                    margin = arm_limit_distance_rad(robot, side, solver.full_model, result.q)
                    if best is None or margin > best[0]:
                        best = (margin, result.q)
        if best is None:
            if _home_hands_above_table(robot, table):
                continue  # keep the home posture of this arm
            raise StartPostureError(f"{robot}: no fingers-down {side} hand at ({x}, {y}, {z})")
        model = solver.full_model
        for joint in load_robot_data(robot).arm_joints(side):
            posture[joint] = float(best[1][model.jnt_qposadr[model.joint(joint).id]])
    posture.update(gaze_posture(robot, posture, np.array(
        [table.center_xy_m[0] - GAZE_TARGET_BEFORE_TABLE_CENTRE_M, table.center_xy_m[1],
         table.top_z_m])))
    return tuple(sorted(posture.items()))


HEAD_CAMERA = "head_depth"
GAZE_TARGET_BEFORE_TABLE_CENTRE_M = 0.15
"""The head camera looks at the table top this far in front of the table's centre, where
the scenarios put their objects (the robot's reach, x 0.3-0.9 m)."""


def gaze_posture(
    robot: RobotName, posture: dict[str, float], target_m: np.ndarray, steps: int = 41
) -> dict[str, float]:
    """Neck joint values that point the `head_depth` camera at `target_m`.

    Coordinate search over each neck joint's range (three passes): the data gives the neck
    axes in different local frames per robot, so no closed form serves both.
    """
    model = robot_model(robot)
    data = mujoco.MjData(model)
    for name, value in posture.items():
        data.qpos[model.joint(name).qposadr[0]] = value
    camera = model.camera(HEAD_CAMERA).id
    necks = [j for j in range(model.njnt) if "neck" in model.joint(j).name.lower()
             and model.jnt_limited[j]]

    def alignment() -> float:
        mujoco.mj_kinematics(model, data)
        mujoco.mj_camlight(model, data)
        axes = data.cam_xmat[camera].reshape(3, 3)
        direction = target_m - data.cam_xpos[camera]
        # Look at the target first; among equally good gazes keep the image upright.
        return float(-axes[:, 2] @ direction / np.linalg.norm(direction) + 0.2 * axes[2, 1])

    for _ in range(3):
        for joint in necks:
            address = model.jnt_qposadr[joint]
            candidates = np.linspace(*model.jnt_range[joint], steps)
            scores = []
            for value in candidates:
                data.qpos[address] = value
                scores.append(alignment())
            data.qpos[address] = candidates[int(np.argmax(scores))]
    return {model.joint(j).name: float(data.qpos[model.jnt_qposadr[j]]) for j in necks}


def arm_limit_distance_rad(
    robot: RobotName, side: Side, model: mujoco.MjModel, qpos: np.ndarray
) -> float:
    """Δq_min of §5.2.3 at one configuration: the `side` arm's smallest distance to a limit
    (the model's joint ranges; unlimited joints never count).

    `qpos` is a full qpos of `model` (a robot model, or a world with the robot in it).
    """
    ids = np.array([model.joint(name).id for name in load_robot_data(robot).arm_joints(side)])
    q = np.asarray(qpos, dtype=float)[model.jnt_qposadr[ids]]
    lower, upper = model.jnt_range[ids].T
    distance = np.where(model.jnt_limited[ids].astype(bool), np.minimum(q - lower, upper - q),
                        np.inf)
    return float(np.min(distance))


GRASP_NOSLIP_ITERATIONS = 3
"""Robot worlds run MuJoCo's noslip solver after the main one: with soft contacts alone a
box held by the parallel gripper creeps down through the fingers by ~2 mm/s; with 3
noslip iterations it stays put. (A stiffer friction, `impratio` 10, also stops the creep
but makes a held object's contacts chatter at the timestep, which the wrist force
sensors of both hands pick up as a +-0.2 N square wave.)"""

_EMPTY_PREFIX_WARNING = "empty prefix"


@contextlib.contextmanager
def _quiet_empty_prefix():
    """Silence MuJoCo's warning about attaching with an empty prefix (we want the names)."""
    previous = mujoco.get_mju_user_warning()

    def forward(message: str) -> None:
        if _EMPTY_PREFIX_WARNING in message:
            return
        if previous is not None:
            previous(message)
        else:
            warnings.warn(message, stacklevel=2)

    mujoco.set_mju_user_warning(forward)
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=".*empty prefix.*")
            yield
    finally:
        mujoco.set_mju_user_warning(previous)


def _home_hands_above_table(robot: RobotName, table) -> bool:
    model = robot_model(robot)
    data = mujoco.MjData(model)
    for name, value in home_posture(robot).items():
        data.qpos[model.jnt_qposadr[model.joint(name).id]] = value
    mujoco.mj_kinematics(model, data)
    return all(
        data.site(f"tcp_{side}").xpos[2] > table.top_z_m + START_HEIGHT_ABOVE_TABLE_M / 2
        for side in SIDES
    )


def build_robot_world_spec(
    scene: Scene, robot: RobotName, physics: PhysicsConfig = PHYSICS
) -> mujoco.MjSpec:
    """World spec of `scene` with `robot` attached at the origin (names unprefixed)."""
    spec = build_world_spec(scene, physics)
    robot_spec = build_robot_spec(robot)
    robot_names = {e.name for e in (*robot_spec.bodies, *robot_spec.geoms, *robot_spec.joints)}
    clashes = sorted(
        name for obj in scene.objects for name in (obj.name, f"{obj.name}_free")
        if name in robot_names
    )
    if clashes or TABLE in robot_names:
        raise ValueError(f"scene names {clashes} are also {robot} element names; rename them")
    for key in list(robot_spec.keys):
        robot_spec.delete(key)
    spec.option.noslip_iterations = GRASP_NOSLIP_ITERATIONS
    with _quiet_empty_prefix():  # empty prefix: names stay as ik.py and sensors expect
        spec.attach(robot_spec, prefix="", frame=spec.worldbody.add_frame())
    return spec


def build_robot_world(
    scene: Scene, robot_name: RobotName, physics: PhysicsConfig = PHYSICS
) -> World:
    """Compiled world of `scene` with the robot; keyframe `start` holds its start posture."""
    spec = build_robot_world_spec(scene, robot_name, physics)
    with _quiet_empty_prefix():
        model = spec.compile()
    posture = start_posture(scene, robot_name)
    qpos = model.qpos0.copy()
    ctrl = np.zeros(model.nu)
    for name, value in posture.items():
        joint = model.joint(name)
        qpos[joint.qposadr[0]] = value
        ctrl[model.actuator(name).id] = value
    for obj in scene.objects:
        adr = model.joint(f"{obj.name}_free").qposadr[0]
        qpos[adr:adr + 7] = [*obj.pose.position_m, *obj.pose.quat_wxyz]
    spec.add_key(name=START_KEY, qpos=qpos, ctrl=ctrl)
    with _quiet_empty_prefix():
        return World.from_spec(spec, scene)


def new_robot_data(world: World) -> mujoco.MjData:
    """Data at keyframe `start`: objects as placed, the robot in and holding its start posture."""
    data = mujoco.MjData(world.model)
    mujoco.mj_resetDataKeyframe(world.model, data, world.model.key(START_KEY).id)
    mujoco.mj_forward(world.model, data)
    return data


def reachable_mask(
    scene: Scene,
    robot: RobotName,
    side: Side,
    points_m: np.ndarray,
    headings_rad: tuple[float, ...] = (0.0, -np.pi / 2, np.pi / 2, np.pi / 4, -np.pi / 4),
) -> np.ndarray:
    """Which TCP points, shape (N, 3), the `side` hand reaches fingers down, shape (N,) bool.

    A point counts as reachable when IK (arm joints only, torso at the posture) succeeds for
    any of `headings_rad`.
    """
    points = np.asarray(points_m, dtype=float).reshape(-1, 3)
    solver = arm_solver(robot, side, spec=ik_spec(scene, robot),
                        posture=start_posture(scene, robot), options=IkOptions(max_attempts=3))
    mask = np.zeros(len(points), dtype=bool)
    for i, point in enumerate(points):
        for heading in headings_rad:
            target = tcp_pose(point, fingers_down_rotation(robot, side, heading))
            if solver.solve({side: target}).success:
                mask[i] = True
                break
    return mask
