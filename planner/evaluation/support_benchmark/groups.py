"""The scene groups of the benchmark: the six KIT-SR complexity groups (thesis Appendix A) and
an OSD-like cluttered set (Richtsfeld et al. 2012: 2-16 objects).

Each group samples a layout from the moves of `layout.py`. After settling, a scene must show
its group's situation, or it is drawn again: the number of touching object pairs must lie in
`touching_pairs` (free-standing: none; contact between two: one) and the number of support
situations, objects resting directly on another object (ground truth by removal), in
`support_situations` (two support situations: two; three or more: at least three).
"""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from planner.evaluation.support_benchmark.catalogue import (
    BIG,
    SMALL,
    WEIGHTS,
    ObjectDraw,
    draw_object,
)
from planner.evaluation.support_benchmark.layout import Layout, Placed

REGION_M = (0.50, -0.30, 0.95, 0.30)
"""Where objects stand (x0, y0, x1, y1): in front of the robot, within reach and view."""


def small(rng: np.random.Generator, flat: bool | None = None) -> ObjectDraw:
    """A small household object; `flat` restricts to (True) or excludes (False) planks."""
    kinds = [k for k in SMALL if flat is None or k.flat == flat]
    kind = kinds[int(rng.integers(len(kinds)))]
    standing = kind.shape == "box" and not kind.flat and rng.random() < 0.2
    return draw_object(rng, kind, standing)


def big(rng: np.random.Generator) -> ObjectDraw:
    return draw_object(rng, BIG[int(rng.integers(len(BIG)))])


def weight(rng: np.random.Generator) -> ObjectDraw:
    return draw_object(rng, WEIGHTS[int(rng.integers(len(WEIGHTS)))])


def _pick(layout: Layout, candidates: list[Placed]) -> Placed | None:
    return candidates[int(layout.rng.integers(len(candidates)))] if candidates else None


def top_down_pattern(layout: Layout, support: Placed | None,
                     overhang_range: tuple[float, float] = (0.25, 0.7)) -> None:
    """A plank overhanging a box and, mostly, a weight on its supported end (Fig. 3.7b): past
    half its length over the edge, only the weight keeps the plank up (top-down support)."""
    if support is None or support.draw.shape != "box":
        return
    plank = layout.plank(small(layout.rng, flat=True), support, overhang_range)
    if plank is not None and layout.rng.random() < 0.8:
        layout.weight(weight(layout.rng), plank, support)


def free_standing(layout: Layout) -> None:
    for _ in range(int(layout.rng.integers(2, 6))):
        layout.free(small(layout.rng), clearance_m=0.04)


def two_in_contact(layout: Layout) -> None:
    rng = layout.rng
    anchor = layout.free(small(rng))
    if anchor is not None:
        if rng.random() < 0.5:
            layout.on(small(rng), anchor)
        else:
            layout.beside(small(rng), anchor)
    for _ in range(int(rng.integers(0, 3))):
        layout.free(small(rng), clearance_m=0.04)


def two_support(layout: Layout) -> None:
    rng = layout.rng
    pattern = int(rng.integers(4))
    anchor = layout.free(small(rng, flat=None if pattern != 3 else False))
    if anchor is None:
        return
    if pattern == 0:  # a tower of three
        middle = layout.on(small(rng), anchor)
        if middle is not None:
            layout.on(small(rng), middle)
    elif pattern == 1:  # two separate pairs
        for base in (anchor, layout.free(small(rng), clearance_m=0.04)):
            if base is not None:
                (layout.on if rng.random() < 0.6 else layout.beside)(small(rng), base)
    elif pattern == 2:  # one object on another, a third beside the base
        layout.on(small(rng), anchor)
        layout.beside(small(rng), anchor)
    else:  # plank and weight
        top_down_pattern(layout, anchor if anchor.draw.shape == "box" else None)
    if rng.random() < 0.5:
        layout.free(small(rng), clearance_m=0.04)


def multi_support(layout: Layout) -> None:
    rng = layout.rng
    for _ in range(int(rng.integers(1, 3))):
        layout.free(small(rng), clearance_m=0.02)
    for _ in range(int(rng.integers(3, 6))):
        if not layout.objects:
            return
        move = rng.random()
        table_level = [p for p in layout.objects if p.on_table]
        if move < 0.4:
            layout.on(small(rng), _pick(layout, layout.objects))
        elif move < 0.65 and table_level:
            layout.beside(small(rng), _pick(layout, table_level))
        elif move < 0.85:
            boxes = [p for p in layout.objects if p.draw.shape == "box"]
            top_down_pattern(layout, _pick(layout, boxes))
        else:
            layout.free(small(rng), clearance_m=0.02)


