"""Random bag episodes: the scene and the action's parameters of one trajectory.

Every episode's randomness derives from (seed, task id, trajectory index), so a
trajectory is the same however the run was cut or interrupted. Spheres (1-3, radii
2-4.5 cm) lie on the table 0.2-0.35 m from the bag's centre; the sphere inside (task
"object inside") has a radius of 2.5-3.5 cm. The action moves its target for part of
the 6 s and then holds it, so every trajectory shows the motion and what it settles to.
"""

from dataclasses import dataclass

import numpy as np

from prediction.bag.tasks import BagTask
from robot.bag.physics import BAG_PHYSICS, MATERIALS
from robot.bag.world import BagScene, Sphere


@dataclass(frozen=True)
class EpisodeConfig:
    """Ranges of the random scenes and actions (all uniform)."""

    spheres: tuple[int, int] = (1, 3)
    sphere_radius_m: tuple[float, float] = (0.02, 0.045)
    sphere_ring_m: tuple[float, float] = (0.2, 0.35)
    """Distance of the outside spheres' centres from the bag's centre."""
    inside_radius_m: tuple[float, float] = (0.025, 0.035)
    effector_radius_m: tuple[float, float] = (0.02, 0.04)
    push_speed_m_s: tuple[float, float] = (0.1, 0.2)
    push_overshoot_m: tuple[float, float] = (0.0, 0.08)
    """How far past the aimed-at centre the push goes."""
    circle_radius_m: tuple[float, float] = (0.04, 0.08)
    circle_turns: tuple[float, float] = (0.5, 1.0)
    """Turns over the motion time."""
    open_distance_m: tuple[float, float] = (0.04, 0.1)
    open_deflection_rad: float = np.deg2rad(20.0)
    lift_height_m: tuple[float, float] = (0.25, 0.4)
    """Enough to lift the fallen bag (0.27 m from bottom to handle top) off the table."""
    motion_time_s: tuple[float, float] = (2.5, 4.5)
    """How long the target moves (then it is held for the rest of the 6 s)."""
    duration_s: float = 6.0
    frames: int = 61
    """Recorded at 10 Hz including t = 0."""
    settle_s: float = 0.5
    """Simulated before recording, with the handles as the task holds them."""
    drop_s: float = 1.5
    """Lifting: the released bag falls onto the table this long before the grasp."""
    min_gap_m: float = 0.01


EPISODES = EpisodeConfig()


@dataclass(frozen=True)
class Episode:
    """One trajectory's scene and action parameters."""

    task: BagTask
    index: int
    scene: BagScene
    motion_time_s: float
    push_start_m: np.ndarray | None = None
    """Push: the effector's start (at table height + radius) and its direction (unit, xy)."""
    push_direction: np.ndarray | None = None
    push_speed_m_s: float = 0.0
    push_distance_m: float = 0.0
    sample_flag: int = -1
    """Push: 0 effector started near another sphere, 1 near the bag (thesis `sampleflag`)."""
    towards_flag: int = -1
    """Push: 0 aimed at another sphere, 1 at the bag (thesis `towardsflag`)."""
    circle_type: int = -1
    """Circle: 0 x-z plane, 1 x-y plane, 2 z-y plane (thesis `circletype`)."""
    circle_radius_m: float = 0.0
    circle_turns: float = 0.0
    """Signed: the sense of rotation."""
    open_deflection_rad: float = 0.0
    open_distance_m: float = 0.0
    lift_height_m: float = 0.0


def episode_rng(seed: int, task_id: int, index: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(entropy=seed, spawn_key=(task_id, index)))


def _outside_spheres(rng: np.random.Generator, config: EpisodeConfig,
                     taken: list[Sphere]) -> list[Sphere]:
    count = int(rng.integers(config.spheres[0], config.spheres[1] + 1))
    spheres: list[Sphere] = []
    while len(spheres) < count:
        radius = float(rng.uniform(*config.sphere_radius_m))
        distance, angle = rng.uniform(*config.sphere_ring_m), rng.uniform(-np.pi, np.pi)
        centre = (distance * np.cos(angle), distance * np.sin(angle), radius)
        if all(np.linalg.norm(np.subtract(centre, s.position_m)) > radius + s.radius_m
               + config.min_gap_m for s in spheres + taken):
            spheres.append(Sphere(tuple(float(c) for c in centre), radius))
    return spheres


