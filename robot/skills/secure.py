"""Securing a potentially falling object (thesis §5.1.2, Algorithm 5 "CalculateSecurePose").

Polygon analysis: the part of the object's footprint that its supporters (the objects,
or the table, it rests on) do not carry, `overhang_polygon`, is where it drops if it
tips over its supporters' edge. The securing hand goes under that part with a flat side
of its palm box facing up (`face_up_rotations`: ARMAR-III's palm, fingers closed and
level with it; ARMAR-6's palm edge, since its fingers hang from the palm face), that
face `gap_m` below the object's bottom, as near the object's centre of mass as the
hand's footprint allows without touching anything (so a fall loads the hand as much as
possible), with at least `min_face_area_m2` of it under the overhang, and the forearm
not under the object (it would catch the fall where the wrist sensor cannot feel it).
Every candidate is checked against the scene geometry: the hand's footprint
(closed fingers and palm) must keep `clearance_m` from every other object whose height
range it shares, stay above the table, and stay under the object; so must the straight
approach of `approach_m` along the hand's heading by which it slides in.

`plan_secure` solves IK for the approach and the pose (single arm, or together with the
other hand's pose by `robot.ik.bimanual_solver` in `robot.skills.bimanual`), rejects
configurations in which any robot geom comes within `clearance_m` of the world, and
`execute_secure_plan` moves there and leaves the position actuators holding the pose.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import StrEnum

import mujoco
import numpy as np
import shapely
from shapely.geometry import LineString, Point, Polygon
from shapely.ops import unary_union

from perception.scene import Scene, SceneObject
from robot.hand_frames import (
    finger_points_m,
    hand_frame_points_m,
    palm_points_m,
    tcp_rotation_from_palm,
)
from robot.ik import IkOptions, arm_solver
from robot.models.mjcf_builder import PROFILES
from robot.models.robot_data import RobotName, Side
from robot.scene_world import RobotHandles, ik_spec
from robot.skills.motion import (
    MotionOptions,
    WorldClearance,
    best_path,
    follow,
    frozen_arrays,
    pose,
    segment_m,
    set_gripper,
    track,
)
from robot.world import World

UP = np.array([0.0, 0.0, 1.0])
PALM_AXES = {"+x": (1, 0, 0), "-x": (-1, 0, 0), "+y": (0, 1, 0), "-y": (0, -1, 0),
             "+z": (0, 0, 1), "-z": (0, 0, -1)}


class SecureStatus(StrEnum):
    SECURED = "secured"
    NOT_NEEDED = "not-needed"
    """The object's supporters carry its whole footprint: nothing can tip off."""
    NO_POSE = "no-pose"
    """No hand pose under the overhang is free of the scene."""
    NO_TRAJECTORY = "no-trajectory"
    """No secure pose (with its approach) has IK solutions free of collisions."""


@dataclass(frozen=True)
class SecureOptions:
    gap_m: float = 0.03
    """Between the hand's upward face and the object's bottom."""
    clearance_m: float = 0.01
    """Between the hand and every other object, and above the table (geometric check)."""
    robot_clearance_m: float = 0.0
    """Between any robot geom and the world along the planned approach (MuJoCo distances;
    the IK itself keeps the arms 1 cm off the table)."""
    support_tolerance_m: float = 0.01
    """An object rests on another when its bottom is this close to the other's top."""
    min_face_area_m2: float = 0.002
    """A hand face must be this large, and lie this much under the overhang."""
    headings: int = 8
    """Hand headings (about the vertical) tried for each face."""
    grid_m: float = 0.01
    """Spacing of the landing points tried inside the overhang."""
    max_candidates: int = 24
    """Candidates kept: each hand shape (face, heading) at its landing point nearest the
    centre of mass, nearest first."""
    ik_attempts: int = 4
    forearm_m: float = 0.25
    """Length of forearm checked behind the wrist: it must not be under the object, whose
    fall it would catch instead of the hand."""
    approach_m: float = 0.12
    """The hand slides in this far along its heading (from behind it) to the pose."""
    gripper_closed_m: float = 0.05
    """The securing hand's fingers are closed (level with ARMAR-III's palm)."""
    speed_m_s: float = 0.10
    move_time_s: float = 1.5
    ik_limit_margin_rad: float = 0.05
    motion: MotionOptions = field(
        default_factory=lambda: MotionOptions(
            waypoint_spacing_m=0.02, first_waypoint_starts=8, first_waypoint_solutions=4
        )
    )


