"""An independent model of the robots for the tests: Pinocchio, built from the fact table,
checks the MJCF builder (FK of the TCP and wrist frames, joint limits) and gives IK tests
their random in-limit configurations. Production code does not use it: the robot's own
limit distances come from the MuJoCo model (`robot.scene_world.arm_limit_distance_rad`).

Pinocchio model of the same kinematic tree as the MJCF: FK, Jacobians, joint-limit distances.

Built directly from the fact table (`robot.models.robot_data`) with the
`pinocchio.Model` API: one Pinocchio joint per movable data joint kept in the
MJCF (fingers are replaced by the simple gripper and are not part of it), one
frame per link, plus the frames `tcp_left`, `tcp_right`, `ft_left`, `ft_right`
placed exactly like the MuJoCo sites.
"""

from __future__ import annotations

import functools

import numpy as np
import pinocchio as pin

from perception.rotations import rpy_to_matrix
from robot.models.hands import HAND_GEOMETRY
from robot.models.mjcf_builder import (
    PROFILES,
    base_transform,
    hand_dropped_links,
    model_joint_names,
)
from robot.models.robot_data import (
    SIDES,
    JointData,
    RobotName,
    Side,
    load_robot_data,
    make_transform,
)

_AXES = {(1.0, 0.0, 0.0): "X", (0.0, 1.0, 0.0): "Y", (0.0, 0.0, 1.0): "Z"}


def _joint_model(joint: JointData):
    axis = tuple(float(a) for a in joint.axis)
    letter = _AXES.get(axis)
    if joint.type == "prismatic":
        return (
            getattr(pin, f"JointModelP{letter}")()
            if letter
            else pin.JointModelPrismaticUnaligned(np.asarray(axis))
        )
    return (
        getattr(pin, f"JointModelR{letter}")()
        if letter
        else pin.JointModelRevoluteUnaligned(np.asarray(axis))
    )


def _se3(transform: np.ndarray) -> pin.SE3:
    return pin.SE3(transform[:3, :3].copy(), transform[:3, 3].copy())


def build_pinocchio_model(name: RobotName) -> pin.Model:
    """Pinocchio model of `name`; joint order is `model_joint_names(data)`."""
    data = load_robot_data(name)
    dropped = hand_dropped_links(data)
    kept = set(model_joint_names(data))
    model = pin.Model()
    model.name = name
    # link -> (parent pinocchio joint id, placement of the link frame in that joint's frame)
    where: dict[str, tuple[int, np.ndarray]] = {data.root: (0, base_transform(name))}
    for joint in data.joints:
        if joint.child in dropped:
            continue
        parent_id, parent_placement = where[joint.parent]
        placement = parent_placement @ joint.origin
        if joint.name in kept:
            lower, upper = joint.limits if joint.limits is not None else (-np.inf, np.inf)
            joint_id = model.addJoint(
                parent_id,
                _joint_model(joint),
                _se3(placement),
                joint.name,
                np.array([joint.effort or 0.0]),
                np.array([joint.velocity or 0.0]),
                np.array([lower]),
                np.array([upper]),
            )
            where[joint.child] = (joint_id, np.eye(4))
        else:
            where[joint.child] = (parent_id, placement)
        joint_id, link_placement = where[joint.child]
        model.addFrame(pin.Frame(joint.child, joint_id, _se3(link_placement), pin.FrameType.BODY))
    profile = PROFILES[name]
    for side in SIDES:
        tcp = data.raw["tcp"][side]
        joint_id, placement = where[tcp["parent_link"]]
        tcp_local = make_transform(rpy_to_matrix(tcp["rpy"]), tcp["xyz"])
        model.addFrame(
            pin.Frame(f"tcp_{side}", joint_id, _se3(placement @ tcp_local), pin.FrameType.OP_FRAME)
        )
        link, offset = profile.ft_frame[side]
        joint_id, placement = where[link]
        model.addFrame(
            pin.Frame(
                f"ft_{side}",
                joint_id,
                _se3(placement @ make_transform(np.eye(3), offset)),
                pin.FrameType.OP_FRAME,
            )
        )
    assert HAND_GEOMETRY[name].palm_link.keys() == set(SIDES)
    return model


