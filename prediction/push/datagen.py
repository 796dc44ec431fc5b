"""Random push data (thesis §4.1.2): random box scenes, pushes aimed at a target object.

A scene holds 1-5 upright boxes (extents 0.05-0.20 m, yaw only, varied mass and
friction) with centres in a 1 m × 1 m region of a larger table, placed without
overlap and settled; scenes that move while settling are rejected. Pushes end at the
target's centre shifted by an offset within its size, in a random horizontal
direction, and accumulate; when an object leaves the table or topples, the next push
starts from a fresh scene. Every scene's randomness derives from (seed, scene index).
"""

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import shapely

from perception.pose import Pose
from perception.primitives import Box
from perception.rotations import quat_from_yaw
from perception.scene import Scene, SceneObject, Table
from prediction.push.simulate import PushSimulator
from prediction.push.trajectory import PushAction
from robot.settle import REST, settle


@dataclass(frozen=True)
class DatagenConfig:
    """Ranges of the random scenes and pushes (all uniform)."""

    max_objects: int = 5
    min_objects: int = 1
    region_size_m: tuple[float, float] = (1.0, 1.0)
    region_center_m: tuple[float, float] = (0.75, 0.0)
    table_size_m: tuple[float, float, float] = (1.6, 1.6, 0.04)
    table_top_z_m: float = 0.85
    extent_range_m: tuple[float, float] = (0.05, 0.20)
    mass_range_kg: tuple[float, float] = (0.1, 1.0)
    friction_range: tuple[float, float] = (0.3, 1.0)
    min_gap_m: float = 0.005
    """Least distance between footprints at the start."""
    placement_tries: int = 100
    stable_tolerance_m: float = 0.005
    """A new scene whose objects move more than this while settling is rejected."""
    topple_tilt_rad: float = 0.35
    """An object whose z axis tilts more than this (20°) has toppled: the scene is reset."""


DATAGEN = DatagenConfig()


def scene_rng(seed: int, scene_index: int) -> np.random.Generator:
    """The generator of one scene: independent of how scenes are cut into shards."""
    return np.random.default_rng(np.random.SeedSequence(entropy=seed, spawn_key=(scene_index,)))


def sample_scene(
    rng: np.random.Generator, config: DatagenConfig = DATAGEN, n_objects: int | None = None
) -> Scene:
    """A random non-overlapping arrangement of upright boxes (not yet settled)."""
    table = Table(config.table_size_m, config.table_top_z_m, config.region_center_m)
    count = int(rng.integers(config.min_objects, config.max_objects + 1)) \
        if n_objects is None else n_objects
    while True:
        objects: list[SceneObject] = []
        for i in range(count):
            for _ in range(config.placement_tries):
                candidate = _random_box(rng, config, f"box_{i}")
                footprint = candidate.footprint()
                if all(footprint.distance(o.footprint()) >= config.min_gap_m for o in objects):
                    objects.append(candidate)
                    break
            else:
                break
        if len(objects) == count:
            return Scene(table, tuple(objects))


def _random_box(rng: np.random.Generator, config: DatagenConfig, name: str) -> SceneObject:
    size = tuple(float(s) for s in rng.uniform(*config.extent_range_m, size=3))
    (cx, cy), (rx, ry) = config.region_center_m, config.region_size_m
    x, y = rng.uniform([cx - rx / 2, cy - ry / 2], [cx + rx / 2, cy + ry / 2])
    z = config.table_top_z_m + size[2] / 2
    return SceneObject(
        name=name, primitive=Box(size),
        pose=Pose([x, y, z], quat_from_yaw(rng.uniform(-np.pi, np.pi))),
        mass_kg=float(rng.uniform(*config.mass_range_kg)),
        friction=float(rng.uniform(*config.friction_range)),
        rgba=(*rng.uniform(0.2, 0.9, size=3), 1.0),
    )


def sample_push(rng: np.random.Generator, scene: Scene) -> PushAction:
    """A push ending at a random object's centre shifted by an offset within its size."""
    target = scene.objects[int(rng.integers(len(scene.objects)))]
    size = np.asarray(target.primitive.to_size_list()) if isinstance(target.primitive, Box) \
        else np.full(3, 2 * target.primitive.bounding_radius_m)
    offset_local = rng.uniform(-size / 2, size / 2)
    end = target.pose.position_m + target.pose.rotation @ offset_local
    angle = rng.uniform(-np.pi, np.pi)
    return PushAction([np.cos(angle), np.sin(angle), 0.0], end)


def _settled_stable_simulator(rng: np.random.Generator, config: DatagenConfig) -> PushSimulator:
    while True:
        scene = sample_scene(rng, config)
        simulator = PushSimulator(scene)
        before = simulator.object_qpos()
        result = settle(simulator.world, simulator.data, REST)
        moved = np.linalg.norm(simulator.object_qpos()[:, :3] - before[:, :3], axis=1)
        if result.at_rest and np.all(moved < config.stable_tolerance_m):
            return simulator


def scene_broken(scene: Scene, config: DatagenConfig = DATAGEN) -> bool:
    """Whether an object left the table top or toppled."""
    top = scene.table.top_polygon()
    for obj in scene.objects:
        x, y, _ = obj.pose.position_m
        if not top.contains(shapely.Point(x, y)) or obj.bottom_z_m < scene.table.top_z_m - 0.01:
            return True
        if np.arccos(np.clip(abs(obj.pose.rotation[2, 2]), 0.0, 1.0)) > config.topple_tilt_rad:
            return True
    return False


@dataclass(frozen=True)
class PushRecord:
    """One push: the scene before, the action, the poses after (all in scene order)."""

    scene_index: int
    push_index: int
    table_top_z_m: float
    size_m: np.ndarray
    """Box extents, shape (N, 3)."""
    mass_kg: np.ndarray
    friction: np.ndarray
    qpos_before: np.ndarray
    """Shape (N, 7): position and quaternion [w, x, y, z]."""
    direction: np.ndarray
    end_m: np.ndarray
    qpos_after: np.ndarray
    settled: bool
    reset_after: bool
    """The push broke the scene (object off the table or toppled); the next one starts anew."""


def scene_pushes(
    seed: int, scene_index: int, pushes: int, config: DatagenConfig = DATAGEN
) -> Iterator[PushRecord]:
    """The `pushes` records of scene `scene_index`: deterministic in (seed, scene_index)."""
    rng = scene_rng(seed, scene_index)
    simulator = _settled_stable_simulator(rng, config)
    for push_index in range(pushes):
        scene = simulator.scene
        action = sample_push(rng, scene)
        before = simulator.object_qpos()
        outcome = simulator.push(action)
        broken = scene_broken(simulator.scene, config) or not outcome.settled
        yield PushRecord(
            scene_index=scene_index, push_index=push_index,
            table_top_z_m=scene.table.top_z_m,
            size_m=np.array([o.primitive.to_size_list() for o in scene.objects]),
            mass_kg=np.array([o.mass_kg for o in scene.objects]),
            friction=np.array([o.friction for o in scene.objects]),
            qpos_before=before, direction=action.direction.copy(), end_m=action.end_m.copy(),
            qpos_after=outcome.qpos_after, settled=outcome.settled, reset_after=broken,
        )
        if broken and push_index + 1 < pushes:
            simulator = _settled_stable_simulator(rng, config)
