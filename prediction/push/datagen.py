"""Random push data (thesis §4.1.2): random scenes, pushes aimed at a target object.

A scene holds 1-5 objects (extents 0.05-0.20 m, varied mass and friction) with centres in a
1 m × 1 m region of a larger table, placed without overlap and settled; scenes that move
while settling are rejected. Pushes end at the target's centre shifted by an offset within
its size (and, where the profile says so, further along the push), in a random horizontal
direction, and accumulate; when an object leaves the table or topples, the next push starts
from a fresh scene. Every scene's randomness derives from (seed, scene index).

Two profiles (`PROFILES`): `boxes`, the thesis's upright boxes with uniform masses and
frictions (the shipped model's data), and `mixed` (issue 20): boxes and cylinders, upright
and lying, 2- and 3-level piles, masses and frictions drawn from the perception's priors
(`perception.physics_priors`), and pushes long enough that objects move as far as in the
thesis's data (Table 4.2: 8.45 cm on average).
"""

from collections.abc import Iterator
from dataclasses import dataclass, replace

import numpy as np
import shapely

from perception.physics_priors import PHYSICS_PRIORS
from perception.pose import Pose
from perception.primitives import Box, Cylinder, Primitive
from perception.rotations import quat_from_rotation, quat_from_yaw
from perception.scene import Scene, SceneObject, Table
from prediction.push.hand import ARMAR6_HAND, PADDLE_HAND, HandGeometry
from prediction.push.simulate import PushSimulator
from prediction.push.trajectory import PushAction
from robot.settle import REST, settle

SHAPE_KINDS = ("box", "cylinder")
"""The shape kinds of the data, by index (`PushRecord.shape_kind`); spheres are not drawn."""


@dataclass(frozen=True)
class DatagenConfig:
    """Ranges of the random scenes and pushes (all uniform unless said otherwise)."""

    max_objects: int = 5
    min_objects: int = 1
    region_size_m: tuple[float, float] = (1.0, 1.0)
    region_center_m: tuple[float, float] = (0.75, 0.0)
    table_size_m: tuple[float, float, float] = (1.6, 1.6, 0.04)
    table_top_z_m: float = 0.85
    extent_range_m: tuple[float, float] = (0.05, 0.20)
    """Box extents; a cylinder's diameter and height."""
    mass_range_kg: tuple[float, float] = (0.1, 1.0)
    friction_range: tuple[float, float] = (0.3, 1.0)
    min_gap_m: float = 0.005
    """Least distance between footprints at the start (of objects at overlapping heights)."""
    placement_tries: int = 100
    stable_tolerance_m: float = 0.005
    """A new scene whose objects move more than this while settling is rejected."""
    topple_tilt_rad: float = 0.35
    """An object whose axis tilts more than this (20°) from how it rested has toppled: the
    scene is reset (a lying cylinder may roll about its axis)."""
    cylinder_fraction: float = 0.0
    """Chance that an object is a cylinder rather than a box."""
    lying_fraction: float = 0.0
    """Chance that a cylinder on the table lies on its side (its axis horizontal)."""
    pile_probability: float = 0.0
    """Chance that an object after the first is put on top of an earlier one whose top is
    flat and free, up to `max_levels` levels."""
    max_levels: int = 3
    pile_offset_fraction: float = 0.3
    """An object on a pile has its centre within this fraction of its support's half
    extents from the support's centre."""
    physics_from_priors: bool = False
    """Masses from the density prior and the object's volume, frictions from the friction
    prior (`perception.physics_priors`), instead of `mass_range_kg` and `friction_range`."""
    overshoot_range_m: tuple[float, float] = (0.0, 0.0)
    """The endpoint moves this much further along the push (beyond the offset)."""
    hand: HandGeometry = ARMAR6_HAND
    """The pushing hand: the thesis's open ARMAR-6 hand, or the paddle the robot's push
    skill holds (`PADDLE_HAND`, what the planner's checks and the robot push with)."""
    reach_far: bool = False
    """The hand starts before the first object behind e however far it lies (as the
    planner's pushes do): needed once the endpoint may lie beyond the target."""


DATAGEN = DatagenConfig()
"""The `boxes` profile: the thesis's scenes (and the shipped model's data)."""