class RobotKinematics:
    """FK, frame Jacobians and joint-limit distances of one robot (Pinocchio).

    Configurations `q` are ordered as `joint_names` (shape (nq,)); every joint has one
    coordinate (continuous joints are plain revolute joints without limits).
    """

    def __init__(self, name: RobotName):
        self.name = name
        self.model = build_pinocchio_model(name)
        self.data = self.model.createData()
        self.joint_names: tuple[str, ...] = tuple(self.model.names[1:])
        self.lower = np.asarray(self.model.lowerPositionLimit, dtype=float)
        self.upper = np.asarray(self.model.upperPositionLimit, dtype=float)
        robot = load_robot_data(name)
        self.arm_joints: dict[Side, tuple[str, ...]] = {s: robot.arm_joints(s) for s in SIDES}

    @property
    def nq(self) -> int:
        return self.model.nq

    def index(self, joint_names: tuple[str, ...] | list[str]) -> np.ndarray:
        """Positions of `joint_names` in q."""
        return np.array([self.joint_names.index(n) for n in joint_names], dtype=int)

    def frame_id(self, frame: str) -> int:
        if not self.model.existFrame(frame):
            names = [f.name for f in self.model.frames]
            raise KeyError(f"frame {frame!r} not in {self.name}; available: {names}")
        return self.model.getFrameId(frame)

    def frame_pose(self, q: np.ndarray, frame: str) -> np.ndarray:
        """World 4x4 pose of `frame` at configuration q."""
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        return self.data.oMf[self.frame_id(frame)].homogeneous.copy()

    def tcp_pose(self, q: np.ndarray, side: Side) -> np.ndarray:
        return self.frame_pose(q, f"tcp_{side}")

    def frame_jacobian(self, q: np.ndarray, frame: str) -> np.ndarray:
        """(6, nq) Jacobian [linear; angular] of `frame`, world-aligned axes at the frame origin."""
        return pin.computeFrameJacobian(
            self.model,
            self.data,
            np.asarray(q, dtype=float),
            self.frame_id(frame),
            pin.LOCAL_WORLD_ALIGNED,
        )

    def distance_to_limits(self, q: np.ndarray) -> np.ndarray:
        """(nq,) distance of each coordinate to its nearer limit (inf if unlimited, < 0 outside)."""
        q = np.asarray(q, dtype=float)
        return np.minimum(q - self.lower, self.upper - q)

    def within_limits(self, q: np.ndarray) -> bool:
        return bool(np.all(self.distance_to_limits(q) >= 0.0))

    def neutral(self) -> np.ndarray:
        return np.zeros(self.nq)

    def random_configuration(
        self,
        rng: np.random.Generator,
        joints: tuple[str, ...] | None = None,
        base: np.ndarray | None = None,
    ) -> np.ndarray:
        """Uniform in-limit values for `joints` (default all, continuous in +-pi); rest = base."""
        q = self.neutral() if base is None else np.array(base, dtype=float)
        idx = self.index(joints) if joints is not None else np.arange(self.nq)
        lower = np.where(np.isfinite(self.lower[idx]), self.lower[idx], -np.pi)
        upper = np.where(np.isfinite(self.upper[idx]), self.upper[idx], np.pi)
        q[idx] = rng.uniform(lower, upper)
        return q

    def qpos_indices(self, mj_model) -> np.ndarray:
        """MuJoCo qpos address of each Pinocchio coordinate."""
        return np.array([mj_model.jnt_qposadr[mj_model.joint(n).id] for n in self.joint_names])


@functools.cache
def robot_kinematics(name: RobotName) -> RobotKinematics:
    """Shared instance per robot (not thread safe: it owns one pinocchio.Data)."""
    return RobotKinematics(name)
