"""Placing household objects on a table: the moves the scene groups are built from.

Every object stands upright (yaw only). A move places one object relative to the layout:
free on the table, near another (a few mm apart), beside another (touching side by side),
on top of another, as a plank overhanging its supporter, or as a weight on a plank. A move
returns None when it finds no spot without overlap; physics (settling) decides later
whether the layout is stable.
"""

from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import Polygon

from perception.pose import Pose
from perception.primitives import Primitive, primitive_from_size
from perception.rotations import quat_from_yaw
from perception.scene import Scene, SceneObject, Table
from planner.evaluation.support_benchmark.catalogue import ObjectDraw

CONTACT_GAP_M = 0.0005
"""Objects meant to touch are placed this far apart (they touch once settled)."""
CLEARANCE_M = 0.003
"""Least footprint distance to every object the move does not mean to touch."""
MAX_TOP_Z_ABOVE_TABLE_M = 0.45
"""Towers stay below this, within a humanoid's view and reach."""
TRIES = 40
BIGGER_ON_SMALLER = 1.3
"""Stacks put an object on a support at most this much larger in footprint (planks aside)."""


def _footprint_area(draw: ObjectDraw) -> float:
    hx, hy = draw.half_extents_xy_m
    return 4.0 * hx * hy if draw.shape == "box" else float(np.pi * hx * hx)


@dataclass(frozen=True)
class Placed:
    """An object of the layout: its draw, centre and heading."""

    name: str
    draw: ObjectDraw
    center_m: tuple[float, float, float]
    yaw_rad: float
    on_table: bool

    @property
    def primitive(self) -> Primitive:
        return primitive_from_size(self.draw.shape, list(self.draw.size_m))

    @property
    def pose(self) -> Pose:
        return Pose(np.asarray(self.center_m), quat_from_yaw(self.yaw_rad))

    @property
    def bottom_z_m(self) -> float:
        return self.center_m[2] - self.draw.height_m / 2.0

    @property
    def top_z_m(self) -> float:
        return self.center_m[2] + self.draw.height_m / 2.0

    def footprint(self) -> Polygon:
        return self.primitive.footprint(self.pose)

    def axes_xy(self) -> np.ndarray:
        """The object's x and y axes in the world, rows of shape (2, 2)."""
        c, s = np.cos(self.yaw_rad), np.sin(self.yaw_rad)
        return np.array([[c, s], [-s, c]])

    def to_scene_object(self) -> SceneObject:
        return SceneObject(self.name, self.primitive, self.pose, self.draw.mass_kg,
                           self.draw.friction)


