"""Where the robot can look from, and which of those views sees a doubtful region best.

A second viewpoint is the head camera moved by the robot's own body: ARMAR-6 lowers its torso
(`torso_joint`), ARMAR-III leans its hip (pitch and roll); either robot then turns its neck
to aim the camera at the region. The camera's displacement is the forward kinematics of the
robot's model (the `head_depth` camera at the moved posture minus at the start posture, the
neck as at the first look), applied to the head-like camera of the first look; the neck's
range (`neck_turn_rad`) limits where the moved camera can aim.
The platform does not move (its joints are fixed in the models).

A view is scored on the robot's belief, not on the world: the perceived scene is built as a
world and MuJoCo's ray casting tells which sample points of the doubtful region the camera
would see past the perceived objects and inside its image.
"""

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import mujoco
import numpy as np

from perception.scene import Scene
from robot.depth_camera import FreeCamera
from robot.gaze import turn_rad
from robot.models.robot_data import RobotName
from robot.world import build_world

BODY_MOTIONS: dict[str, tuple[tuple[tuple[str, float], ...], ...]] = {
    "armar6": tuple(((("torso_joint", z),)) for z in (0.0, -0.12, -0.24, -0.36)),
    "armar3": tuple(sorted(((("Hip Pitch", pitch), ("Hip Roll", roll))
                            for pitch in (-0.3, 0.0, 0.3)
                            for roll in (-0.5, -0.25, 0.0, 0.25, 0.5)),
                           key=lambda motion: abs(motion[0][1]) + abs(motion[1][1]))),
}
"""Joint values (name, rad or m) of each body posture a second look may take, zero first."""

VISIBILITY_TOLERANCE_M = 0.01
"""A ray that hits something within this of its sample point sees the point."""


@dataclass(frozen=True)
class ViewCandidate:
    """A camera pose the robot can take, and the body posture that gives it."""

    camera: FreeCamera
    motion: tuple[tuple[str, float], ...]
    """Body joint values (the neck's follow from the aim)."""

    @property
    def label(self) -> str:
        moved = [f"{name} {value:+.2f}" for name, value in self.motion if value != 0.0]
        return ", ".join(moved) if moved else "head turned only"


@lru_cache(maxsize=256)
def _camera_position_m(robot: RobotName, motion: tuple[tuple[str, float], ...],
                       gaze_target_m: tuple[float, float, float]) -> np.ndarray:
    """The `head_depth` camera's position (3,) at the body posture `motion`, the neck as
    `gaze_posture` aims it at `gaze_target_m` from the start posture: the head carried by
    the torso (the neck's own small offset when it re-aims is left out)."""
    from robot.scene_world import HEAD_CAMERA, robot_model

    model = robot_model(robot)
    posture = _gaze(robot, gaze_target_m) | dict(motion)
    data = mujoco.MjData(model)
    for name, value in posture.items():
        data.qpos[model.joint(name).qposadr[0]] = value
    mujoco.mj_kinematics(model, data)
    mujoco.mj_camlight(model, data)
    return data.cam_xpos[model.camera(HEAD_CAMERA).id].copy()


@lru_cache(maxsize=64)
def _gaze(robot: RobotName, target_m: tuple[float, float, float]) -> dict[str, float]:
    from robot.scene_world import gaze_posture

    return gaze_posture(robot, {}, np.asarray(target_m))


@lru_cache(maxsize=4)
def neck_turn_rad(robot: RobotName) -> tuple[float, float]:
    """How far (yaw, pitch) the neck turns the camera either way from its centre: the
    smaller side of each neck joint's range in the robot's model."""
    from robot.scene_world import robot_model

    model = robot_model(robot)
    turns = {}
    for axis in ("yaw", "pitch"):
        ranges = [model.jnt_range[j] for j in range(model.njnt)
                  if "neck" in model.joint(j).name.lower()
                  and axis in model.joint(j).name.lower() and model.jnt_limited[j]]
        turns[axis] = float(min(min(abs(lo), abs(hi)) for lo, hi in ranges))
    return turns["yaw"], turns["pitch"]