MIXED = replace(DATAGEN, cylinder_fraction=0.4, lying_fraction=0.3, pile_probability=0.3,
                physics_from_priors=True, overshoot_range_m=(0.05, 0.3), hand=PADDLE_HAND,
                reach_far=True)
"""The `mixed` profile (issue 20): shapes, piles, priors and longer pushes."""

PROFILES = {"boxes": DATAGEN, "mixed": MIXED}


def scene_rng(seed: int, scene_index: int) -> np.random.Generator:
    """The generator of one scene: independent of how scenes are cut into shards."""
    return np.random.default_rng(np.random.SeedSequence(entropy=seed, spawn_key=(scene_index,)))


def sample_scene(
    rng: np.random.Generator, config: DatagenConfig = DATAGEN, n_objects: int | None = None
) -> Scene:
    """A random non-overlapping arrangement (not yet settled)."""
    table = Table(config.table_size_m, config.table_top_z_m, config.region_center_m)
    count = int(rng.integers(config.min_objects, config.max_objects + 1)) \
        if n_objects is None else n_objects
    while True:
        objects: list[SceneObject] = []
        levels: dict[str, int] = {}
        carrying: set[str] = set()
        for i in range(count):
            for _ in range(config.placement_tries):
                support = _pile_support(rng, config, objects, levels, carrying)
                candidate = _random_object(rng, config, f"box_{i}", support)
                if _fits(candidate, objects, support, config):
                    objects.append(candidate)
                    levels[candidate.name] = 1 if support is None else levels[support.name] + 1
                    if support is not None:
                        carrying.add(support.name)
                    break
            else:
                break
        if len(objects) == count:
            return Scene(table, tuple(objects))


def _pile_support(rng: np.random.Generator, config: DatagenConfig, objects: list[SceneObject],
                  levels: dict[str, int], carrying: set[str]) -> SceneObject | None:
    """An earlier object to stack the next one on (one carrying nothing yet), or None for
    the table."""
    if config.pile_probability <= 0.0 or not objects or rng.random() >= config.pile_probability:
        return None
    free = [o for o in objects if _flat_top(o) and o.name not in carrying
            and levels[o.name] < config.max_levels]
    return free[int(rng.integers(len(free)))] if free else None


def _flat_top(obj: SceneObject) -> bool:
    """A box, or a cylinder standing upright: something can stand on it."""
    return isinstance(obj.primitive, Box) or abs(obj.pose.rotation[2, 2]) > 0.5


def _fits(candidate: SceneObject, objects: list[SceneObject], support: SceneObject | None,
          config: DatagenConfig) -> bool:
    """Whether `candidate` keeps `min_gap_m` from every object at overlapping heights."""
    low, high = candidate.bottom_z_m, candidate.top_z_m
    footprint = candidate.footprint()
    return all(footprint.distance(o.footprint()) >= config.min_gap_m for o in objects
               if o is not support and o.bottom_z_m < high - 1e-9 and low < o.top_z_m - 1e-9)


def _random_object(rng: np.random.Generator, config: DatagenConfig, name: str,
                   support: SceneObject | None) -> SceneObject:
    if config.cylinder_fraction <= 0.0:
        return _random_box(rng, config, name)
    cylinder = rng.random() < config.cylinder_fraction
    lying = cylinder and support is None and rng.random() < config.lying_fraction
    if cylinder:
        primitive: Primitive = Cylinder(float(rng.uniform(*config.extent_range_m)) / 2,
                                        float(rng.uniform(*config.extent_range_m)))
    else:
        primitive = Box(tuple(float(s) for s in rng.uniform(*config.extent_range_m, size=3)))
    yaw = rng.uniform(-np.pi, np.pi)
    rotation = _yaw_matrix(yaw) @ (_LYING if lying else np.eye(3))
    if support is None:
        (cx, cy), (rx, ry) = config.region_center_m, config.region_size_m
        xy = rng.uniform([cx - rx / 2, cy - ry / 2], [cx + rx / 2, cy + ry / 2])
        base_z = config.table_top_z_m
    else:
        half = np.asarray(support.primitive.bounding_size_m[:2]) / 2
        offset = rng.uniform(-1.0, 1.0, size=2) * config.pile_offset_fraction * half
        xy = support.pose.position_m[:2] + support.pose.rotation[:2, :2] @ offset
        base_z = support.top_z_m
    z = base_z + primitive.half_height_m(rotation)
    mass, friction = _physics(rng, config, primitive)
    return SceneObject(
        name=name, primitive=primitive,
        pose=Pose([xy[0], xy[1], z], quat_from_rotation(rotation)),
        mass_kg=mass, friction=friction, rgba=(*rng.uniform(0.2, 0.9, size=3), 1.0),
    )