SECURE = SecureOptions()


@dataclass(frozen=True)
class SecurePose:
    arm: Side
    tcp_m: np.ndarray
    """TCP position, shape (3,)."""
    rotation: np.ndarray
    """TCP world rotation, shape (3, 3)."""
    approach: np.ndarray
    """Horizontal unit direction of the final straight move into the pose, shape (3,)."""
    face: str
    """The palm-frame axis ('+x', '-y', ...) of the palm box face that points up."""
    landing_point_m: np.ndarray
    """Centre of the hand's upward face, shape (3,)."""
    distance_to_com_m: float
    """Horizontal distance of `landing_point_m` from the object's centre of mass."""

    def pre_pose_m(self, options: SecureOptions = SECURE) -> np.ndarray:
        return self.tcp_m - options.approach_m * self.approach

    def __post_init__(self) -> None:
        frozen_arrays(self)


@dataclass(frozen=True)
class SecurePlan:
    pose: SecurePose
    joint_names: tuple[str, ...]
    """The joints the plan moves (the arm, and the torso if it was solved with it)."""
    joint_waypoints: np.ndarray
    """Joint values along the approach, shape (K, J), ordered as `joint_names`."""
    waypoints_m: np.ndarray
    """TCP positions along the approach, shape (K, 3)."""
    min_limit_distance_rad: float

    def __post_init__(self) -> None:
        frozen_arrays(self)


@dataclass(frozen=True)
class SecureOutcome:
    success: bool
    status: SecureStatus
    arm: Side | None
    pose: SecurePose | None
    reason: str


def top_z_m(obj: SceneObject) -> float:
    return float(2.0 * obj.pose.position_m[2] - obj.bottom_z_m)


def resting_supporters(
    scene: Scene, name: str, tolerance_m: float = SECURE.support_tolerance_m
) -> list[str]:
    """Objects whose top is at `name`'s bottom (within tolerance) under its footprint."""
    obj = scene.object(name)
    footprint = obj.footprint()
    return [
        other.name for other in scene.objects
        if other.name != name and abs(top_z_m(other) - obj.bottom_z_m) <= tolerance_m
        and other.footprint().intersection(footprint).area > 1e-6
    ]


def overhang_polygon(
    scene: Scene, name: str, supporters: Sequence[str] | None = None,
    options: SecureOptions = SECURE,
) -> Polygon:
    """The part of `name`'s footprint that its supporters' footprints do not cover.

    On the table (bottom at the table top) nothing overhangs. `supporters` default to
    `resting_supporters`.
    """
    obj = scene.object(name)
    if abs(obj.bottom_z_m - scene.table.top_z_m) <= options.support_tolerance_m:
        return Polygon()
    names = resting_supporters(scene, name, options.support_tolerance_m) \
        if supporters is None else list(supporters)
    carried = unary_union([scene.object(n).footprint() for n in names])
    rest = obj.footprint().difference(carried)
    if rest.geom_type == "MultiPolygon":  # keep the largest part
        rest = max(rest.geoms, key=lambda g: g.area)
    return rest if rest.geom_type == "Polygon" else Polygon()


def hand_points_m(robot: RobotName, side: Side, rotation: np.ndarray) -> np.ndarray:
    """Palm and closed-finger corners relative to the TCP in world axes, shape (24, 3)."""
    return np.vstack([palm_points_m(robot, side, rotation), finger_points_m(robot, side, rotation)])


def face_up_rotations(
    robot: RobotName, side: Side, headings: int = SECURE.headings,
    min_area_m2: float = SECURE.min_face_area_m2,
) -> list[tuple[str, float, np.ndarray, np.ndarray]]:
    """(face, heading, TCP rotation, top-face polygon points) of hands with a flat top.

    A palm box face counts when, pointing up, it is the hand's highest part (closed
    fingers included) over at least `min_area_m2`. The points (M, 2) are the top
    face's corners, horizontal offsets from the TCP.
    """
    out = []
    for face, normal in PALM_AXES.items():
        n = np.array(normal, dtype=float)
        m = np.array([0.0, 0.0, 1.0]) if abs(n[2]) < 0.5 else np.array([1.0, 0.0, 0.0])
        for k in range(headings):
            heading = 2 * np.pi * k / headings
            h = np.array([np.cos(heading), np.sin(heading), 0.0])
            palm_in_world = np.column_stack([UP, h, np.cross(UP, h)]) @ np.column_stack(
                [n, m, np.cross(n, m)]).T
            rotation = tcp_rotation_from_palm(robot, side, palm_in_world)
            points = hand_points_m(robot, side, rotation)
            top = points[:, 2].max()
            palm_top = palm_points_m(robot, side, rotation)[:, 2].max()
            if palm_top < top - 1e-4:
                continue  # the fingers stick out above this face
            flat = points[points[:, 2] > top - 1e-4][:, :2]
            hull = shapely.convex_hull(shapely.MultiPoint(flat))
            if hull.area < min_area_m2:
                continue
            out.append((face, heading, rotation, np.asarray(hull.exterior.coords)[:-1]))
    return out