def aimable(robot: RobotName, first: FreeCamera, camera: FreeCamera) -> bool:
    """Whether the neck can turn the first look's gaze to `camera`'s (the yaw and pitch
    between the two within `neck_turn_rad`)."""
    turn, tilt = turn_rad(first, np.subtract(camera.target_m, camera.eye_m))
    max_yaw, max_pitch = neck_turn_rad(robot)
    return abs(turn) <= max_yaw and abs(tilt) <= max_pitch


def candidate_views(robot: RobotName, first: FreeCamera, target_m: np.ndarray,
                    fovy_deg: float | None = None) -> list[ViewCandidate]:
    """Every camera pose of `BODY_MOTIONS[robot]` aimed at `target_m`: the first look's
    camera moved as the robot's head camera moves, for the postures whose neck can aim."""
    target = tuple(float(v) for v in target_m)
    gaze = tuple(float(v) for v in first.target_m)
    start = _camera_position_m(robot, BODY_MOTIONS[robot][0], gaze)
    candidates = []
    for motion in BODY_MOTIONS[robot]:
        eye = np.asarray(first.eye_m, dtype=float) + _camera_position_m(robot, motion, gaze) \
            - start
        camera = FreeCamera(tuple(float(v) for v in eye), target, fovy_deg or first.fovy_deg)
        if aimable(robot, first, camera):
            candidates.append(ViewCandidate(camera, motion))
    return candidates


def visible_share(world, data: mujoco.MjData, camera: FreeCamera,
                  points_m: np.ndarray) -> np.ndarray:
    """Whether the camera sees each point (N,) of the built belief `world`: inside its image
    and not hidden behind anything MuJoCo's rays hit first."""
    points = np.asarray(points_m, dtype=float).reshape(-1, 3)
    if not len(points):
        return np.zeros(0, dtype=bool)
    eye = np.asarray(camera.eye_m, dtype=float)
    offsets = points - eye
    distances = np.linalg.norm(offsets, axis=1)
    directions = np.ascontiguousarray(offsets / distances[:, None])
    hit = np.full(len(points), -1.0)
    geoms = np.full(len(points), -1, dtype=np.int32)
    mujoco.mj_multiRay(world.model, data, eye, directions.ravel(), None, 1, -1, geoms, hit,
                       None, len(points), float(distances.max() + 1.0))
    unblocked = (hit < 0.0) | (hit >= distances - VISIBILITY_TOLERANCE_M)
    return unblocked & camera.sees(points)


@dataclass(frozen=True)
class ViewChoice:
    """The best second view and how much of the doubtful region each view sees."""

    candidate: ViewCandidate | None
    """None: no candidate sees enough more than the first view."""
    first_share: float
    best_share: float
    candidates: int


def choose_view(belief: Scene, robot: RobotName, first: FreeCamera,
                regions: Sequence[tuple[np.ndarray, float]], min_gain: float) -> ViewChoice:
    """The candidate view seeing the most of the doubtful `regions` (points (N, 3), weight)
    of the perceived scene `belief`, if it sees at least `min_gain` more than `first`."""
    regions = [(points, weight) for points, weight in regions if len(points)]
    if not regions:
        return ViewChoice(None, 0.0, 0.0, 0)
    weights = np.array([weight for _, weight in regions])
    all_points = np.concatenate([points for points, _ in regions])
    target = np.average([points.mean(axis=0) for points, _ in regions], axis=0, weights=weights)
    world = build_world(belief)
    data = world.new_data()

    def share(camera: FreeCamera) -> float:
        seen = visible_share(world, data, camera, all_points)
        parts = np.split(seen, np.cumsum([len(points) for points, _ in regions])[:-1])
        return float(np.average([part.mean() for part in parts], weights=weights))

    first_share = share(first)
    candidates = candidate_views(robot, first, target)
    scored = [(share(candidate.camera), k) for k, candidate in enumerate(candidates)]
    if not scored:
        return ViewChoice(None, first_share, first_share, 0)
    best_share, best = max(scored, key=lambda item: (item[0], -item[1]))
    chosen = candidates[best] if best_share >= first_share + min_gain else None
    return ViewChoice(chosen, first_share, best_share, len(candidates))
