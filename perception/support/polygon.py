"""Support polygon analysis (thesis §3.3.1, Algorithm 2): potential top-down support.

For B acting on A, A's footprint P_A is intersected with the footprints of the objects A acts
on (its supporters below, the table included); the support polygon P_s is the convex hull of
those intersections and r_s = area(P_s) / area(P_A). Below r_s,min, A may be held by B from
above, and a top-down edge (B, A) is added, unless A's centre of mass lies inside P_s by
`SupportParameters.centre_of_mass_margin_m` (a named deviation from the thesis, see there;
None keeps Algorithm 2 as printed).
"""

import numpy as np
import shapely
import shapely.ops
from shapely.geometry import Polygon

from perception.support.act import ACT_EDGE, NO_EDGE, TOP_DOWN_EDGE
from perception.support.samples import SceneSamples


def support_area_ratio(footprint: Polygon, supporter_footprints: list[Polygon]) -> float:
    """r_s of one object: hull of its footprint's overlaps with its supporters', over its area."""
    if footprint.area <= 0.0 or not supporter_footprints:
        return 0.0
    overlaps = shapely.intersection(footprint, np.asarray(supporter_footprints, dtype=object))
    hull = shapely.convex_hull(shapely.geometrycollections(list(overlaps)))
    return float(min(1.0, hull.area / footprint.area))


def stands_by_itself(support_polygons: np.ndarray, centres_xy_m: np.ndarray,
                     margin_m: float) -> np.ndarray:
    """Whether each centre of mass (K, 2) lies inside its support polygon (K,) by at least
    `margin_m`: the object is statically stable without anything on top of it. Empty or
    degenerate polygons (a point or segment of contact) hold no centre."""
    points = shapely.points(np.asarray(centres_xy_m, dtype=float).reshape(-1, 2))
    polygons = np.asarray(support_polygons, dtype=object)
    inside = shapely.contains(polygons, points) & (shapely.area(polygons) > 0.0)
    depth = shapely.distance(shapely.boundary(polygons), points)
    return inside & (depth >= margin_m)


def holds_from_above(support_polygon, centre_xy_m: np.ndarray, load_xy_m: np.ndarray) -> bool:
    """Whether a load pressing down at `load_xy_m` keeps an object with its centre of mass
    at `centre_xy_m` (outside its support polygon) from tipping: the load lies beyond the
    tipping line, the line through the polygon's point nearest to the centre, normal to the
    way from that point to the centre. An empty polygon (no supporter) has no tipping line:
    every load may hold the object."""
    if support_polygon.is_empty:
        return True
    nearest = np.asarray(shapely.ops.nearest_points(support_polygon,
                                                   shapely.Point(centre_xy_m))[0].coords[0])
    outward = np.asarray(centre_xy_m) - nearest
    return float(np.dot(np.asarray(load_xy_m) - nearest, outward)) < 0.0


def add_top_down_support(
    kinds: np.ndarray, samples: SceneSamples, area_ratio_min: float,
    centre_of_mass_margin_m: float | None = None, holders_beyond_tipping_line: bool = False,
) -> np.ndarray:
    """Kinds (m, N, N) with Algorithm 2's top-down edges added; the input is not changed.
    With `centre_of_mass_margin_m`, objects whose centre lies that deep inside their support
    polygon get none (see `SupportParameters.centre_of_mass_margin_m`; None: as printed).

    Batched over samples: footprints are made only for objects that are acted on (and their
    supporters), the intersections, hulls and areas in vectorized shapely calls.
    """
    kinds = kinds.copy()
    acted_on = (kinds[:, 1:, 1:] == ACT_EDGE).any(axis=2)  # (m, n): some object acts on it
    cases = np.argwhere(acted_on)  # rows (k, i) with object i = node i + 1
    if len(cases) == 0:
        return kinds
    footprints: dict[tuple[int, int], Polygon] = {}

    def footprint(k: int, node: int) -> Polygon:
        if (k, node) not in footprints:
            if node == 0:
                footprints[(k, node)] = samples.table.top_polygon()
            else:
                posed = samples.geometry[node - 1][k]
                footprints[(k, node)] = posed.primitive.footprint(posed.pose)
        return footprints[(k, node)]

    own, other, group = [], [], []
    for case, (k, i) in enumerate(cases):
        for c in np.flatnonzero(kinds[k, :, i + 1] == ACT_EDGE):
            own.append(footprint(k, i + 1))
            other.append(footprint(k, int(c)))
            group.append(case)
    ratios = np.zeros(len(cases))
    stable = np.zeros(len(cases), dtype=bool)
    polygons = np.full(len(cases), None, dtype=object)
    if group:
        overlaps = shapely.intersection(
            np.asarray(own, dtype=object), np.asarray(other, dtype=object)
        )
        supported_cases, rank = np.unique(np.asarray(group), return_inverse=True)
        collections = shapely.geometrycollections(overlaps, indices=rank)
        hulls = shapely.convex_hull(collections)
        hull_area = shapely.area(hulls)
        own_area = np.array([footprint(int(k), int(i) + 1).area for k, i in cases[supported_cases]])
        polygons[supported_cases] = hulls
        ratios[supported_cases] = np.divide(
            hull_area, own_area, out=np.zeros_like(hull_area), where=own_area > 0
        )
        if centre_of_mass_margin_m is not None:
            centres = np.array([samples.geometry[int(i)][int(k)].pose.position_m[:2]
                                for k, i in cases[supported_cases]])
            stable[supported_cases] = stands_by_itself(hulls, centres, centre_of_mass_margin_m)
    for case, ((k, i), ratio, by_itself) in enumerate(zip(cases, ratios, stable, strict=True)):
        if ratio < area_ratio_min and not by_itself:
            actors = np.flatnonzero(kinds[k, i + 1, :] == ACT_EDGE)
            actors = actors[(actors > 0) & (kinds[k, actors, i + 1] == NO_EDGE)]
            if holders_beyond_tipping_line and polygons[case] is not None and len(actors):
                centre = samples.geometry[int(i)][int(k)].pose.position_m[:2]
                loads = [shapely.centroid(footprint(k, i + 1).intersection(footprint(k, int(b))))
                         for b in actors]
                holding = np.array([load.is_empty or holds_from_above(
                    polygons[case], centre, np.asarray(load.coords[0])) for load in loads])
                if holding.any():  # none holding: geometry is off; keep every candidate
                    actors = actors[holding]
            kinds[k, actors, i + 1] = TOP_DOWN_EDGE
    return kinds
