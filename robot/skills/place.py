"""Put a held object down (the inverse of `robot.skills.grasp`): carry it over the scene,
lower it onto the table, open the gripper, withdraw.

The robot knows the held object by its grasp, not by seeing it (the camera does not see
what a hand holds): where its TCP was when it closed the gripper, and where it saw the
object then (`HeldGrasp`). Placing the object's centre at a spot (x, y) on the table with
the hand turned by ψ about the vertical puts the TCP at spot - Rz(ψ) (object - TCP) at
grasp, its bottom `release_above_m` over the table. The path goes from where the hand
is straight up to a transit height (the held object's bottom `transit_clearance_m` over
the tallest perceived object), over, down to `above_m` over the release pose and slowly
down to it, each waypoint solved by IK warm-started from the robot's current posture
(the arm and, when the other hand holds nothing, the torso). Of the spots given (each
with its turn), the first that IK follows all the way, with the arm off every other
perceived object (`WorldClearance`), is taken. After the release the
hand rises back to the transit height and the robot returns to its start posture
(`robot.skills.retreat`).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from enum import StrEnum

import mujoco
import numpy as np

from perception.scene import TABLE
from robot.ik import IkOptions, arm_solver
from robot.models.robot_data import RobotName, Side, load_robot_data
from robot.scene_world import RobotHandles, ik_spec
from robot.skills.motion import (
    MotionOptions,
    WorldClearance,
    follow,
    frozen_arrays,
    full_q,
    hold,
    limit_distance_rad,
    pose,
    segment_m,
    set_gripper,
    solve_path,
)
from robot.skills.retreat import execute_retreat
from robot.world import World

__all__ = ["PLACE", "HeldGrasp", "PlaceOptions", "PlaceOutcome", "PlacePlan", "PlaceStatus",
           "execute_place_plan", "plan_place"]


class PlaceStatus(StrEnum):
    PLACED = "placed"
    NO_TRAJECTORY = "no-trajectory"
    """No spot and turn given had IK along the whole path; nothing moved."""


@dataclass(frozen=True)
class PlaceOptions:
    release_above_m: float = 0.005
    """The held object's bottom over the table when the gripper opens."""
    above_m: float = 0.08
    """The last stretch down, and the withdrawal up, at `speed_m_s`."""
    transit_clearance_m: float = 0.05
    speed_m_s: float = 0.08
    transit_speed_m_s: float = 0.25
    open_s: float = 0.6
    turns_rad: tuple[float, ...] = (0.0, np.pi / 2, -np.pi / 2, np.pi / 4, -np.pi / 4)
    """Turns of the hand (with the object) about the vertical a spot may take, in order of
    preference (`planner.scenario.place_regions.free_spots`)."""
    ik_limit_margin_rad: float = 0.05
    clearance_every: int = 3
    """Every this many waypoints the arm's configuration is checked against the scene."""
    motion: MotionOptions = field(default_factory=lambda: MotionOptions(waypoint_spacing_m=0.02))


PLACE = PlaceOptions()


@dataclass(frozen=True)
class HeldGrasp:
    """What the robot knows of an object it holds: the grasp, in world coordinates."""

    side: Side
    tcp_m: np.ndarray
    """TCP position when the gripper closed, shape (3,)."""
    rotation: np.ndarray
    """TCP rotation then, shape (3, 3)."""
    object_m: np.ndarray
    """The object's centre as perceived then, shape (3,)."""
    bottom_below_tcp_m: float
    """How far the object's bottom hung below the TCP (perceived)."""

    def __post_init__(self) -> None:
        frozen_arrays(self)


@dataclass(frozen=True)
class PlacePlan:
    side: Side
    joint_names: tuple[str, ...]
    joint_waypoints: np.ndarray
    """Shape (K, J): transit, descent, release pose, withdrawal."""
    waypoints_m: np.ndarray
    release_index: int
    slow_from: int
    """Waypoints from here to the release and back up go at `speed_m_s`."""
    spot_xy_m: tuple[float, float]
    turn_rad: float
    min_limit_distance_rad: float

    def __post_init__(self) -> None:
        frozen_arrays(self)


@dataclass(frozen=True)
class PlaceOutcome:
    success: bool
    status: PlaceStatus
    reason: str
    spot_xy_m: tuple[float, float] | None = None
    turn_rad: float = 0.0
    """How far the hand turned the object about the vertical."""


