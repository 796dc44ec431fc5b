"""Simplified hands: a palm box and a two-finger parallel gripper per hand.

The fact tables list 14 (ARMAR-6) or 11 (ARMAR-III) finger joints per hand. The
models replace them by one palm box (for pushing and securing) and two box
fingers on slide joints that close symmetrically about the TCP; one position
actuator per hand (`gripper_left`, `gripper_right`, control = closing travel of
each finger [m]) drives them, an equality constraint mirrors the second finger.
All numbers below are in the palm link frame of the left hand; the right hand
mirrors them through `mirror_axis` (see robot/models/README.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from robot.models.robot_data import Side

FINGER_MASS_KG = 0.05
FINGER_ARMATURE_KG = 0.01
GRIPPER_KP_N_PER_M = 500.0
GRIPPER_FORCE_LIMIT_N = 40.0
FINGER_FRICTION = (1.2, 0.02, 0.001)


@dataclass(frozen=True)
class HandGeometry:
    """Palm and finger layout of one robot's left hand, in its palm link frame [m]."""

    palm_link: dict[str, str]  # side -> data link that carries the hand
    palm_center_m: tuple[float, float, float]
    palm_half_size_m: tuple[float, float, float]
    palm_mass_kg: float | None  # None: keep the data's masses of the hand links
    grasp_center_m: tuple[float, float, float]  # the data's TCP, where the fingers meet
    closing_axis: tuple[float, float, float]  # unit axis the fingers slide along
    finger_half_size_m: tuple[float, float, float]
    finger_offset_m: tuple[float, float, float]  # finger box centre minus grasp centre
    open_half_gap_m: float  # grasp centre to a finger's inner face, fully open
    stroke_m: float  # closing travel of each finger
    mirror_axis: int  # palm-frame axis negated for the right hand

    def mirrored(self, side: Side, vector: tuple[float, float, float]) -> np.ndarray:
        out = np.array(vector, dtype=float)
        if side == "right":
            out[self.mirror_axis] *= -1.0
        return out

    @property
    def grasp_width_range_m(self) -> tuple[float, float]:
        """(closed, open) distance between the finger faces."""
        return (2 * (self.open_half_gap_m - self.stroke_m), 2 * self.open_half_gap_m)


HAND_GEOMETRY: dict[str, HandGeometry] = {
    # ARMAR-6 palm frame: x distal (towards the knuckles), -y palm normal, z across the
    # fingers (index +z on the left hand). The TCP lies 7 cm in front of the palm.
    "armar6": HandGeometry(
        palm_link={"left": "Hand L Palm", "right": "Hand R Palm"},
        palm_center_m=(0.085, 0.0, -0.005),
        palm_half_size_m=(0.085, 0.02, 0.05),
        palm_mass_kg=0.985765,  # the source's commented-out rigid hand
        grasp_center_m=(0.15, -0.07, 0.01),
        closing_axis=(0.0, 0.0, 1.0),
        finger_half_size_m=(0.02, 0.055, 0.006),
        finger_offset_m=(0.0, -0.005, 0.0),
        open_half_gap_m=0.06,
        stroke_m=0.05,
        mirror_axis=2,
    ),
    # ARMAR-III hand base frame: z distal (towards the TCP, 13 cm out), -x palm normal,
    # y across the palm. The fingers reach past the palm and close along y, across the
    # palm's width: the wrist flexes about y, so with the hand pitched down towards a table
    # (the only way ARMAR-III's wrist reaches one, see robot/scene_world.py) the fingers
    # still close horizontally.
    "armar3": HandGeometry(
        palm_link={"left": "Hand L Base", "right": "Hand R Base"},
        palm_center_m=(0.0, 0.0, 0.075),
        palm_half_size_m=(0.02, 0.045, 0.04),
        palm_mass_kg=None,
        grasp_center_m=(0.0, 0.0, 0.13),
        closing_axis=(0.0, 1.0, 0.0),
        finger_half_size_m=(0.02, 0.006, 0.045),
        finger_offset_m=(0.0, 0.0, 0.03),
        open_half_gap_m=0.06,
        stroke_m=0.05,
        mirror_axis=1,
    ),
}


def gripper_joint_names(side: Side) -> tuple[str, str]:
    return (f"gripper_{side}_a", f"gripper_{side}_b")


def box_inertia_diag(mass_kg: float, half_size_m: np.ndarray) -> np.ndarray:
    x, y, z = 2.0 * np.asarray(half_size_m)
    return mass_kg / 12.0 * np.array([y * y + z * z, x * x + z * z, x * x + y * y])


