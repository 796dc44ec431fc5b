"""Retreat: hands back out of the scene, then the robot back to its start posture.

Each retreating hand first backs out along a straight line (e.g. the reverse of the
direction it slid in under an object), solved by IK for that arm (torso held), then the
named joints (the arms, and the torso) move in joint space to the world's start posture
(keyframe `start`, `robot.scene_world`). The grippers open unless told to stay.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum

import mujoco
import numpy as np

from robot.ik import IkOptions, arm_solver
from robot.models.robot_data import RobotName, Side, load_robot_data
from robot.scene_world import START_KEY, RobotHandles, ik_spec
from robot.skills.motion import (
    MotionOptions,
    follow,
    full_q,
    pose,
    segment_m,
    set_gripper,
    solve_path,
    track,
)
from robot.step_observers import notify
from robot.world import World


class RetreatStatus(StrEnum):
    RETREATED = "retreated"
    NO_TRAJECTORY = "no-trajectory"
    """A hand's straight back-out has no IK solution; nothing moved."""


@dataclass(frozen=True)
class RetreatOptions:
    back_out_m: float = 0.12
    speed_m_s: float = 0.10
    move_time_s: float = 1.5
    open_grippers: bool = True
    motion: MotionOptions = field(default_factory=lambda: MotionOptions(waypoint_spacing_m=0.02))


RETREAT = RetreatOptions()


@dataclass(frozen=True)
class RetreatOutcome:
    success: bool
    status: RetreatStatus
    reason: str
    max_joint_error_rad: float | None = None
    """Largest distance of a moved joint from the start posture at the end."""


def start_targets(world: World, handles: RobotHandles) -> np.ndarray:
    """The start posture (keyframe `start`) of `handles.joint_names`, shape (J,)."""
    key = world.model.key(START_KEY)
    return np.asarray(key.qpos)[handles.qpos_addresses].copy()


def execute_retreat(
    world: World,
    data: mujoco.MjData,
    robot: RobotName,
    sides: tuple[Side, ...],
    back_out: Mapping[Side, np.ndarray] | None = None,
    options: RetreatOptions = RETREAT,
    with_torso: bool = True,
) -> RetreatOutcome:
    """Back the `back_out[side]` hands out along those (unit) directions by `back_out_m`,
    then move the `sides` arms (and the torso) to the start posture."""
    model = world.model
    handles = RobotHandles.from_model(model, robot)
    robot_data = load_robot_data(robot)
    scene = world.scene  # the IK model needs only the table, which does not move
    for side, direction in (back_out or {}).items():
        site = data.site(f"tcp_{side}")
        start, rotation = site.xpos.copy(), site.xmat.reshape(3, 3).copy()
        unit = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
        path = np.vstack([start[None], segment_m(start, start + options.back_out_m * unit,
                                                 options.motion.waypoint_spacing_m)])
        solver = arm_solver(robot, side, spec=ik_spec(scene, robot),
                            posture=handles.posture(data), options=IkOptions(max_attempts=2))
        q_now = full_q(solver, handles.posture(data))
        targets = [{side: pose(p, rotation)} for p in path]
        qs = solve_path(solver, targets, options.motion, q_first=q_now)
        if qs is None:
            return RetreatOutcome(False, RetreatStatus.NO_TRAJECTORY,
                                  f"the {side} hand cannot back out along {unit.round(3)}")
        arm = robot_data.arm_joints(side)
        adr = np.array([solver.full_model.joint(j).qposadr[0] for j in arm])
        follow(world, data, handles, arm, qs[:, adr], path, options.speed_m_s, options.motion)
    names = [*(robot_data.chains["torso"] if with_torso else ()),
             *(j for side in sides for j in robot_data.arm_joints(side))]
    names = [n for n in names if n in handles.joint_names]
    index = {n: i for i, n in enumerate(handles.joint_names)}
    rows = np.array([index[n] for n in names])
    home = start_targets(world, handles)[rows]
    if options.open_grippers:
        for side in sides:
            set_gripper(data, handles, side, 0.0)
    track(world, data, handles, names, handles.q(data)[rows], home, options.move_time_s,
          options.motion)
    total = int(0.3 / model.opt.timestep)  # 0.3 s for the arms to come to rest
    for part in range(10):  # told to the observers in tenths
        mujoco.mj_step(model, data, nstep=total // 10 + (part < total % 10))
        notify(data)
    error = float(np.abs(handles.q(data)[rows] - home).max())
    return RetreatOutcome(True, RetreatStatus.RETREATED,
                          f"{list(sides)} back at the start posture", error)
