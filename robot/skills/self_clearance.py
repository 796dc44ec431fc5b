"""Whether an arm's motion keeps off the rest of the robot's own body.

IK keeps a hand off the table and within its joint limits, but knows nothing of the torso,
the platform, the head or the other arm. MuJoCo collides them (`COLLISION_BITS` in
`robot.models.mjcf_builder`: the forearm and hand of each arm with the body and with the
other's), so a plan that drives a hand into the hip stalls there. A plan is checked over
the configurations it passes through, before it is chosen.

    clearance = SelfClearance(model, handles, plan.arm)
    clearance.first_contact(data, poses)   # None, or (arm body, robot body) names
"""

from __future__ import annotations

from collections.abc import Iterable

import mujoco
import numpy as np

from robot.models.hands import gripper_joint_names
from robot.models.robot_data import Side, load_robot_data
from robot.scene_world import RobotHandles
from robot.skills.motion import robot_geom_ids
from robot.skills.push import PUSH
from robot.world import World

__all__ = ["SWEEP_CHECK_STEPS", "SelfClearance", "arm_geoms", "motion_poses", "self_contact"]

SWEEP_CHECK_STEPS = 40
"""Configurations checked along a plan's joint-space moves from the posture and back."""


def arm_geoms(model: mujoco.MjModel, handles: RobotHandles, arm: Side) -> np.ndarray:
    """The collision geoms of `arm`: on the bodies below its first joint (not the torso,
    which carries the other arm too)."""
    first = load_robot_data(handles.name).arm_joints(arm)[0]
    root = int(model.jnt_bodyid[model.joint(first).id])

    def below_root(body: int) -> bool:
        while body > 0:
            if body == root:
                return True
            body = int(model.body_parentid[body])
        return False

    return np.array([g for g in range(model.ngeom) if below_root(int(model.geom_bodyid[g]))
                     and _collides_at_all(model, g)], dtype=int)


def _collides_at_all(model: mujoco.MjModel, geom: int) -> bool:
    return bool(model.geom_contype[geom] or model.geom_conaffinity[geom])


def _may_touch(model: mujoco.MjModel, g1: int, g2: int) -> bool:
    """Whether MuJoCo's collision filter lets the two geoms touch: their contact bits match,
    and (unless the model disables the parent filter) their weld bodies are neither the same
    nor parent and child, where neither is the world. Explicit `<pair>`/`<exclude>`
    elements are not modelled: the robot models have none."""
    if not (model.geom_contype[g1] & model.geom_conaffinity[g2]
            or model.geom_contype[g2] & model.geom_conaffinity[g1]):
        return False
    w1 = int(model.body_weldid[model.geom_bodyid[g1]])
    w2 = int(model.body_weldid[model.geom_bodyid[g2]])
    if w1 == w2:
        return False
    if model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_FILTERPARENT or not (w1 and w2):
        return True
    p1 = int(model.body_weldid[model.body_parentid[w1]])
    p2 = int(model.body_weldid[model.body_parentid[w2]])
    return p1 != w2 and p2 != w1


class SelfClearance:
    """Contacts between the geoms of one arm and the robot's other geoms (torso, platform,
    head, the other arm)."""

    def __init__(self, model: mujoco.MjModel, handles: RobotHandles, arm: Side,
                 gripper_closing_m: float | None = None) -> None:
        """`gripper_closing_m`: the closing travel `arm`'s fingers are checked at (the push
        closes them before it moves: open, they reach further), within their joint range;
        None: as the data has them."""
        self.model = model
        self.fingers: dict[int, float] = {}
        if gripper_closing_m is not None:
            for name in gripper_joint_names(arm):
                joint = model.joint(name)
                low, high = model.jnt_range[joint.id]
                self.fingers[int(joint.qposadr[0])] = float(np.clip(gripper_closing_m, low, high))
        moving = arm_geoms(model, handles, arm)
        rest = sorted(robot_geom_ids(model, handles) - set(moving.tolist()))
        self.pairs = [(int(g1), g2) for g1 in moving for g2 in rest
                      if _may_touch(model, int(g1), g2)]
        self._scratch = mujoco.MjData(model)
        self._addresses: dict[str, int] = {}
        """Joint name -> qpos address, resolved at first use (every pose names the same)."""

    def first_contact(self, data: mujoco.MjData, poses: Iterable[dict[str, float]]
                      ) -> tuple[str, str] | None:
        """The first (arm geom, other robot geom) pair in contact at any of `poses` (joint
        name -> value; every other joint as in `data`), by body names; None when the arm
        keeps off the rest of the robot throughout."""
        model, scratch = self.model, self._scratch
        scratch.qpos[:] = data.qpos
        for address, travel in self.fingers.items():
            scratch.qpos[address] = travel
        for pose in poses:
            for name, value in pose.items():
                scratch.qpos[self._address(name)] = value
            mujoco.mj_kinematics(model, scratch)
            for g1, g2 in self.pairs:
                if mujoco.mj_geomDistance(model, scratch, g1, g2, 0.01, None) < 0.0:
                    return (model.body(model.geom_bodyid[g1]).name,
                            model.body(model.geom_bodyid[g2]).name)
        return None

    def _address(self, joint: str) -> int:
        if joint not in self._addresses:
            self._addresses[joint] = int(self.model.joint(joint).qposadr[0])
        return self._addresses[joint]


def motion_poses(data: mujoco.MjData, handles: RobotHandles, plan, back: bool = True
                 ) -> list[dict[str, float]]:
    """The configurations an arm plan (`joint_names`, `joint_waypoints`) passes through:
    along the joint-space moves from the posture in `data` to its first waypoint and (with
    `back`) from its last back (`SWEEP_CHECK_STEPS` each), and every waypoint."""
    q_now = handles.q_of(data, plan.joint_names)
    names = plan.joint_names
    moves = ((q_now, plan.joint_waypoints[0]),) + \
        (((plan.joint_waypoints[-1], q_now),) if back else ())
    poses = [dict(zip(names, start + (end - start) * t, strict=True)) for start, end in moves
             for t in np.linspace(0.0, 1.0, SWEEP_CHECK_STEPS + 2)[1:]]
    return poses + [dict(zip(names, q, strict=True)) for q in plan.joint_waypoints]


def self_contact(model: World, data: mujoco.MjData, handles: RobotHandles, plan,
                 gripper_closing_m: float | None = PUSH.gripper_closed_m
                 ) -> tuple[str, str] | None:
    """The first (arm body, robot body) pair the arm, following `plan` (`motion_poses`) in
    the model, would drive into each other, its fingers at `gripper_closing_m` (default
    closed, as a push closes them); None when it keeps off the rest of the robot. IK does
    not see the robot's own body; MuJoCo does, and a hand driven into the hip stalls
    there."""
    return SelfClearance(model.model, handles, plan.arm, gripper_closing_m).first_contact(
        data, motion_poses(data, handles, plan))