def add_hand(spec: mujoco.MjSpec, palm: mujoco.MjsBody, robot: str, side: Side) -> None:
    """Add palm box, two fingers, their coupling and the gripper actuator to `palm`."""
    geo = HAND_GEOMETRY[robot]
    palm_center = geo.mirrored(side, geo.palm_center_m)
    palm_half = np.array(geo.palm_half_size_m)
    if geo.palm_mass_kg is not None:
        palm.mass = geo.palm_mass_kg
        palm.ipos = palm_center
        palm.inertia = box_inertia_diag(geo.palm_mass_kg, palm_half)
        palm.explicitinertial = True
    for cls in ("visual", "collision"):
        palm.add_geom(
            name=f"palm_{side}" if cls == "collision" else None,
            default=spec.find_default(cls if cls == "visual" else f"collision_{side}"),
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=palm_half,
            pos=palm_center,
        )
    grasp = geo.mirrored(side, geo.grasp_center_m)
    closing = np.array(geo.closing_axis)
    finger_half = np.array(geo.finger_half_size_m)
    offset = geo.mirrored(side, geo.finger_offset_m)
    names = gripper_joint_names(side)
    for sign, joint_name in zip((1.0, -1.0), names, strict=True):
        finger = palm.add_body(
            name=f"finger_{side}_{joint_name[-1]}",
            pos=grasp + sign * (geo.open_half_gap_m + finger_half @ np.abs(closing)) * closing,
        )
        finger.mass = FINGER_MASS_KG
        finger.ipos = offset
        finger.inertia = box_inertia_diag(FINGER_MASS_KG, finger_half)
        finger.explicitinertial = True
        finger.gravcomp = 1.0
        finger.add_joint(
            name=joint_name,
            type=mujoco.mjtJoint.mjJNT_SLIDE,
            axis=-sign * closing,
            range=[0.0, geo.stroke_m],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
            armature=FINGER_ARMATURE_KG,
            damping=2.0,
        )
        for cls in ("visual", "collision"):
            geom = finger.add_geom(
                name=finger.name if cls == "collision" else None,
                default=spec.find_default(cls if cls == "visual" else f"collision_{side}"),
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=finger_half,
                pos=offset,
            )
            if cls == "collision":
                geom.friction = FINGER_FRICTION
                geom.priority = 1
    mirror = spec.add_equality(
        name=f"gripper_{side}_mirror", type=mujoco.mjtEq.mjEQ_JOINT, name1=names[1], name2=names[0]
    )
    polycoef = np.zeros(len(mirror.data))
    polycoef[1] = 1.0  # q_b = q_a
    mirror.data = polycoef
    actuator = spec.add_actuator(
        name=f"gripper_{side}",
        target=names[0],
        trntype=mujoco.mjtTrn.mjTRN_JOINT,
        ctrlrange=[0.0, geo.stroke_m],
        ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
        forcerange=[-GRIPPER_FORCE_LIMIT_N, GRIPPER_FORCE_LIMIT_N],
        forcelimited=mujoco.mjtLimited.mjLIMITED_TRUE,
    )
    actuator.set_to_position(kp=GRIPPER_KP_N_PER_M, dampratio=1.0)


def finger_box_corners_m(robot: str, side: Side, closing_m: float) -> np.ndarray:
    """Corners of both finger collision boxes in the palm link frame, shape (16, 3) [m].

    `closing_m` is each finger's closing travel (0 = open, `stroke_m` = closed).
    """
    geo = HAND_GEOMETRY[robot]
    grasp = geo.mirrored(side, geo.grasp_center_m)
    offset = geo.mirrored(side, geo.finger_offset_m)
    closing = np.array(geo.closing_axis)
    half = np.array(geo.finger_half_size_m)
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    corners = []
    for sign in (1.0, -1.0):
        centre = grasp + sign * (geo.open_half_gap_m - closing_m + half @ np.abs(closing)) * closing
        corners.append(centre + offset + signs * half)
    return np.vstack(corners)


def palm_box_corners_m(robot: str, side: Side) -> np.ndarray:
    """Corners of the palm collision box in the palm link frame, shape (8, 3) [m]."""
    geo = HAND_GEOMETRY[robot]
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    return geo.mirrored(side, geo.palm_center_m) + signs * np.array(geo.palm_half_size_m)