def _clutter_moves(layout: Layout, count: int, free_region: tuple[float, ...] | None) -> None:
    rng = layout.rng
    for _ in range(count):
        move = rng.random()
        anchor = _pick(layout, layout.objects)
        table_level = [p for p in layout.objects if p.on_table]
        if anchor is None or move < 0.3:
            layout.free(small(rng), clearance_m=0.005, region=free_region)
        elif move < 0.5 and table_level:
            layout.near(small(rng), _pick(layout, table_level))
        elif move < 0.7 and table_level:
            layout.beside(small(rng), _pick(layout, table_level))
        elif move < 0.95:
            layout.on(small(rng), anchor)
        else:
            top_down_pattern(layout, _pick(layout, [p for p in layout.objects
                                                    if p.draw.shape == "box"]))


def clutter_small(layout: Layout) -> None:
    """6-10 small objects packed into a patch of about 0.35 m x 0.45 m."""
    x0, y0, x1, y1 = layout.region
    cx = layout.rng.uniform(x0 + 0.175, x1 - 0.175)
    cy = layout.rng.uniform(y0 + 0.225, y1 - 0.225)
    patch = (cx - 0.175, cy - 0.225, cx + 0.175, cy + 0.225)
    _clutter_moves(layout, int(layout.rng.integers(6, 11)), patch)


def clutter_boxes(layout: Layout) -> None:
    """2-3 big boxes, side by side or apart, with 3-6 small objects on and around them."""
    rng = layout.rng
    boxes = [layout.free(big(rng), clearance_m=0.01)]
    for _ in range(int(rng.integers(1, 3))):
        previous = boxes[-1]
        if previous is not None and rng.random() < 0.5:
            boxes.append(layout.beside(big(rng), previous))
        else:
            boxes.append(layout.free(big(rng), clearance_m=0.01))
    placed_boxes = [b for b in boxes if b is not None]
    for _ in range(int(rng.integers(3, 7))):
        move = rng.random()
        support = _pick(layout, placed_boxes)
        if support is None:
            return
        if move < 0.45:
            layout.on(small(rng), support)
        elif move < 0.6:
            layout.beside(small(rng), support)
        elif move < 0.7:
            layout.near(small(rng), support)
        elif move < 0.85:
            top_down_pattern(layout, support)
        else:
            small_ones = [p for p in layout.objects if p not in placed_boxes]
            if small_ones:
                layout.on(small(rng), _pick(layout, small_ones))


def osd_like(layout: Layout) -> None:
    """2-16 objects over the whole region: mostly on the table, some stacks and contacts."""
    _clutter_moves(layout, int(layout.rng.integers(2, 17)), None)


@dataclass(frozen=True)
class SceneGroup:
    slug: str
    """Folder name."""
    title: str
    sample: Callable[[Layout], None]
    touching_pairs: tuple[int, int | None]
    """Least and most object pairs in contact after settling (None: no upper bound)."""
    support_situations: tuple[int, int | None] = (0, None)
    """Least and most objects directly supported by another object (None: no upper bound)."""
    min_objects: int = 2

    def holds(self, touching_pairs: int, support_situations: int) -> bool:
        return all(low <= count and (high is None or count <= high) for count, (low, high) in (
            (touching_pairs, self.touching_pairs), (support_situations, self.support_situations)))


KIT_SR_GROUPS = (
    SceneGroup("free-standing", "free-standing objects", free_standing, (0, 0)),
    SceneGroup("two-in-contact", "contact between two", two_in_contact, (1, 1)),
    SceneGroup("two-support", "two support situations", two_support, (2, None), (2, 2), 3),
    SceneGroup("multi-support", "three or more support situations", multi_support, (3, None),
               (3, None), 4),
    SceneGroup("clutter-small", "cluttered small household objects", clutter_small, (2, None),
               (1, None), 6),
    SceneGroup("clutter-boxes", "cluttered big boxes", clutter_boxes, (2, None), (1, None), 5),
)
"""KIT-SR scenes 00-09, 10-19, ..., 50-59 (thesis Appendix A), in that order."""

OSD_GROUP = SceneGroup("osd", "OSD-like clutter (2-16 objects)", osd_like, (0, None))

GROUPS = (*KIT_SR_GROUPS, OSD_GROUP)


def group_by_slug(slug: str) -> SceneGroup:
    for group in GROUPS:
        if group.slug == slug:
            return group
    raise KeyError(f"no scene group {slug!r}; groups: {[g.slug for g in GROUPS]}")