def _hand_footprint(points_m: np.ndarray) -> Polygon:
    return shapely.convex_hull(shapely.MultiPoint(points_m[:, :2]))


def hand_collides(
    scene: Scene, points_m: np.ndarray, ignore: Sequence[str] = (),
    clearance_m: float = SECURE.clearance_m,
) -> bool:
    """Does a hand (its points (N, 3) in the world) come within `clearance_m` of a scene
    object whose height range it overlaps, or of the table top? `ignore`: names skipped.
    """
    if points_m[:, 2].min() < scene.table.top_z_m + clearance_m:
        return True
    footprint = _hand_footprint(points_m).buffer(clearance_m)
    low, high = points_m[:, 2].min() - clearance_m, points_m[:, 2].max() + clearance_m
    for obj in scene.objects:
        if obj.name in ignore:
            continue
        if high < obj.bottom_z_m or low > top_z_m(obj):
            continue
        if footprint.intersects(obj.footprint()):
            return True
    return False


def _forearm_under(
    scene: Scene, name: str, wrist_m: np.ndarray, wrist_from_tcp: np.ndarray, radius_m: float,
    options: SecureOptions,
) -> bool:
    """Does the forearm (from the wrist, straight back from the TCP, `forearm_m` long)
    pass under `name` or into another object?"""
    back = wrist_from_tcp / max(np.linalg.norm(wrist_from_tcp), 1e-9)
    end = wrist_m + options.forearm_m * back
    band = LineString([wrist_m[:2], end[:2]]).buffer(radius_m + options.clearance_m)
    low = min(wrist_m[2], end[2]) - radius_m
    high = max(wrist_m[2], end[2]) + radius_m
    for obj in scene.objects:
        below = obj.name == name and high < obj.bottom_z_m
        overlaps = not (high < obj.bottom_z_m or low > top_z_m(obj))
        if (below or overlaps) and band.intersects(obj.footprint()):
            return True
    return False


def secure_pose_candidates(
    robot: RobotName, side: Side, scene: Scene, name: str,
    options: SecureOptions = SECURE,
) -> list[SecurePose]:
    """Hand poses under `name`'s overhang, one per hand shape, nearest its centre of mass first."""
    overhang = overhang_polygon(scene, name, options=options)
    if overhang.is_empty:
        return []
    obj = scene.object(name)
    com = obj.pose.transform_points(np.asarray([obj.com_offset_m]))[0]
    face_z = obj.bottom_z_m - options.gap_m
    minx, miny, maxx, maxy = overhang.bounds
    grid = [np.array([x, y]) for x in np.arange(minx, maxx + 1e-9, options.grid_m)
            for y in np.arange(miny, maxy + 1e-9, options.grid_m)]
    grid = [p for p in grid if overhang.contains(Point(p))]
    grid.sort(key=lambda p: float(np.linalg.norm(p - com[:2])))
    shapes = face_up_rotations(robot, side, options.headings, options.min_face_area_m2)
    radius = PROFILES[robot].limb_radius_m
    out: list[SecurePose] = []
    for face, heading, rotation, top_face in shapes:  # each hand shape at its best point
        centre = np.asarray(Polygon(top_face).centroid.coords[0])
        points = hand_points_m(robot, side, rotation)
        wrist = hand_frame_points_m(robot, side, rotation, np.zeros((1, 3)))[0]
        approach = np.array([np.cos(heading), np.sin(heading), 0.0])
        for point in grid:
            if overhang.intersection(Polygon(top_face - centre + point)).area \
                    < options.min_face_area_m2:
                continue  # the face must be under the overhang, where the object drops
            tcp = np.array([*(point - centre), face_z - points[:, 2].max()])
            path = [tcp - s * options.approach_m * approach for s in (0.0, 0.25, 0.5, 0.75, 1.0)]
            if any(hand_collides(scene, points + p, (), options.clearance_m) for p in path):
                continue
            if _forearm_under(scene, name, tcp + wrist, wrist, radius, options):
                continue  # the forearm would catch the object, unseen by the wrist sensor
            out.append(SecurePose(side, tcp, rotation, approach, face,
                                  np.array([*point, face_z]),
                                  float(np.linalg.norm(point - com[:2]))))
            break
    out.sort(key=lambda c: c.distance_to_com_m)
    return out[:options.max_candidates]


