"""World-model types: the table and the objects on it."""

import dataclasses
from dataclasses import dataclass, field

import numpy as np
from shapely.geometry import Polygon, box

from perception.pose import Pose
from perception.primitives import Primitive

TABLE = "table"
"""Name of the table in support graphs and PDDL problems."""

DEFAULT_FRICTION = 0.6
"""Sliding friction of objects whose scenario gives none (cardboard on wood)."""


@dataclass(frozen=True)
class Table:
    """A horizontal, static table top."""

    size_m: tuple[float, float, float]
    """Full extents along world x, y and the top's thickness."""
    top_z_m: float
    center_xy_m: tuple[float, float]

    def top_polygon(self) -> Polygon:
        (cx, cy), (sx, sy, _) = self.center_xy_m, self.size_m
        return box(cx - sx / 2, cy - sy / 2, cx + sx / 2, cy + sy / 2)


@dataclass(frozen=True)
class SceneObject:
    """A rigid object: geometry, pose and physical properties."""

    name: str
    primitive: Primitive
    pose: Pose
    mass_kg: float
    friction: float = DEFAULT_FRICTION
    com_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Centre of mass in the object frame."""
    rgba: tuple[float, float, float, float] = (0.6, 0.6, 0.6, 1.0)

    def with_pose(self, pose: Pose) -> "SceneObject":
        return dataclasses.replace(self, pose=pose)

    @property
    def bottom_z_m(self) -> float:
        return float(self.pose.position_m[2] - self.primitive.half_height_m(self.pose.rotation))

    @property
    def top_z_m(self) -> float:
        return float(self.pose.position_m[2] + self.primitive.half_height_m(self.pose.rotation))

    def footprint(self) -> Polygon:
        """The ground projection (computed once: refinement asks for it many times)."""
        cached = self.__dict__.get("_footprint")
        if cached is None:
            cached = self.primitive.footprint(self.pose)
            object.__setattr__(self, "_footprint", cached)  # frozen: a cache, not state
        return cached


@dataclass(frozen=True)
class Scene:
    """A table with objects on it."""

    table: Table
    objects: tuple[SceneObject, ...] = field(default_factory=tuple)

    @property
    def names(self) -> list[str]:
        return [obj.name for obj in self.objects]

    def object(self, name: str) -> SceneObject:
        for obj in self.objects:
            if obj.name == name:
                return obj
        raise KeyError(f"no object named {name!r}; objects: {self.names}")

    def with_poses(self, poses: dict[str, Pose]) -> "Scene":
        """The same scene with some objects moved."""
        objects = tuple(
            obj.with_pose(poses[obj.name]) if obj.name in poses else obj for obj in self.objects
        )
        return Scene(self.table, objects)

    def positions_m(self) -> np.ndarray:
        """Object centres, shape (N, 3)."""
        return np.array([obj.pose.position_m for obj in self.objects]).reshape(-1, 3)