def _push(rng: np.random.Generator, config: EpisodeConfig, spheres: list[Sphere]) -> dict:
    """Effector start, direction, distance and flags of a push (thesis §4.2.1)."""
    outside = [s for s in spheres if np.hypot(*s.position_m[:2]) > 0.15]
    radius = float(rng.uniform(*config.effector_radius_m))
    while True:
        sample_flag = int(rng.integers(2)) if outside else 1
        if sample_flag == 0:
            near = outside[int(rng.integers(len(outside)))]
            angle = rng.uniform(-np.pi, np.pi)
            gap = near.radius_m + radius + rng.uniform(0.03, 0.08)
            start = np.array(near.position_m[:2]) + gap * np.array([np.cos(angle), np.sin(angle)])
        else:
            angle = rng.uniform(-np.pi, np.pi)
            start = rng.uniform(0.22, 0.3) * np.array([np.cos(angle), np.sin(angle)])
        clear = all(np.linalg.norm(start - s.position_m[:2]) > s.radius_m + radius
                    + config.min_gap_m for s in spheres)
        # Outside the bag's footprint (half axes 0.12 x 0.06 m) with a margin.
        outside_bag = (start[0] / 0.17) ** 2 + (start[1] / 0.11) ** 2 > 1
        if clear and outside_bag:
            break
    others = [s for s in outside if np.linalg.norm(start - s.position_m[:2]) > 1e-6]
    towards_flag = int(rng.integers(2)) if others else 1
    aim = np.zeros(2) if towards_flag else \
        np.array(others[int(rng.integers(len(others)))].position_m[:2])
    direction = aim - start
    distance = float(np.linalg.norm(direction))
    return {"effector_radius_m": radius, "start": np.array([*start, radius]),
            "direction": np.array([*(direction / distance), 0.0]),
            "distance": distance + float(rng.uniform(*config.push_overshoot_m)),
            "sample_flag": sample_flag, "towards_flag": towards_flag}


def sample_episode(seed: int, task: BagTask, index: int,
                   config: EpisodeConfig = EPISODES) -> Episode:
    """The scene and action of trajectory `index` of `task`."""
    rng = episode_rng(seed, task.task_id, index)
    inside: list[Sphere] = []
    if task.ball_inside:
        radius = float(rng.uniform(*config.inside_radius_m))
        inside = [Sphere((0.0, 0.0, radius + BAG_PHYSICS.vertex_radius_m * 2 + 0.002), radius)]
    spheres = inside + _outside_spheres(rng, config, inside)
    motion_time = float(rng.uniform(*config.motion_time_s))
    material = MATERIALS[task.stiffness]
    if task.action == "push":
        push = _push(rng, config, spheres)
        speed = float(rng.uniform(*config.push_speed_m_s))
        scene = BagScene(material, tuple(spheres), push["effector_radius_m"],
                         tuple(float(c) for c in push["start"]))
        return Episode(task, index, scene, min(push["distance"] / speed, config.duration_s),
                       push_start_m=push["start"], push_direction=push["direction"],
                       push_speed_m_s=speed, push_distance_m=push["distance"],
                       sample_flag=push["sample_flag"], towards_flag=push["towards_flag"])
    scene = BagScene(material, tuple(spheres))
    if task.action == "circle":
        turns = float(rng.uniform(*config.circle_turns)) * (1 if rng.random() < 0.5 else -1)
        return Episode(task, index, scene, motion_time, circle_type=int(rng.integers(3)),
                       circle_radius_m=float(rng.uniform(*config.circle_radius_m)),
                       circle_turns=turns)
    if task.action == "open":
        return Episode(task, index, scene, motion_time,
                       open_deflection_rad=float(rng.uniform(-1, 1) * config.open_deflection_rad),
                       open_distance_m=float(rng.uniform(*config.open_distance_m)))
    return Episode(task, index, scene, motion_time,
                   lift_height_m=float(rng.uniform(*config.lift_height_m)))


# Circle planes (thesis `circletype`): the two axes spanning each plane.
CIRCLE_AXES = {0: (np.array([1.0, 0, 0]), np.array([0, 0, 1.0])),
               1: (np.array([1.0, 0, 0]), np.array([0, 1.0, 0])),
               2: (np.array([0, 0, 1.0]), np.array([0, 1.0, 0]))}


def target_offset_m(episode: Episode, time_s: float, start_left_m: np.ndarray,
                    start_right_m: np.ndarray) -> np.ndarray:
    """Displacement of the controlled target from its start at `time_s` [s], shape (3,).

    The push effector moves at constant speed; the hand moves with a smooth (cosine)
    speed profile over `motion_time_s`, so the cloth is not jerked; both then hold still.
    """
    s = float(np.clip(time_s / episode.motion_time_s, 0.0, 1.0))
    if episode.task.action == "push":
        travelled = min(episode.push_speed_m_s * time_s, episode.push_distance_m)
        return episode.push_direction * travelled
    phase = 0.5 - 0.5 * np.cos(np.pi * s)  # 0 → 1 with zero speed at both ends
    if episode.task.action == "circle":
        a, b = CIRCLE_AXES[episode.circle_type]
        angle = 2 * np.pi * episode.circle_turns * phase
        # Starts on the circle at angle 0: the centre lies −radius along a.
        return episode.circle_radius_m * ((np.cos(angle) - 1) * a + np.sin(angle) * b)
    if episode.task.action == "open":
        away = (start_left_m - start_right_m)[:2]
        away = away / np.linalg.norm(away)
        c, s_ = np.cos(episode.open_deflection_rad), np.sin(episode.open_deflection_rad)
        direction = np.array([c * away[0] - s_ * away[1], s_ * away[0] + c * away[1], 0.0])
        return direction * episode.open_distance_m * phase
    return np.array([0.0, 0.0, episode.lift_height_m * phase])
