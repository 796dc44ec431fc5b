"""Which segment is which object: colour and size matched to the user's descriptions.

A scenario names its objects in a user's words: a name, a shape, a colour and a nominal
size ("the red box, 12 cm wide"). The camera gives points with colours, grouped into
geometric segments. Every point votes for the description nearest in chromaticity (RGB
over its sum: shading scales a colour, it does not turn it), so a segment that holds two
touching objects of different colours is split, and fragments of one object (a box
seen in two pieces past its neighbour) are joined. Descriptions of the same colour are
told apart by the best assignment (`scipy.optimize.linear_sum_assignment`) of size, and
of where the object was last believed to be (object permanence). A segment that matches
no description is an unknown obstacle, which the planner still plans around.
"""

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linear_sum_assignment

__all__ = ["IDENTITY", "Identification", "IdentityParameters", "ObjectDescription",
           "chromaticity", "identify", "indistinguishable"]


@dataclass(frozen=True)
class ObjectDescription:
    """An object as the user describes it: nothing a camera could not check."""

    name: str
    shape: str
    rgb: tuple[float, float, float]
    nominal_size_m: tuple[float, float, float]
    """Bounding extents (x, y, z) in the object's frame as the scenario gives them."""

    @property
    def height_m(self) -> float:
        return float(self.nominal_size_m[2])

    @property
    def width_m(self) -> float:
        """The larger horizontal extent."""
        return float(max(self.nominal_size_m[:2]))


@dataclass(frozen=True)
class IdentityParameters:
    """Thresholds of `identify`."""

    max_chromaticity_distance: float = 0.06
    """A point further than this (in (r, g) chromaticity) from every description's colour
    votes for none. Shaded and lit faces of one colour stay within about 0.04 in the
    renderer; the nearest distinct shipped colours (brown and yellow) are 0.10 apart."""
    saturated_channel: float = 0.985
    """A channel this bright is clipped by the sensor: its point's chromaticity is compared
    with each colour as the sensor would clip it (`_chromaticity_distances`)."""
    min_brightness: float = 0.06
    """Darker points (R + G + B) have no reliable chromaticity and vote for none."""
    min_group_points: int = 40
    """A colour needs this many points in a segment to split it off as its own group."""
    min_unknown_points: int = 200
    """A segment (or leftover group) of no described colour with fewer points is dropped
    as sensor noise rather than reported as an unknown obstacle."""
    fragment_distance_m: float = 0.25
    """Groups of one colour whose centroids are closer than this may be one object seen in
    pieces; they are joined when there are more groups than descriptions of the colour."""
    size_weight: float = 1.0
    """Cost per unit of |ln(seen / nominal)| of height and width in the assignment."""
    permanence_scale_m: float = 0.05
    """Cost 1 per this distance from where the object was last believed to be."""
    same_object_size_ratio: float = 1.25
    """A colour group split off a segment that no description took (the lit top of an
    orange box votes yellow) stays with the object named in that segment when both
    together are at most this times the object's nominal width: it is a part of the
    object. An undescribed object touching it makes them wider together. Widths only, and
    robust ones (2nd to 98th percentile): the height seen is taken above the table, which
    a stacked object's parts exceed, and flying pixels at depth edges widen a cloud."""


IDENTITY = IdentityParameters()


@dataclass(frozen=True)
class Identification:
    """The points of each identified object, unknown obstacles and what was ambiguous."""

    objects: Mapping[str, np.ndarray]
    """Description name → indices of its points (into the cloud given to `identify`)."""
    unknown: Mapping[str, np.ndarray]
    """`unknown_0`, ... → indices of segments that match no description."""
    unknown_rgb: Mapping[str, tuple[float, float, float]] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    """Ambiguous assignments decided by size or permanence, fragments joined, segments
    split by colour, described objects not seen."""


def chromaticity(rgb: np.ndarray) -> np.ndarray:
    """(..., 2): (r, g) of RGB over its sum; black maps to the grey point."""
    rgb = np.asarray(rgb, dtype=float)
    total = rgb.sum(axis=-1, keepdims=True)
    safe = np.where(total > 1e-9, total, 1.0)
    return np.where(total > 1e-9, rgb / safe, 1.0 / 3.0)[..., :2]