@dataclass
class Layout:
    """Objects placed so far on `table`, within the rectangle `region` (x0, y0, x1, y1)."""

    table: Table
    region: tuple[float, float, float, float]
    rng: np.random.Generator
    objects: list[Placed] = field(default_factory=list)

    def scene(self) -> Scene:
        return Scene(self.table, tuple(p.to_scene_object() for p in self.objects))

    def name_for(self, draw: ObjectDraw) -> str:
        return f"{draw.kind}_{len(self.objects)}"

    def _fits(self, candidate: Placed, partners: tuple[Placed, ...] = ()) -> bool:
        """Inside the region and the table, below the height limit, clear of all but
        `partners` (the objects it is meant to touch or rest on)."""
        x0, y0, x1, y1 = self.region
        x, y, _ = candidate.center_m
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            return False
        if candidate.top_z_m > self.table.top_z_m + MAX_TOP_Z_ABOVE_TABLE_M:
            return False
        footprint = candidate.footprint()
        if not self.table.top_polygon().buffer(-0.02).contains(footprint):
            return False
        for other in self.objects:
            if any(other is partner for partner in partners):
                continue
            overlap_z = min(candidate.top_z_m, other.top_z_m) - max(candidate.bottom_z_m,
                                                                    other.bottom_z_m)
            if overlap_z > -CLEARANCE_M and footprint.distance(other.footprint()) < CLEARANCE_M:
                return False
        return True

    def _add(self, candidate: Placed) -> Placed:
        self.objects.append(candidate)
        return candidate

    def _on_table(self, draw: ObjectDraw, x: float, y: float, yaw: float) -> Placed:
        z = self.table.top_z_m + draw.height_m / 2.0 + CONTACT_GAP_M
        return Placed(self.name_for(draw), draw, (float(x), float(y), z), float(yaw), True)

    def free(self, draw: ObjectDraw, clearance_m: float = 0.03,
             region: tuple[float, float, float, float] | None = None) -> Placed | None:
        """On the table at a random spot, at least `clearance_m` from every other object."""
        x0, y0, x1, y1 = region or self.region
        for _ in range(TRIES):
            x, y = self.rng.uniform([x0, y0], [x1, y1])
            candidate = self._on_table(draw, x, y, self.rng.uniform(-np.pi, np.pi))
            footprint = candidate.footprint()
            if self._fits(candidate) and all(
                footprint.distance(o.footprint()) >= clearance_m for o in self.objects
            ):
                return self._add(candidate)
        return None

    def _slide(self, anchor: Placed, draw: ObjectDraw, yaw: float, start_xy: np.ndarray,
               direction: np.ndarray, gap_m: float) -> Placed:
        """`draw` on the table, moved from `start_xy` along `direction` until its footprint is
        `gap_m` from the anchor's (bisection: the distance grows once the two part)."""
        anchor_fp = anchor.footprint()
        low, high = 0.0, 1.0  # 1 m apart, any two household objects are apart
        for _ in range(40):
            middle = (low + high) / 2.0
            x, y = start_xy + middle * direction
            if self._on_table(draw, x, y, yaw).footprint().distance(anchor_fp) >= gap_m:
                high = middle
            else:
                low = middle
        x, y = start_xy + high * direction
        return self._on_table(draw, x, y, yaw)

    def beside(self, draw: ObjectDraw, anchor: Placed, gap_m: float = CONTACT_GAP_M,
               aligned_probability: float = 0.7) -> Placed | None:
        """On the table touching the anchor's side (or `gap_m` away): mostly face to face,
        sometimes at an angle (an edge or corner against a face)."""
        if not anchor.on_table:
            return None
        for _ in range(TRIES):
            if self.rng.random() < aligned_probability:
                axes = anchor.axes_xy()
                axis = int(self.rng.integers(2))
                sign = self.rng.choice([-1.0, 1.0])
                direction = sign * axes[axis]
                tangent = axes[1 - axis]
                half_face = anchor.draw.half_extents_xy_m[1 - axis]
                offset = self.rng.uniform(-0.8, 0.8) * half_face
                start = np.asarray(anchor.center_m[:2]) + offset * tangent
                yaw = anchor.yaw_rad + self.rng.integers(4) * np.pi / 2
            else:
                angle = self.rng.uniform(-np.pi, np.pi)
                direction = np.array([np.cos(angle), np.sin(angle)])
                start = np.asarray(anchor.center_m[:2])
                yaw = self.rng.uniform(-np.pi, np.pi)
            candidate = self._slide(anchor, draw, yaw, start, direction, gap_m)
            if self._fits(candidate, (anchor,)):
                return self._add(candidate)
        return None

    def near(self, draw: ObjectDraw, anchor: Placed,
             gap_range_m: tuple[float, float] = (0.004, 0.03)) -> Placed | None:
        """On the table close to the anchor without touching it (clutter)."""
        return self.beside(draw, anchor, float(self.rng.uniform(*gap_range_m)),
                           aligned_probability=0.5)

    def _on_top(self, draw: ObjectDraw, support: Placed, local_xy: np.ndarray,
                yaw: float) -> Placed:
        center_xy = np.asarray(support.center_m[:2]) + local_xy @ support.axes_xy()
        z = support.top_z_m + draw.height_m / 2.0 + CONTACT_GAP_M
        return Placed(self.name_for(draw), draw, (float(center_xy[0]), float(center_xy[1]), z),
                      float(yaw), False)

    def on(self, draw: ObjectDraw, support: Placed, spread: float = 0.7) -> Placed | None:
        """On top of `support`, its centre within `spread` of the support's half extents; the
        object's footprint is at most `BIGGER_ON_SMALLER` times the support's."""
        hx, hy = support.draw.half_extents_xy_m
        if _footprint_area(draw) > BIGGER_ON_SMALLER * _footprint_area(support.draw):
            return None
        for _ in range(TRIES):
            if support.draw.shape == "cylinder":
                radius = hx * spread * np.sqrt(self.rng.random())
                angle = self.rng.uniform(-np.pi, np.pi)
                local = radius * np.array([np.cos(angle), np.sin(angle)])
            else:
                local = self.rng.uniform(-spread, spread, size=2) * [hx, hy]
            if self.rng.random() < 0.6:
                yaw = support.yaw_rad + self.rng.integers(4) * np.pi / 2 + self.rng.normal(0, 0.05)
            else:
                yaw = self.rng.uniform(-np.pi, np.pi)
            candidate = self._on_top(draw, support, local, yaw)
            if self._fits(candidate, (support,)):
                return self._add(candidate)
        return None

    def plank(self, draw: ObjectDraw, support: Placed,
              overhang_range: tuple[float, float] = (0.25, 0.7)) -> Placed | None:
        """A flat box on a box `support`, its long axis along one of the support's axes and a
        random fraction of its length past the support's edge (thesis Fig. 3.7b)."""
        if support.draw.shape != "box":
            return None
        half_length = draw.size_m[0] / 2.0
        for _ in range(TRIES):
            axis = int(self.rng.integers(2))
            sign = float(self.rng.choice([-1.0, 1.0]))
            overhang = self.rng.uniform(*overhang_range) * 2.0 * half_length
            along = sign * (support.draw.half_extents_xy_m[axis] + half_length - overhang)
            across = self.rng.uniform(-0.3, 0.3) * support.draw.half_extents_xy_m[1 - axis]
            local = np.zeros(2)
            local[axis], local[1 - axis] = along, across
            yaw = support.yaw_rad + (np.pi / 2 if axis == 1 else 0.0)
            candidate = self._on_top(draw, support, local, yaw)
            if self._fits(candidate, (support,)):
                return self._add(candidate)
        return None

    def weight(self, draw: ObjectDraw, plank: Placed, support: Placed) -> Placed | None:
        """On `plank` where it lies on `support`: holds an overhanging plank down from above."""
        overlap = plank.footprint().intersection(support.footprint())
        if overlap.is_empty or overlap.area <= 0.0:
            return None
        hx, hy = draw.half_extents_xy_m
        inner = overlap.buffer(-0.5 * min(hx, hy))
        region = inner if not inner.is_empty else overlap
        x0, y0, x1, y1 = region.bounds
        for _ in range(TRIES):
            x, y = self.rng.uniform([x0, y0], [x1, y1])
            if not region.contains(shapely.Point(x, y)):
                continue
            yaw = plank.yaw_rad + self.rng.integers(2) * np.pi / 2
            z = plank.top_z_m + draw.height_m / 2.0 + CONTACT_GAP_M
            candidate = Placed(self.name_for(draw), draw, (float(x), float(y), z), float(yaw),
                               False)
            if self._fits(candidate, (plank,)):
                return self._add(candidate)
        return None