_LYING = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
"""A quarter turn about x: the local z axis (a cylinder's) horizontal."""


def _yaw_matrix(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _physics(rng: np.random.Generator, config: DatagenConfig,
             primitive: Primitive) -> tuple[float, float]:
    if config.physics_from_priors:
        return (PHYSICS_PRIORS.sample_mass_kg(primitive, rng),
                PHYSICS_PRIORS.sample_friction(rng))
    return (float(rng.uniform(*config.mass_range_kg)),
            float(rng.uniform(*config.friction_range)))


def _random_box(rng: np.random.Generator, config: DatagenConfig, name: str) -> SceneObject:
    """The `boxes` profile's object (its draws in the order the shipped data were made)."""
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


def sample_push(rng: np.random.Generator, scene: Scene,
                config: DatagenConfig = DATAGEN) -> PushAction:
    """A push ending at a random object's centre shifted by an offset within its bounding
    box (and `config.overshoot_range_m` further along the push)."""
    target = scene.objects[int(rng.integers(len(scene.objects)))]
    size = np.asarray(target.primitive.bounding_size_m)
    offset_local = rng.uniform(-size / 2, size / 2)
    end = target.pose.position_m + target.pose.rotation @ offset_local
    angle = rng.uniform(-np.pi, np.pi)
    direction = np.array([np.cos(angle), np.sin(angle), 0.0])
    if config.overshoot_range_m[1] > 0.0:
        end = end + direction * rng.uniform(*config.overshoot_range_m)
    return PushAction(direction, end)


def _settled_stable_simulator(rng: np.random.Generator, config: DatagenConfig) -> PushSimulator:
    while True:
        scene = sample_scene(rng, config)
        simulator = PushSimulator(scene, hand=config.hand)
        simulator.reach_far = config.reach_far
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
        if _toppled(obj, config.topple_tilt_rad):
            return True
    return False


def _toppled(obj: SceneObject, tilt_rad: float) -> bool:
    """A box whose z axis tilts more than `tilt_rad`; a cylinder neither upright nor lying
    within `tilt_rad` (it may roll on its side)."""
    axis_z = min(abs(float(obj.pose.rotation[2, 2])), 1.0)
    upright = np.arccos(axis_z) <= tilt_rad
    if isinstance(obj.primitive, Cylinder):
        return not (upright or axis_z <= np.sin(tilt_rad))
    return not upright


@dataclass(frozen=True)
class PushRecord:
    """One push: the scene before, the action, the poses after (all in scene order)."""

    scene_index: int
    push_index: int
    table_top_z_m: float
    size_m: np.ndarray
    """Bounding-box extents in each object's frame, shape (N, 3)."""
    shape_kind: np.ndarray
    """Index into `SHAPE_KINDS` of each object, shape (N,)."""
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
        action = sample_push(rng, scene, config)
        before = simulator.object_qpos()
        outcome = simulator.push(action)
        broken = scene_broken(simulator.scene, config) or not outcome.settled
        yield PushRecord(
            scene_index=scene_index, push_index=push_index,
            table_top_z_m=scene.table.top_z_m,
            size_m=np.array([o.primitive.bounding_size_m for o in scene.objects]),
            shape_kind=np.array([SHAPE_KINDS.index(o.primitive.shape) for o in scene.objects],
                                dtype=np.int8),
            mass_kg=np.array([o.mass_kg for o in scene.objects]),
            friction=np.array([o.friction for o in scene.objects]),
            qpos_before=before, direction=action.direction.copy(), end_m=action.end_m.copy(),
            qpos_after=outcome.qpos_after, settled=outcome.settled, reset_after=broken,
        )
        if broken and push_index + 1 < pushes:
            simulator = _settled_stable_simulator(rng, config)
