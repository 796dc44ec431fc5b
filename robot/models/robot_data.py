"""Typed view of the robot fact tables (`data/armar6.json`, `data/armar3.json`).

The JSON files are verbatim copies of `shared/robots/*.json`; this module reads
them once into frozen dataclasses and provides the small rigid-transform helpers
the model builders share. Frames follow the URDF convention of the data:
``child = parent · T(xyz) · R(rpy) · motion(axis, q)`` with R = Rz·Ry·Rx.
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from perception.errors import InputError
from perception.rotations import axis_angle_matrix, rpy_to_matrix

RobotName = Literal["armar6", "armar3"]
ROBOT_NAMES: tuple[RobotName, ...] = ("armar6", "armar3")
DATA_DIR = Path(__file__).resolve().parent / "data"
Side = Literal["left", "right"]
SIDES: tuple[Side, ...] = ("left", "right")


@dataclass(frozen=True)
class LinkData:
    """One link: mass [kg], CoM [m] in the link frame and 3x3 inertia [kg m^2] about the CoM."""

    name: str
    mass_kg: float | None
    com_m: np.ndarray | None
    inertia_kgm2: np.ndarray | None


@dataclass(frozen=True)
class JointData:
    """One joint of the tree (URDF convention); `limits` is (lower, upper) or None."""

    name: str
    type: Literal["fixed", "revolute", "continuous", "prismatic"]
    parent: str
    child: str
    origin_xyz_m: np.ndarray
    origin_rpy_rad: np.ndarray
    axis: np.ndarray | None
    limits: tuple[float, float] | None
    velocity: float | None
    effort: float | None
    damping: float | None

    @property
    def movable(self) -> bool:
        return self.type != "fixed"

    @property
    def origin(self) -> np.ndarray:
        """Fixed 4x4 transform parent -> joint frame."""
        return make_transform(rpy_to_matrix(self.origin_rpy_rad), self.origin_xyz_m)


@dataclass(frozen=True)
class RobotData:
    """The fact table of one robot, parsed; `raw` keeps the full JSON for rarely used keys."""

    name: RobotName
    root: str
    links: dict[str, LinkData]
    joints: tuple[JointData, ...]
    chains: dict[str, tuple[str, ...]]
    raw: dict

    def joint(self, name: str) -> JointData:
        for joint in self.joints:
            if joint.name == name:
                return joint
        raise KeyError(
            f"joint {name!r} not in {self.name}; available: {[j.name for j in self.joints]}"
        )

    def child_joints(self, link: str) -> list[JointData]:
        return [j for j in self.joints if j.parent == link]

    def parent_joint(self, link: str) -> JointData | None:
        for joint in self.joints:
            if joint.child == link:
                return joint
        return None

    def subtree_links(self, link: str) -> list[str]:
        """`link` and every link below it."""
        out = [link]
        for joint in self.child_joints(link):
            out.extend(self.subtree_links(joint.child))
        return out

    def arm_joints(self, side: Side) -> tuple[str, ...]:
        return self.chains[f"{side}_arm"]

    def hand_joints(self, side: Side) -> tuple[str, ...]:
        return self.chains[f"{side}_hand"]


def _array(value) -> np.ndarray | None:
    if value is None:
        return None
    arr = np.asarray(value, dtype=float)
    arr.setflags(write=False)
    return arr


def _inertia_matrix(link: dict) -> np.ndarray | None:
    if link.get("inertia") is not None:
        ixx, ixy, ixz, iyy, iyz, izz = link["inertia"]
        return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float)
    if link.get("inertia_diag") is not None:
        return np.diag(np.asarray(link["inertia_diag"], dtype=float))
    return None


@functools.cache
def load_robot_data(name: str) -> RobotData:
    """Parse `data/<name>.json`; raises InputError for unknown robot names."""
    if name not in ROBOT_NAMES:
        raise InputError(f"unknown robot {name!r}; expected one of {list(ROBOT_NAMES)}")
    raw = json.loads((DATA_DIR / f"{name}.json").read_text())
    links = {
        link["name"]: LinkData(
            name=link["name"],
            mass_kg=link.get("mass"),
            com_m=_array(link.get("com")),
            inertia_kgm2=_inertia_matrix(link),
        )
        for link in raw["links"]
    }
    joints = tuple(
        JointData(
            name=j["name"],
            type=j["type"],
            parent=j["parent"],
            child=j["child"],
            origin_xyz_m=_array(j["origin_xyz"]),
            origin_rpy_rad=_array(j["origin_rpy"]),
            axis=_array(j.get("axis")),
            limits=tuple(j["limits"]) if j.get("limits") is not None else None,
            velocity=j.get("velocity"),
            effort=j.get("effort"),
            damping=j.get("damping"),
        )
        for j in raw["joints"]
    )
    chains = {key: tuple(value) for key, value in raw["chains"].items()}
    return RobotData(
        name=name, root=raw["root"], links=links, joints=joints, chains=chains, raw=raw
    )


# --- small rigid-transform helpers (4x4 homogeneous matrices, quaternions [w, x, y, z]) ---


def make_transform(rotation: np.ndarray, translation_m: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = rotation
    out[:3, 3] = translation_m
    return out


def joint_motion(joint: JointData, q: float) -> np.ndarray:
    """4x4 motion of `joint` at position `q` (identity for fixed joints)."""
    if joint.type in ("revolute", "continuous"):
        return make_transform(axis_angle_matrix(joint.axis, q), np.zeros(3))
    if joint.type == "prismatic":
        return make_transform(np.eye(3), np.asarray(joint.axis) * q)
    return np.eye(4)


def link_poses(
    data: RobotData, base: np.ndarray, q: dict[str, float] | None = None
) -> dict[str, np.ndarray]:
    """World 4x4 pose of every link for joint values `q` (missing joints at 0), root at `base`."""
    q = q or {}
    poses = {data.root: base}
    for joint in data.joints:  # the tables list each parent before its children
        poses[joint.child] = (
            poses[joint.parent] @ joint.origin @ joint_motion(joint, q.get(joint.name, 0.0))
        )
    return poses
