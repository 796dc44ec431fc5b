"""Build MuJoCo models of ARMAR-6 and ARMAR-III from the fact tables with `mujoco.MjSpec`.

One body per data link (finger links replaced by `robot.models.hands`), joints
named as in the data, capsules between consecutive joint origins, explicit
inertials (repaired where the data is invalid, see README.md), gravity
compensation, position actuators named after the joints, TCP / wrist F/T sites
and force/torque sensors, and a `head_depth` camera.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from perception.rotations import matrix_to_quat, rpy_to_matrix
from robot.models import hands
from robot.models.robot_data import (
    SIDES,
    RobotData,
    RobotName,
    link_poses,
    load_robot_data,
    make_transform,
)

TIMESTEP_S = 0.002
ACTUATOR_BANDWIDTH_RAD_S = 25.0  # kp = joint inertia at qpos0 * bandwidth^2
DAMPING_RATIO = 1.0
MOVING_MASSLESS_MASS_KG = 0.05
DEFAULT_EFFORT = 100.0  # [N m] or [N], where the data gives no effort
NEGLIGIBLE_MASS_KG = 1e-3
DEPTH_FOVY_DEG = 45.0
DEPTH_RESOLUTION = (640, 480)
# contype / conaffinity bits: bit 0 world, 1 robot core (torso, head, base), 2 left forearm and
# hand, 3 right forearm and hand. Upper arms collide with the world only.
COLLISION_BITS = {
    "collision": (0, 1),
    "collision_core": (2, 1 | 4 | 8),
    "collision_left": (4, 1 | 2 | 8),
    "collision_right": (8, 1 | 2 | 4),
}


@dataclass(frozen=True)
class Shape:
    """An extra primitive geom on a link: type 'box' (half sizes) / 'sphere' (radius) [m]."""

    link: str
    kind: str
    size_m: tuple[float, ...]
    pos_m: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class RobotProfile:
    """Modelling choices per robot that the fact table does not hold."""

    base_yaw_rad: float  # rotates the data root so the robot faces world +x
    limb_radius_m: float
    no_capsule_links: frozenset[str]
    shapes: tuple[Shape, ...]
    elbow_joint: dict[str, str]  # side -> first joint of the forearm (collision class split)
    ft_frame: dict[str, tuple[str, tuple[float, float, float]]]  # side -> (link, offset [m])
    camera_body: str  # link that carries `head_depth`
    camera_position_links: tuple[str, ...]  # camera at the mean of these links' origins
    home: dict[str, float] = field(default_factory=dict)


PROFILES: dict[str, RobotProfile] = {
    "armar6": RobotProfile(
        base_yaw_rad=0.0,
        limb_radius_m=0.05,
        no_capsule_links=frozenset({"platform"}),
        shapes=(
            Shape("platform", "box", (0.3, 0.3, 0.2), (0.0, 0.0, 0.2)),
            Shape("torso", "box", (0.15, 0.12, 0.25), (0.0, 0.0, -0.1)),
            Shape("upper_neck", "sphere", (0.12,), (0.0, 0.19, 0.05)),
        ),
        elbow_joint={"left": "arm_t56_joint_r0", "right": "arm_t56_joint_r1"},
        ft_frame={
            "left": ("arm_t8_r0", (0.0, 0.0, 0.14)),
            "right": ("arm_t8_r1", (0.0, 0.0, 0.14)),
        },
        camera_body="upper_neck",
        camera_position_links=("DepthCamera",),
    ),
    "armar3": RobotProfile(
        base_yaw_rad=-math.pi / 2,
        limb_radius_m=0.045,
        no_capsule_links=frozenset({"Platform", "Hip Yaw"}),
        shapes=(
            Shape("Platform", "box", (0.3, 0.3, 0.37), (0.0, 0.05, 0.37)),
            Shape("Hip Yaw", "box", (0.14, 0.11, 0.2), (0.0, -0.04, 0.3)),
            Shape("Head Center", "sphere", (0.09,)),
        ),
        elbow_joint={"left": "Elbow L", "right": "Elbow R"},
        ft_frame={"left": ("Wrist 2 L", (0.0, 0.0, 0.0)), "right": ("Wrist 2 R", (0.0, 0.0, 0.0))},
        camera_body="Cameras",
        camera_position_links=("EyeLeftCamera", "EyeRightCamera"),
    ),
}


def base_transform(name: RobotName) -> np.ndarray:
    """World pose of the data root link."""
    return make_transform(rpy_to_matrix([0.0, 0.0, PROFILES[name].base_yaw_rad]), np.zeros(3))


def repair_inertia(inertia: np.ndarray) -> np.ndarray:
    """Nearest physically valid inertia: eigenvalues >= 1e-6 and within the triangle inequality."""
    values, vectors = np.linalg.eigh(0.5 * (inertia + inertia.T))
    values = np.maximum(values, max(1e-6, 0.01 * values.max()))
    for _ in range(3):  # raise the two smaller moments until the largest <= their sum
        order = np.argsort(values)
        deficit = values[order[2]] - values[order[0]] - values[order[1]]
        if deficit <= 0:
            break
        values[order[:2]] += 0.5 * deficit * 1.001
    return vectors @ np.diag(values) @ vectors.T


def is_valid_inertia(inertia: np.ndarray) -> bool:
    values = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
    return bool(values.min() > 0 and values.max() <= values.sum() - values.max() + 1e-12)


def hand_dropped_links(data: RobotData) -> set[str]:
    """Finger links (and everything below a hand-chain joint), replaced by the simple hands."""
    dropped: set[str] = set()
    for side in SIDES:
        for joint_name in data.hand_joints(side):
            dropped.update(data.subtree_links(data.joint(joint_name).child))
    return dropped


def model_joint_names(data: RobotData) -> tuple[str, ...]:
    """Movable data joints kept in the model (tree order); gripper joints are not included."""
    dropped = hand_dropped_links(data)
    return tuple(j.name for j in data.joints if j.movable and j.child not in dropped)


def _add_defaults(spec: mujoco.MjSpec) -> None:
    visual = spec.add_default("visual", spec.default)
    visual.geom.group, visual.geom.contype, visual.geom.conaffinity = 2, 0, 0
    visual.geom.rgba = [0.75, 0.77, 0.8, 1.0]
    collision = spec.add_default("collision", spec.default)
    collision.geom.group = 3
    collision.geom.contype, collision.geom.conaffinity = COLLISION_BITS["collision"]
    for name in ("collision_core", "collision_left", "collision_right"):
        sub = spec.add_default(name, collision)
        sub.geom.contype, sub.geom.conaffinity = COLLISION_BITS[name]


def _collision_class(data: RobotData, profile: RobotProfile) -> dict[str, str]:
    """Collision default class of every link."""
    classes = {link: "collision_core" for link in data.links}
    for side in SIDES:
        for link in data.subtree_links(data.joint(data.arm_joints(side)[0]).child):
            classes[link] = "collision"
        for link in data.subtree_links(data.joint(profile.elbow_joint[side]).child):
            classes[link] = f"collision_{side}"
    return classes


def _add_geom_pair(spec, body, collision_class: str, **kwargs) -> None:
    body.add_geom(default=spec.find_default("visual"), **kwargs)
    body.add_geom(default=spec.find_default(collision_class), **kwargs)


def _set_inertial(body: mujoco.MjsBody, data: RobotData, link: str, moving: bool) -> None:
    info = data.links[link]
    mass = info.mass_kg or 0.0
    inertia = info.inertia_kgm2
    if mass <= NEGLIGIBLE_MASS_KG or inertia is None or not np.any(inertia):
        if not moving:
            return  # a massless frame
        mass = MOVING_MASSLESS_MASS_KG
        inertia = np.eye(3) * 0.4 * mass * 0.03**2
    if not is_valid_inertia(inertia):
        inertia = repair_inertia(inertia)
    body.mass = mass
    body.ipos = info.com_m if info.com_m is not None else np.zeros(3)
    body.fullinertia = [
        inertia[0, 0],
        inertia[1, 1],
        inertia[2, 2],
        inertia[0, 1],
        inertia[0, 2],
        inertia[1, 2],
    ]
    body.explicitinertial = True


def _add_joint(body: mujoco.MjsBody, joint, is_arm: bool) -> None:
    prismatic = joint.type == "prismatic"
    mj_joint = body.add_joint(
        name=joint.name,
        type=mujoco.mjtJoint.mjJNT_SLIDE if prismatic else mujoco.mjtJoint.mjJNT_HINGE,
        axis=joint.axis,
        damping=joint.damping if joint.damping is not None else (10.0 if prismatic else 0.5),
        armature=1.0 if prismatic else (0.1 if is_arm else 0.02),
    )
    if joint.limits is not None:
        mj_joint.range = joint.limits
        mj_joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
    else:
        mj_joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE


def _add_tree(
    spec: mujoco.MjSpec, data: RobotData, profile: RobotProfile
) -> dict[str, mujoco.MjsBody]:
    dropped = hand_dropped_links(data)
    classes = _collision_class(data, profile)
    arm_joints = {n for side in SIDES for n in data.arm_joints(side)}
    palm_links = {hands.HAND_GEOMETRY[data.name].palm_link[s] for s in SIDES}
    keeps_limb = {  # links whose subtree holds an arm joint or a hand
        link
        for link in data.links
        if any(
            sub in palm_links
            or (data.parent_joint(sub) and data.parent_joint(sub).name in arm_joints)
            for sub in data.subtree_links(link)
        )
    }
    bodies: dict[str, mujoco.MjsBody] = {}
    if data.root == "world":
        bodies[data.root] = spec.worldbody
    else:
        bodies[data.root] = spec.worldbody.add_body(
            name=data.root, quat=matrix_to_quat(base_transform(data.name)[:3, :3])
        )
    for joint in data.joints:
        if joint.child in dropped:
            continue
        parent = bodies[joint.parent]
        info = data.links[joint.child]
        is_frame = (
            not data.child_joints(joint.child)
            and not joint.movable
            and (info.mass_kg or 0.0) <= NEGLIGIBLE_MASS_KG
        )
        quat = matrix_to_quat(rpy_to_matrix(joint.origin_rpy_rad))
        if is_frame:  # massless leaf frames (cameras, tool frames) become sites
            parent.add_site(name=joint.child, pos=joint.origin_xyz_m, quat=quat, group=4)
            continue
        body = parent.add_body(name=joint.child, pos=joint.origin_xyz_m, quat=quat)
        body.gravcomp = 1.0
        bodies[joint.child] = body
        if joint.movable:
            _add_joint(body, joint, joint.name in arm_joints)
        _set_inertial(body, data, joint.child, joint.movable)
        offset = np.asarray(joint.origin_xyz_m)
        if (
            joint.child in keeps_limb
            and joint.parent not in profile.no_capsule_links
            and np.linalg.norm(offset) > 0.03
            and parent is not spec.worldbody
        ):
            _add_geom_pair(
                spec,
                parent,
                classes[joint.parent],
                type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                fromto=np.r_[0.0, 0.0, 0.0, offset],
                size=[profile.limb_radius_m, 0, 0],
            )
    for shape in profile.shapes:
        kind = mujoco.mjtGeom.mjGEOM_BOX if shape.kind == "box" else mujoco.mjtGeom.mjGEOM_SPHERE
        _add_geom_pair(
            spec,
            bodies[shape.link],
            classes[shape.link],
            type=kind,
            size=list(shape.size_m) + [0.0] * (3 - len(shape.size_m)),
            pos=shape.pos_m,
        )
    return bodies


def _relative_pose(poses: dict[str, np.ndarray], body: str, world: np.ndarray):
    rel = np.linalg.inv(poses[body]) @ world
    return rel[:3, 3], matrix_to_quat(rel[:3, :3])


def _add_sensors_and_camera(spec, bodies, data: RobotData, profile: RobotProfile) -> None:
    poses = link_poses(data, base_transform(data.name))
    geometry = hands.HAND_GEOMETRY[data.name]
    for side in SIDES:
        palm = geometry.palm_link[side]
        tcp = data.raw["tcp"][side]
        tcp_pose = poses[tcp["parent_link"]] @ make_transform(rpy_to_matrix(tcp["rpy"]), tcp["xyz"])
        pos, quat = _relative_pose(poses, palm, tcp_pose)
        bodies[palm].add_site(
            name=f"tcp_{side}",
            pos=pos,
            quat=quat,
            size=[0.01, 0, 0],
            rgba=[1, 0.2, 0.2, 1],
            group=4,
        )
        link, offset = profile.ft_frame[side]
        pos, quat = _relative_pose(poses, palm, poses[link] @ make_transform(np.eye(3), offset))
        bodies[palm].add_site(name=f"ft_{side}", pos=pos, quat=quat, size=[0.01, 0, 0], group=4)
        for kind in ("force", "torque"):
            spec.add_sensor(
                name=f"ft_{side}_{kind}",
                type=mujoco.mjtSensor.mjSENS_FORCE
                if kind == "force"
                else mujoco.mjtSensor.mjSENS_TORQUE,
                objtype=mujoco.mjtObj.mjOBJ_SITE,
                objname=f"ft_{side}",
            )
        hands.add_hand(spec, bodies[palm], data.name, side)
    # MuJoCo cameras look along -z with +y up: at zero configuration look along world +x.
    position = np.mean([poses[link][:3, 3] for link in profile.camera_position_links], axis=0)
    camera_in_world = make_transform(np.array([[0, 0, -1], [-1, 0, 0], [0, 1, 0]], float), position)
    pos, quat = _relative_pose(poses, profile.camera_body, camera_in_world)
    bodies[profile.camera_body].add_camera(
        name="head_depth", pos=pos, quat=quat, fovy=DEPTH_FOVY_DEG, resolution=DEPTH_RESOLUTION
    )


def _add_actuators(spec: mujoco.MjSpec, data: RobotData) -> None:
    names = model_joint_names(data)
    for name in names:
        joint = data.joint(name)
        effort = joint.effort or DEFAULT_EFFORT
        actuator = spec.add_actuator(
            name=name,
            target=name,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            forcerange=[-effort, effort],
            forcelimited=mujoco.mjtLimited.mjLIMITED_TRUE,
        )
        if joint.limits is not None:
            actuator.ctrlrange = joint.limits
            actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        else:
            actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        actuator.set_to_position(kp=1.0, dampratio=1.0)
    # kp from the reflected inertia at qpos0, so every joint tracks with the same bandwidth.
    model = spec.compile()
    for name in names:
        dof = model.jnt_dofadr[model.joint(name).id]
        inertia = float(model.dof_M0[dof])  # joint-space inertia incl. armature at qpos0
        kp = inertia * ACTUATOR_BANDWIDTH_RAD_S**2
        actuator = spec.actuator(name)
        actuator.set_to_position(kp=kp, kv=2.0 * DAMPING_RATIO * math.sqrt(kp * inertia))
        if data.joint(name).effort is None:  # no data: enough for a 0.3 rad tracking error
            effort = max(DEFAULT_EFFORT, 0.3 * kp)
            actuator.forcerange = [-effort, effort]


def build_robot_spec(name: RobotName) -> mujoco.MjSpec:
    """MjSpec of `name` ('armar6' | 'armar3') standing at the world origin, facing +x."""
    data = load_robot_data(name)  # raises InputError for unknown names
    profile = PROFILES[name]
    spec = mujoco.MjSpec()
    spec.modelname = name
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.autolimits = True
    spec.compiler.degree = False
    spec.option.timestep = TIMESTEP_S
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    _add_defaults(spec)
    bodies = _add_tree(spec, data, profile)
    _add_sensors_and_camera(spec, bodies, data, profile)
    _add_actuators(spec, data)
    spec.add_key(name="zero", qpos=np.zeros(spec.compile().nq))
    return spec


def robot_xml(name: RobotName) -> str:
    """Standalone MJCF text of the robot."""
    return build_robot_spec(name).to_xml()


def export_robot_xml(name: RobotName, path: str | Path) -> Path:
    """Write the standalone MJCF to `path`; returns the path."""
    path = Path(path)
    path.write_text(robot_xml(name))
    return path