def _rz(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _turning(start: np.ndarray, end: np.ndarray, count: int, by: int) -> list[np.ndarray]:
    """`count` rotations from `start` (the hand as it is) to `end`, reached at index `by`
    (the hand turns on the way over, not at once)."""
    from scipy.spatial.transform import Rotation, Slerp

    turn = Slerp([0.0, 1.0], Rotation.from_matrix([start, end]))
    fractions = np.clip(np.arange(count) / max(by, 1), 0.0, 1.0)
    return list(turn(fractions).as_matrix())


def place_waypoints(start_m: np.ndarray, release_m: np.ndarray, transit_z_m: float,
                    options: PlaceOptions = PLACE) -> tuple[np.ndarray, int, int]:
    """TCP path start -> up -> over -> above the release -> release -> above again -> up
    to the transit height, shape (K, 3); the index of the release pose and of the first
    slow waypoint."""
    above = release_m + [0.0, 0.0, options.above_m]
    height = max(transit_z_m, float(start_m[2]), float(above[2]))
    corners = [np.asarray(start_m, float), np.array([start_m[0], start_m[1], height]),
               np.array([above[0], above[1], height]), above]
    spacing = options.motion.waypoint_spacing_m
    path = [corners[0][None]]
    for a, b in itertools.pairwise(corners):
        if np.linalg.norm(b - a) > 1e-3:
            path.append(segment_m(a, b, spacing))
    slow_from = sum(len(p) for p in path) - 1
    path.append(segment_m(above, release_m, spacing))
    release = sum(len(p) for p in path) - 1
    path.append(segment_m(release_m, above, spacing))
    if height - above[2] > 1e-3:  # back up to the transit height: the arm's return to its
        # posture, a joint-space move, then starts above everything on the table
        path.append(segment_m(above, np.array([above[0], above[1], height]), spacing))
    return np.vstack(path), release, slow_from


def plan_place(robot: RobotName, world: World, data: mujoco.MjData, held: HeldGrasp,
               spots, table_top_z_m: float, tallest_top_z_m: float,
               with_torso: bool = True, options: PlaceOptions = PLACE,
               ignore: tuple[str, ...] = (), reasons: list[str] | None = None
               ) -> PlacePlan | None:
    """The first of `spots` (x, y of the object's centre on the table, and the turn of the
    hand with it about the vertical) that IK follows from the robot's posture in `data`;
    None when none. `ignore`: bodies of `world` the arm may touch (the held object, where
    the world has it); `reasons`, if given, gets why each spot tried failed."""
    handles = RobotHandles.from_model(world.model, robot)
    posture = handles.posture(data)
    solver = arm_solver(robot, held.side, with_torso=with_torso, spec=ik_spec(world.scene, robot),
                        posture=posture,
                        options=IkOptions(max_attempts=2,
                                          limit_margin_rad=options.ik_limit_margin_rad))
    q_now = full_q(solver, posture)
    # the arm keeps off the perceived objects all the way (the held one is not among
    # them: the camera does not see it); the table is left out, the hand ends just above it
    clearance = WorldClearance(world, handles, ignore=(TABLE, *ignore))
    # from the release on the fingers are open: wider than on the object
    opened = WorldClearance(world, handles, ignore=(TABLE, *ignore), grippers={held.side: 0.0})
    start = data.site(f"tcp_{held.side}").xpos.copy()
    rotation_now = data.site(f"tcp_{held.side}").xmat.reshape(3, 3).copy()
    offset = held.tcp_m - held.object_m  # TCP relative to the object's centre, at grasp
    transit_z = tallest_top_z_m + held.bottom_below_tcp_m + options.transit_clearance_m
    torso = load_robot_data(robot).chains["torso"] if with_torso else ()
    names = (*torso, *load_robot_data(robot).arm_joints(held.side))
    adr = np.array([solver.full_model.joint(j).qposadr[0] for j in names])
    for x, y, turn in spots:
        turned = _rz(turn)
        release = np.array([x, y, 0.0]) + turned @ offset
        release[2] = table_top_z_m + options.release_above_m + held.bottom_below_tcp_m
        rotation = turned @ held.rotation
        path, release_index, slow_from = place_waypoints(start, release, transit_z, options)
        rotations = _turning(rotation_now, rotation, len(path), slow_from)
        qs = solve_path(solver, [{held.side: pose(p, r)} for p, r in zip(path, rotations,
                                                                          strict=True)],
                        options.motion, q_first=q_now)
        if qs is None:
            if reasons is not None:
                reasons.append(f"({x:.2f}, {y:.2f}): no IK along the path")
            continue
        checks = [(clearance, q) for q in qs[:release_index:options.clearance_every]]
        checks += [(opened, q) for q in qs[release_index::options.clearance_every]]
        touched = next((hit for check, q in checks
                        for hit in check.contacts_at(data, solver, q)), None)
        if touched is not None:  # the arm would sweep through what it passes over
            if reasons is not None:
                reasons.append(f"({x:.2f}, {y:.2f}): the arm's {touched[0]} would touch "
                               f"{touched[1]}")
            continue
        margin = min(limit_distance_rad(robot, solver, q) for q in qs)
        return PlacePlan(held.side, names, qs[:, adr], path, release_index, slow_from,
                         (float(x), float(y)), float(turn), margin)
    return None


def execute_place_plan(world: World, data: mujoco.MjData, robot: RobotName,
                       plan: PlacePlan | None, options: PlaceOptions = PLACE,
                       with_torso: bool = True) -> PlaceOutcome:
    """Carry, lower, release, withdraw, return to the start posture."""
    if plan is None:
        return PlaceOutcome(False, PlaceStatus.NO_TRAJECTORY,
                            "no spot and hand turn has IK along the whole path down")
    handles = RobotHandles.from_model(world.model, robot)
    names, qs, ps = plan.joint_names, plan.joint_waypoints, plan.waypoints_m
    s, r = plan.slow_from, plan.release_index
    follow(world, data, handles, names, qs[:s + 1], ps[:s + 1], options.transit_speed_m_s,
           options.motion)
    follow(world, data, handles, names, qs[s:r + 1], ps[s:r + 1], options.speed_m_s,
           options.motion)
    set_gripper(data, handles, plan.side, 0.0)
    hold(world, data, options.open_s, options.motion)
    follow(world, data, handles, names, qs[r:], ps[r:], options.speed_m_s, options.motion)
    execute_retreat(world, data, robot, (plan.side,), with_torso=with_torso)
    return PlaceOutcome(True, PlaceStatus.PLACED,
                        f"put down with the {plan.side} arm at ({plan.spot_xy_m[0]:.2f}, "
                        f"{plan.spot_xy_m[1]:.2f}) m, turned {np.degrees(plan.turn_rad):.0f}°",
                        plan.spot_xy_m, plan.turn_rad)
