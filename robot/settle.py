"""Simulating a world until every object is at rest."""

from dataclasses import dataclass

import mujoco
import numpy as np

from perception.scene import Scene
from robot.physics import PHYSICS, PhysicsConfig
from robot.step_observers import notify
from robot.world import World, build_world


@dataclass(frozen=True)
class RestCriteria:
    """When an object counts as at rest, and how long settling may take."""

    linear_speed_m_s: float = 0.005
    angular_speed_rad_s: float = 0.05
    hold_s: float = 0.3
    """Every object must stay below both speeds this long."""
    max_time_s: float = 5.0
    check_every_steps: int = 5
    """Speeds are checked every few steps: fewer Python round trips, same outcome."""


REST = RestCriteria()


@dataclass(frozen=True)
class SettleResult:
    at_rest: bool
    time_s: float
    """Simulated time until all objects had held still for `hold_s`, or the time limit."""
    moving: tuple[str, ...]
    """Objects still moving when the time limit was reached."""


def object_speeds(world: World, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
    """Linear (m/s) and angular (rad/s) speed of each object, each of shape (N,)."""
    velocities = data.qvel[world.qvel_addresses[:, None] + np.arange(6)]
    return np.linalg.norm(velocities[:, :3], axis=1), np.linalg.norm(velocities[:, 3:], axis=1)


def settle(world: World, data: mujoco.MjData, criteria: RestCriteria = REST) -> SettleResult:
    """Steps `data` until all objects rest for `criteria.hold_s`, or `max_time_s` passes."""
    model = world.model
    start_s = data.time
    still_since_s = np.full(len(world.scene.objects), start_s)
    while True:
        mujoco.mj_step(model, data, nstep=criteria.check_every_steps)
        notify(data)
        linear, angular = object_speeds(world, data)
        moving = (linear > criteria.linear_speed_m_s) | (angular > criteria.angular_speed_rad_s)
        still_since_s[moving] = data.time
        if np.all(data.time - still_since_s >= criteria.hold_s - 1e-9):
            return SettleResult(True, data.time - start_s, ())
        if data.time - start_s >= criteria.max_time_s:
            names = tuple(
                name for name, since in zip(world.scene.names, still_since_s, strict=True)
                if data.time - since < criteria.hold_s - 1e-9
            )
            return SettleResult(False, data.time - start_s, names)


def build_and_settle(
    scene: Scene, physics: PhysicsConfig = PHYSICS, criteria: RestCriteria = REST
) -> tuple[World, mujoco.MjData, SettleResult]:
    """Builds the world of `scene` and lets it come to rest."""
    world = build_world(scene, physics)
    data = world.new_data()
    return world, data, settle(world, data, criteria)