def secure_path(pose_: SecurePose, options: SecureOptions = SECURE) -> np.ndarray:
    """TCP positions pre-pose -> secure pose, shape (K, 3)."""
    pre = pose_.pre_pose_m(options)
    return np.vstack([pre[None], segment_m(pre, pose_.tcp_m, options.motion.waypoint_spacing_m)])


def plan_secure(
    robot: RobotName,
    world: World,
    data: mujoco.MjData,
    side: Side,
    name: str,
    options: SecureOptions = SECURE,
    with_torso: bool = True,
) -> tuple[SecurePlan | None, SecureStatus, str]:
    """One-hand plan: the first candidate whose approach has IK and is free of the world.

    The IK moves the `side` arm and, `with_torso`, the torso (the other arm rides along).
    """
    handles = RobotHandles.from_model(world.model, robot)
    scene = world.current_scene(data)
    if overhang_polygon(scene, name, options=options).is_empty:
        return None, SecureStatus.NOT_NEEDED, f"{name} has no overhang"
    candidates = secure_pose_candidates(robot, side, scene, name, options)
    if not candidates:
        return None, SecureStatus.NO_POSE, f"no {side} hand pose fits under {name}'s overhang"
    solver = arm_solver(robot, side, with_torso, posture=handles.posture(data),
                        spec=ik_spec(scene, robot),
                        options=IkOptions(max_attempts=options.ik_attempts,
                                          limit_margin_rad=options.ik_limit_margin_rad))
    arm = solver.active
    adr = np.array([solver.full_model.joint(j).qposadr[0] for j in arm])
    rng = np.random.default_rng(0)
    clearance = WorldClearance(world, handles, grippers={side: options.gripper_closed_m})

    def accept(q: np.ndarray) -> bool:
        return clearance.clear(data, solver, q, options.robot_clearance_m)

    for candidate in candidates:
        path = secure_path(candidate, options)
        found = best_path(robot, solver, [{side: pose(p, candidate.rotation)} for p in path],
                          rng, options.motion, accept)
        if found is None:
            continue
        return (SecurePlan(candidate, arm, found[0][:, adr], path, found[1]),
                SecureStatus.SECURED, f"{candidate.face} face up under {name}")
    return None, SecureStatus.NO_TRAJECTORY, \
        f"none of {len(candidates)} secure poses has a collision-free IK approach"


def execute_secure_plan(
    world: World, data: mujoco.MjData, robot: RobotName, plan: SecurePlan,
    options: SecureOptions = SECURE, on_step=None,
) -> None:
    """Close the fingers, move to the pre-pose (joint space), slide in; the actuators then
    hold the pose."""
    handles = RobotHandles.from_model(world.model, robot)
    set_gripper(data, handles, plan.pose.arm, options.gripper_closed_m)
    q_now = handles.q_of(data, plan.joint_names)
    track(world, data, handles, plan.joint_names, q_now, plan.joint_waypoints[0],
          options.move_time_s, options.motion, on_step)
    follow(world, data, handles, plan.joint_names, plan.joint_waypoints, plan.waypoints_m,
           options.speed_m_s, options.motion, on_step)


def execute_secure(
    world: World, data: mujoco.MjData, robot: RobotName, side: Side, name: str,
    options: SecureOptions = SECURE, with_torso: bool = True,
) -> SecureOutcome:
    """Plan and execute a one-hand secure of `name` with the `side` hand."""
    plan, status, reason = plan_secure(robot, world, data, side, name, options, with_torso)
    if plan is None:
        return SecureOutcome(False, status, None, None, reason)
    execute_secure_plan(world, data, robot, plan, options)
    return SecureOutcome(True, status, side, plan.pose, reason)
