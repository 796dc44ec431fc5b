"""Where the robot puts down what it clears off the pile: rectangular place regions on the
table, and free spots in them for a held object.

A scenario names its regions (`task.place_regions`); clear-table scenarios without them
get one strip at each side of the table (`default_place_regions`), where both robots'
arms reach, and each arm puts down on its own side. A spot is free when the held
object's footprint there, grown by `SPOT_MARGIN_M`, lies inside the region and meets no
perceived object and nothing the robot put down before.
"""

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import shapely
import shapely.affinity

from perception.scene import Scene, SceneObject, Table

__all__ = ["PlaceRegion", "default_place_regions", "free_spots", "in_place_region",
           "placed_footprint"]

SPOT_MARGIN_M = 0.03
"""Clearance around a put-down object's footprint: room for the fingers beside it."""
SPOT_SPACING_M = 0.03


@dataclass(frozen=True)
class PlaceRegion:
    center_xy_m: tuple[float, float]
    size_xy_m: tuple[float, float]

    def polygon(self) -> shapely.Polygon:
        (cx, cy), (sx, sy) = self.center_xy_m, self.size_xy_m
        return shapely.box(cx - sx / 2, cy - sy / 2, cx + sx / 2, cy + sy / 2)

    def to_json(self) -> dict:
        return {"center": list(self.center_xy_m), "size": list(self.size_xy_m)}


def default_place_regions(table: Table) -> tuple[PlaceRegion, ...]:
    """A 50 x 40 cm strip at each side of the table (its robot-side edge 25 cm from the
    table's near edge), 30-70 cm left and right of its centre line, cut to the table."""
    (cx, cy), (sx, sy, _) = table.center_xy_m, table.size_m
    near = cx - sx / 2
    x0, x1 = near + 0.25, min(near + 0.75, cx + sx / 2 - 0.02)
    regions = []
    for sign in (1.0, -1.0):
        y0, y1 = sorted((cy + sign * 0.30, cy + sign * min(0.70, sy / 2 - 0.02)))
        if x1 - x0 > 0.05 and y1 - y0 > 0.05:
            regions.append(PlaceRegion(((x0 + x1) / 2, (y0 + y1) / 2), (x1 - x0, y1 - y0)))
    return tuple(regions)


def in_place_region(obj: SceneObject, regions: Sequence[PlaceRegion]) -> bool:
    """Whether `obj`'s centre lies in one of `regions`."""
    point = shapely.Point(*obj.pose.position_m[:2])
    return any(region.polygon().covers(point) for region in regions)


def placed_footprint(held: SceneObject, spot_xy_m: Sequence[float],
                     turn_rad: float) -> shapely.Polygon:
    """`held`'s footprint turned by `turn_rad` about its centre and moved to `spot_xy_m`:
    where the robot put it, as it knows from its own motion."""
    centre = held.pose.position_m[:2]
    turned = shapely.affinity.rotate(held.footprint(), turn_rad, origin=tuple(centre),
                                     use_radians=True)
    return shapely.affinity.translate(turned, spot_xy_m[0] - centre[0], spot_xy_m[1] - centre[1])


def free_spots(held: SceneObject, regions: Sequence[PlaceRegion], scene: Scene,
               preferred_y_sign: float = 0.0, occupied: Sequence[shapely.Polygon] = (),
               sees: Callable[[np.ndarray], np.ndarray] | None = None,
               turns_rad: Sequence[float] = (0.0,),
               limit: int = 40) -> list[tuple[float, float, float]]:
    """Up to `limit` spots (x, y of the held object's centre, and a turn about the vertical
    it is put down with: each of `turns_rad` that fits, in that order) where its footprint
    (`held`'s as it hangs now, turned) lies in a region clear of `scene`'s objects and of
    `occupied` (what the robot put down before: a camera sees a put-down object's far side
    poorly). Only regions on the side of `preferred_y_sign`, where there are any (the arm
    does not reach across the table: what it carries would sweep what lies between); in
    a region, with `sees` (world points (N, 3) -> bool (N,), the
    robot's camera), the spots where the camera will see the object whole first; then in
    packing order, from the region's far corner at the table's centre line."""
    height = 2 * held.primitive.half_height_m(held.pose.rotation)
    others = [obj.footprint().buffer(SPOT_MARGIN_M) for obj in scene.objects]
    others += [footprint.buffer(SPOT_MARGIN_M) for footprint in occupied]
    ordered = sorted(regions, key=lambda r: -np.sign(r.center_xy_m[1]) * preferred_y_sign)
    own = [r for r in ordered if np.sign(r.center_xy_m[1]) == np.sign(preferred_y_sign)]
    if preferred_y_sign and own:
        ordered = own  # an arm reaching across the table would sweep what lies between
    spots = []
    for rank, region in enumerate(ordered):
        area = region.polygon()
        x0, y0, x1, y1 = area.bounds
        # packed from the far corner at the table's centre line: a row along the inner
        # edge, far to near, then the next row out; what comes later finds room together
        xs = np.arange(x0, x1 + 1e-9, SPOT_SPACING_M)[::-1]
        ys = sorted(np.arange(y0, y1 + 1e-9, SPOT_SPACING_M), key=abs)
        for x in xs:
            for y in ys:
                fitting = [placed_footprint(held, (x, y), turn) for turn in turns_rad]
                fitting = [(turn, placed) for turn, placed in zip(turns_rad, fitting,
                                                                  strict=True)
                           if _fits(placed, area, others)]
                for turn, placed in fitting:  # the arm may reach one turn and not another
                    seen = sees is None or bool(sees(_top_corners(placed, scene.table.top_z_m
                                                                  + height)).all())
                    spots.append((rank, not seen, float(x), float(y), float(turn)))

    spots.sort(key=lambda spot: spot[:2])  # stable: the packing order within a region
    return [(x, y, turn) for *_, x, y, turn in spots[:limit]]


def _fits(placed: shapely.Polygon, area: shapely.Polygon, others) -> bool:
    return area.contains(placed.buffer(SPOT_MARGIN_M / 2)) and \
        not any(placed.intersects(other) for other in others)


def _top_corners(footprint: shapely.Polygon, z_m: float) -> np.ndarray:
    corners = np.asarray(footprint.exterior.coords)[:, :2]
    return np.column_stack([corners, np.full(len(corners), z_m)])
