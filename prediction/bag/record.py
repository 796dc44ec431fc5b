"""Simulates one bag episode and records it at 10 Hz (thesis §4.2.2, Appendix B keys).

Before recording, the world settles for `settle_s` with the handles as the task holds
them (the right handle let go at once where the task releases it); for lifting, both
handles are let go, the bag falls onto the table for `drop_s` and the left handle is
grasped where it lies. Then the controlled target (effector sphere or left hand) follows
its path, set at every physics step, and the scene is recorded every 0.1 s.
"""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from prediction.bag.episodes import EPISODES, Episode, EpisodeConfig, target_offset_m
from robot.bag.physics import BAG_PHYSICS, BagPhysics
from robot.bag.world import BagWorld

MAX_RIGID = 10
"""Slots of `posRigid` (Appendix B): free spheres beyond the effector."""
MAX_GRASPED = 20
"""Slots of the grasped-index arrays (Appendix B)."""
KEYPOINT_RADIUS_M = 1e-5
"""The radius of a cloth keypoint or a hand target in the graphs (thesis §4.2.3)."""


@dataclass(frozen=True)
class Recording:
    """One recorded trajectory (F = 61 frames, V bag vertices)."""

    cloth_m: np.ndarray
    """Bag vertex positions, (F, V, 3)."""
    rigid_m: np.ndarray
    """Free spheres' centre and radius, (F, MAX_RIGID, 4); the first `n_rigid` valid."""
    n_rigid: int
    effector_m: np.ndarray
    """Push effector centre and radius, (F, 1, 4); zeros without a push."""
    grippers_m: np.ndarray
    """Centre of each handle's held points (left, right), (F, 2, 3)."""
    held: np.ndarray
    """Whether each handle (left, right) is held, (F, 2) bool."""
    target_m: np.ndarray
    """The controlled target's commanded position (effector or left hand), (F, 3)."""
    target_radius_m: float
    stable: bool
    """False when the simulation diverged (non-finite state)."""


def simulate_episode(episode: Episode, config: EpisodeConfig = EPISODES,
                     physics: BagPhysics = BAG_PHYSICS,
                     on_frame: Callable[[BagWorld, int], None] | None = None) -> Recording:
    """Runs `episode` in a fresh bag world and records `config.frames` frames.

    `on_frame(world, frame)` is called at each recorded frame (for pictures).
    """
    world = BagWorld(episode.scene, physics)
    task = episode.task
    steps_per_frame = int(round(config.duration_s / (config.frames - 1) / physics.timestep_s))
    if task.right == "released":
        world.release("right")
    if task.action == "lift":
        world.release("left")
        world.step(int(round(config.drop_s / physics.timestep_s)))
        world.grasp("left")
    world.step(int(round(config.settle_s / physics.timestep_s)))
    start_left, start_right = world.grip_m("left"), world.grip_m("right")
    start_target = (episode.push_start_m.copy() if task.action == "push"
                    else start_left.mean(axis=0))
    frames = config.frames
    cloth = np.zeros((frames, world.mesh.n_vertices, 3))
    rigid = np.zeros((frames, MAX_RIGID, 4))
    effector = np.zeros((frames, 1, 4))
    grippers = np.zeros((frames, 2, 3))
    held = np.zeros((frames, 2), dtype=bool)
    target = np.zeros((frames, 3))
    n_rigid = len(episode.scene.spheres)
    dt = physics.timestep_s
    step_index = 0
    for frame in range(frames):
        if frame:
            for _ in range(steps_per_frame):
                step_index += 1
                offset = target_offset_m(episode, step_index * dt, start_left.mean(0),
                                         start_right.mean(0))
                if task.action == "push":
                    world.set_effector(start_target + offset)
                else:
                    world.set_grip("left", start_left + offset)
                world.step()
        offset = target_offset_m(episode, step_index * dt, start_left.mean(0),
                                 start_right.mean(0))
        cloth[frame] = world.cloth_m()
        rigid[frame, :n_rigid] = world.spheres_m()
        if task.action == "push":
            effector[frame, 0] = [*world.effector_m(), episode.scene.effector_radius_m]
        grippers[frame] = [world.grip_m("left").mean(0), world.grip_m("right").mean(0)]
        held[frame] = [world.held("left"), world.held("right")]
        target[frame] = start_target + offset
        if on_frame is not None:
            on_frame(world, frame)
    radius = episode.scene.effector_radius_m if task.action == "push" else KEYPOINT_RADIUS_M
    return Recording(cloth, rigid, n_rigid, effector, grippers, held, target, float(radius),
                     world.stable() and bool(np.isfinite(cloth).all()))