def indistinguishable(descriptions: Sequence[ObjectDescription],
                      parameters: IdentityParameters = IDENTITY,
                      size_ratio_min: float = 1.15) -> list[tuple[str, str]]:
    """Pairs of descriptions of the same colour, shape and nominal size (within 15 %):
    the camera can tell them apart only by where they were (permanence)."""
    pairs = []
    for i, a in enumerate(descriptions):
        for b in descriptions[i + 1:]:
            close = np.linalg.norm(chromaticity(a.rgb) - chromaticity(b.rgb)) \
                < parameters.max_chromaticity_distance
            sizes = np.sort(np.asarray(a.nominal_size_m)) / np.sort(np.asarray(b.nominal_size_m))
            if close and a.shape == b.shape and np.all(np.maximum(sizes, 1 / sizes)
                                                       < size_ratio_min):
                pairs.append((a.name, b.name))
    return pairs


@dataclass
class _Group:
    colour: int
    """Index of the description colour class, −1 for none."""
    indices: np.ndarray
    segment: int


def _colour_classes(descriptions: Sequence[ObjectDescription]
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(distinct chromaticities (C, 2), an RGB of each (C, 3), class of each description
    (D,))."""
    rgbs = np.array([d.rgb for d in descriptions], dtype=float).reshape(-1, 3)
    classes: list[np.ndarray] = []
    class_rgb: list[np.ndarray] = []
    of = np.zeros(len(descriptions), dtype=int)
    for k, c in enumerate(chromaticity(rgbs)):
        match = next((i for i, known in enumerate(classes)
                      if np.linalg.norm(known - c) < 1e-3), None)
        if match is None:
            classes.append(c)
            class_rgb.append(rgbs[k])
            match = len(classes) - 1
        of[k] = match
    return np.array(classes).reshape(-1, 2), np.array(class_rgb).reshape(-1, 3), of


def _chromaticity_distances(colours: np.ndarray, classes: np.ndarray, class_rgb: np.ndarray,
                            parameters: IdentityParameters) -> np.ndarray:
    """(N, C) chromaticity distance of each point to each colour class. A point with a
    saturated channel is compared with the class's colour scaled as its other channels say
    and clipped as the sensor clips it: a brightly lit orange face reads (1.0, 0.73, 0.2),
    whose chromaticity is that of yellow, not orange."""
    distance = np.linalg.norm(chromaticity(colours)[:, None, :] - classes[None], axis=-1)
    saturated = colours >= parameters.saturated_channel
    rows = np.flatnonzero(saturated.any(axis=1))
    if len(rows) == 0:
        return distance
    seen, open_channels = colours[rows], ~saturated[rows]
    for k, rgb in enumerate(class_rgb):
        numerator = (open_channels * seen * rgb).sum(axis=1)
        denominator = (open_channels * rgb ** 2).sum(axis=1)
        # every channel saturated: white, as any colour bright enough reads
        scale = np.where(denominator > 1e-9, numerator / np.maximum(denominator, 1e-9),
                         1.0 / max(float(rgb.min()), 1e-3))
        expected = np.minimum(scale[:, None] * rgb, 1.0)
        distance[rows, k] = np.linalg.norm(chromaticity(expected) - chromaticity(seen),
                                           axis=1)
    return distance


def _point_votes(colours: np.ndarray, classes: np.ndarray, class_rgb: np.ndarray,
                 parameters: IdentityParameters) -> np.ndarray:
    """(N,) the colour class each point votes for, −1 for none."""
    if len(classes) == 0:
        return np.full(len(colours), -1)
    distance = _chromaticity_distances(colours, classes, class_rgb, parameters)
    vote = np.argmin(distance, axis=1)
    unreliable = (distance[np.arange(len(vote)), vote] > parameters.max_chromaticity_distance) \
        | (colours.sum(axis=1) < parameters.min_brightness)
    return np.where(unreliable, -1, vote)


def _groups(segments: np.ndarray, votes: np.ndarray, parameters: IdentityParameters,
            notes: list[str]) -> list[_Group]:
    """Every segment split into its colour groups; points of too small a colour share (or
    none) join the segment's largest group."""
    groups = []
    for segment in np.unique(segments[segments >= 0]):
        members = np.flatnonzero(segments == segment)
        colours, counts = np.unique(votes[members], return_counts=True)
        kept = [c for c, n in zip(colours, counts, strict=True)
                if c >= 0 and n >= parameters.min_group_points]
        if not kept:
            groups.append(_Group(-1, members, int(segment)))
            continue
        kept.sort(key=lambda c: -counts[list(colours).index(c)])
        split = {c: members[votes[members] == c] for c in kept}
        rest = members[~np.isin(votes[members], kept)]
        split[kept[0]] = np.concatenate([split[kept[0]], rest])
        if len(kept) > 1:
            notes.append("split")
        groups += [_Group(int(c), np.sort(split[c]), int(segment)) for c in kept]
    return groups


def _principal_spread(points: np.ndarray) -> np.ndarray | None:
    """(N, 2) the points' horizontal offsets from their mean along their principal axes;
    None for fewer than 3 points."""
    xy = points[:, :2] - points[:, :2].mean(axis=0)
    if len(xy) < 3:
        return None
    _, _, axes = np.linalg.svd(xy, full_matrices=False)
    return xy @ axes.T


def _footprint_size(points: np.ndarray, table_top_z_m: float) -> tuple[float, float]:
    """(height above the table, larger horizontal extent) of the visible points."""
    height = float(points[:, 2].max() - table_top_z_m)
    spread = _principal_spread(points)
    if spread is None:
        return max(height, 1e-3), 1e-3
    width = float(np.max(np.ptp(spread, axis=0)))
    return max(height, 1e-3), max(width, 1e-3)


def _robust_width_m(points: np.ndarray) -> float:
    """The larger horizontal extent of `points` between their 2nd and 98th percentiles
    along the principal axes: the sensor's flying pixels at depth edges left out."""
    spread = _principal_spread(points)
    if spread is None:
        return 1e-3
    return float(np.max(np.percentile(spread, 98, axis=0) - np.percentile(spread, 2, axis=0)))


def _join_fragments(groups: list[_Group], named: Sequence[ObjectDescription],
                    points: np.ndarray, parameters: IdentityParameters,
                    notes: list[str]) -> list[_Group]:
    """Joins the smallest group into its nearest neighbour (closer than
    `fragment_distance_m`) while there are more groups than descriptions `named` of their
    colour, and the two together are no wider than the widest of them
    (`same_object_size_ratio`): the lit top of an orange box that votes yellow is no
    fragment of a yellow cylinder 20 cm away."""
    groups = sorted(groups, key=lambda g: -len(g.indices))
    max_width = parameters.same_object_size_ratio * max((d.width_m for d in named),
                                                        default=0.0)
    while len(groups) > max(len(named), 1):
        smallest = groups[-1]
        centre = points[smallest.indices].mean(axis=0)
        distances = [np.linalg.norm(points[g.indices].mean(axis=0)[:2] - centre[:2])
                     for g in groups[:-1]]
        nearest = int(np.argmin(distances))
        if distances[nearest] > parameters.fragment_distance_m:
            break
        target = groups[nearest]
        joined = np.sort(np.concatenate([target.indices, smallest.indices]))
        if _robust_width_m(points[joined]) > max_width:
            break
        groups[nearest] = _Group(target.colour, joined, target.segment)
        groups.pop()
        notes.append("joined")
    return groups


def _rejoin_split_parts(leftovers: list[_Group], objects: dict[str, np.ndarray],
                        segment_of: Mapping[str, int], points: np.ndarray,
                        descriptions: Sequence[ObjectDescription],
                        parameters: IdentityParameters, notes: list[str]) -> list[_Group]:
    """The leftover groups that are no part of an identified object; the others joined to
    it (`IdentityParameters.same_object_size_ratio`)."""
    described = {d.name: d for d in descriptions}
    kept = []
    for group in leftovers:
        owner = None
        for name, segment in segment_of.items():
            if segment != group.segment:
                continue
            joined = np.concatenate([objects[name], group.indices])
            if _robust_width_m(points[joined]) <= \
                    parameters.same_object_size_ratio * described[name].width_m:
                owner = name
                break
        if owner is None:
            kept.append(group)
            continue
        objects[owner] = np.sort(np.concatenate([objects[owner], group.indices]))
        notes.append("rejoined")
    return kept


def identify(points_m: np.ndarray, colours: np.ndarray, segments: np.ndarray,
             descriptions: Sequence[ObjectDescription], table_top_z_m: float,
             last_seen_m: Mapping[str, np.ndarray] | None = None,
             parameters: IdentityParameters = IDENTITY) -> Identification:
    """Assigns the segmented points to `descriptions` by colour, then size and permanence.

    `points_m` (N, 3) world points, `colours` (N, 3) their RGB in [0, 1], `segments` (N,)
    their geometric segment (−1: none); `last_seen_m` maps a name to where the robot last
    believed the object to be (its horizontal position decides between look-alikes)."""
    last_seen_m = last_seen_m or {}
    notes: list[str] = []
    classes, class_rgb, class_of = _colour_classes(descriptions)
    votes = _point_votes(np.asarray(colours, dtype=float), classes, class_rgb, parameters)
    groups = _groups(np.asarray(segments), votes, parameters, notes)
    objects: dict[str, np.ndarray] = {}
    segment_of: dict[str, int] = {}
    leftovers: list[_Group] = [g for g in groups if g.colour < 0]
    for colour in range(len(classes)):
        named = [d for d, c in zip(descriptions, class_of, strict=True) if c == colour]
        mine = _join_fragments([g for g in groups if g.colour == colour], named,
                               points_m, parameters, notes)
        cost = np.zeros((len(mine), len(named)))
        for i, group in enumerate(mine):
            seen = points_m[group.indices]
            height, width = _footprint_size(seen, table_top_z_m)
            for j, description in enumerate(named):
                cost[i, j] = parameters.size_weight * (
                    abs(np.log(height / description.height_m))
                    + abs(np.log(width / description.width_m)))
                if description.name in last_seen_m:
                    last = np.asarray(last_seen_m[description.name], dtype=float)[:2]
                    cost[i, j] += np.linalg.norm(seen[:, :2].mean(axis=0) - last) \
                        / parameters.permanence_scale_m
        rows, cols = linear_sum_assignment(cost)
        if len(named) > 1 and len(mine) > 1:
            chosen = ", ".join(f"{named[c].name}" for c in cols)
            notes.append(f"{len(named)} objects share a colour ({chosen}): told apart by size "
                         "and where they were last seen")
        for row, col in zip(rows, cols, strict=True):
            objects[named[col].name] = mine[row].indices
            segment_of[named[col].name] = mine[row].segment
        leftovers += [mine[i] for i in range(len(mine)) if i not in set(rows)]
    leftovers = _rejoin_split_parts(leftovers, objects, segment_of, points_m, descriptions,
                                    parameters, notes)
    unknown, unknown_rgb = {}, {}
    for group in sorted(leftovers, key=lambda g: -len(g.indices)):
        if len(group.indices) < parameters.min_unknown_points:
            continue
        name = f"unknown_{len(unknown)}"
        unknown[name] = group.indices
        unknown_rgb[name] = tuple(float(v) for v in np.median(colours[group.indices], axis=0))
        notes.append(f"{name}: {len(group.indices)} points match no described object; "
                     "planned around as an obstacle")
    splits, joins = notes.count("split"), notes.count("joined")
    rejoined = notes.count("rejoined")
    notes = [note for note in notes if note not in ("split", "joined", "rejoined")]
    if splits or joins:
        notes.insert(0, f"colour split {splits} segments holding several objects and joined "
                     f"{joins} fragments to the object of their colour beside them"
                     + (f"; {rejoined} parts of no described object's colour lie on the "
                        "object named in their segment and stay with it" if rejoined else ""))
    missing = [d.name for d in descriptions if d.name not in objects]
    if missing:
        notes.append(f"not seen: {', '.join(missing)}")
    return Identification(objects, unknown, unknown_rgb, tuple(notes))
