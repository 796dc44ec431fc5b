"""Random single-view table-top scenes: boxes, upright cylinders and spheres of household
sizes standing on the table in front of the robot, some placed touching another object."""

from dataclasses import dataclass

import mujoco
import numpy as np
from shapely.geometry import Polygon

from perception.errors import InputError
from perception.pose import Pose
from perception.primitives import Box, Cylinder, Primitive, Sphere
from perception.rotations import quat_from_yaw
from perception.scene import Scene, SceneObject, Table
from robot.world import World

BENCHMARK_TABLE = Table(size_m=(1.2, 1.6, 0.04), top_z_m=0.85, center_xy_m=(0.75, 0.0))
"""The table of `scenarios/default.yaml`."""


@dataclass(frozen=True)
class SceneGeneratorConfig:
    """Where and what to place. Sizes in m; box extents are drawn per axis."""

    area_x_m: tuple[float, float] = (0.50, 0.95)
    area_y_m: tuple[float, float] = (-0.30, 0.30)
    """Object centres lie in this table region in front of the head camera."""
    box_size_m: tuple[tuple[float, float, float], tuple[float, float, float]] = (
        (0.05, 0.05, 0.04), (0.20, 0.16, 0.22))
    """Smallest and largest extents along x, y, z (tea box to cereal box)."""
    cylinder_radius_m: tuple[float, float] = (0.025, 0.06)
    cylinder_height_m: tuple[float, float] = (0.06, 0.22)
    """Cans, cups and bottles."""
    sphere_radius_m: tuple[float, float] = (0.03, 0.07)
    """Fruit and balls."""
    mass_kg: tuple[float, float] = (0.1, 0.5)
    touching_probability: float = 0.4
    """Chance that an object (after the first) is placed touching an earlier one."""
    touch_gap_m: float = 0.001
    """Footprint gap of a touching placement (closed by settling)."""
    min_gap_m: float = 0.015
    """Footprint gap between objects placed apart."""
    attempts: int = 200

    def __post_init__(self) -> None:
        if not 0.0 <= self.touching_probability <= 1.0 or self.attempts < 1 \
                or self.min_gap_m < 0.0 or self.touch_gap_m < 0.0:
            raise InputError(f"SceneGeneratorConfig: invalid values {self}")


def _random_primitive(rng: np.random.Generator, config: SceneGeneratorConfig) -> Primitive:
    kind = rng.integers(3)
    if kind == 0:
        low, high = config.box_size_m
        size = rng.uniform(low, high)
        return Box(size_m=(float(size[0]), float(size[1]), float(size[2])))
    if kind == 1:
        return Cylinder(radius_m=float(rng.uniform(*config.cylinder_radius_m)),
                        height_m=float(rng.uniform(*config.cylinder_height_m)))
    return Sphere(radius_m=float(rng.uniform(*config.sphere_radius_m)))


def _standing(primitive: Primitive, x: float, y: float, yaw: float, table: Table) -> Pose:
    quat = quat_from_yaw(yaw)
    lift = primitive.half_height_m(Pose(np.zeros(3), quat).rotation)
    return Pose(np.array([x, y, table.top_z_m + lift]), quat)


def _touching_position(
    primitive: Primitive, yaw: float, anchor: SceneObject, angle: float, table: Table,
    gap_m: float,
) -> Pose:
    """The pose along direction `angle` from `anchor` whose footprint is `gap_m` from the
    anchor's (bisection on the centre distance)."""
    direction = np.array([np.cos(angle), np.sin(angle)])
    centre = anchor.pose.position_m[:2]
    anchor_footprint = anchor.footprint()
    low, high = 0.0, anchor.primitive.bounding_radius_m + primitive.bounding_radius_m + 0.05
    for _ in range(30):
        middle = 0.5 * (low + high)
        x, y = centre + middle * direction
        distance = primitive.footprint(_standing(primitive, x, y, yaw, table)).distance(
            anchor_footprint)
        low, high = (middle, high) if distance < gap_m else (low, middle)
    x, y = centre + high * direction
    return _standing(primitive, x, y, yaw, table)


def generate_scene(
    n_objects: int, rng: np.random.Generator, config: SceneGeneratorConfig = SceneGeneratorConfig(),
    table: Table = BENCHMARK_TABLE,
) -> Scene:
    """`n_objects` random objects standing apart or touching on the table (not yet
    settled); raises InputError when they do not fit in `config.attempts` tries each."""
    if n_objects < 0:
        raise InputError(f"generate_scene: n_objects must be >= 0, got {n_objects}")
    objects: list[SceneObject] = []
    footprints: list[Polygon] = []
    for k in range(n_objects):
        for _ in range(config.attempts):
            primitive = _random_primitive(rng, config)
            yaw = float(rng.uniform(-np.pi, np.pi)) if primitive.shape == "box" else 0.0
            touching = bool(objects) and rng.random() < config.touching_probability
            if touching:
                anchor = objects[int(rng.integers(len(objects)))]
                pose = _touching_position(primitive, yaw, anchor, float(rng.uniform(0, 2 * np.pi)),
                                          table, config.touch_gap_m)
            else:
                pose = _standing(primitive, float(rng.uniform(*config.area_x_m)),
                                 float(rng.uniform(*config.area_y_m)), yaw, table)
            x, y = pose.position_m[:2]
            inside = (config.area_x_m[0] <= x <= config.area_x_m[1]
                      and config.area_y_m[0] <= y <= config.area_y_m[1])
            footprint = primitive.footprint(pose)
            clear = config.touch_gap_m / 2 if touching else config.min_gap_m
            if inside and all(footprint.distance(other) >= clear for other in footprints):
                break
        else:
            raise InputError(f"generate_scene: no room for object {k + 1} of {n_objects} in "
                             f"{config.attempts} attempts")
        objects.append(SceneObject(
            name=f"{primitive.shape}_{k}", primitive=primitive, pose=pose,
            mass_kg=float(rng.uniform(*config.mass_kg)),
        ))
        footprints.append(footprint)
    return Scene(table, tuple(objects))


def touching_pairs(world: World, data: mujoco.MjData, tolerance_m: float = 0.002) -> set[
        frozenset[str]]:
    """Pairs of objects whose surfaces are within `tolerance_m` (MuJoCo's geom distance)."""
    model = world.model
    names = world.scene.names
    geoms = [model.geom(name).id for name in names]
    fromto = np.zeros(6)
    pairs = set()
    for i, first in enumerate(geoms):
        for j in range(i + 1, len(geoms)):
            distance = mujoco.mj_geomDistance(model, data, first, geoms[j], tolerance_m, fromto)
            if distance < tolerance_m:
                pairs.add(frozenset((names[i], names[j])))
    return pairs
