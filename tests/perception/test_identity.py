"""Naming segments by colour, size and permanence (`perception.identity`)."""

import numpy as np
import pytest

from perception.identity import ObjectDescription, chromaticity, identify, indistinguishable

RED, BLUE = (0.8, 0.12, 0.1), (0.15, 0.4, 0.75)
TABLE_Z = 0.85


def _box_points(centre_xy, size, colour, rng, shade=1.0, n=400):
    """Points on the top and one side of a box standing on the table, with its colour
    shaded as a renderer would (scaled, not turned)."""
    sx, sy, sz = size
    top = np.column_stack([rng.uniform(-sx / 2, sx / 2, n), rng.uniform(-sy / 2, sy / 2, n),
                           np.full(n, sz)])
    side = np.column_stack([np.full(n, -sx / 2), rng.uniform(-sy / 2, sy / 2, n),
                            rng.uniform(0, sz, n)])
    points = np.vstack([top, side]) + [*centre_xy, TABLE_Z]
    colours = np.vstack([np.tile(np.array(colour) * shade, (n, 1)),
                         np.tile(np.array(colour) * 0.5 * shade, (n, 1))])
    return points, np.clip(colours + rng.normal(0, 0.01, colours.shape), 0, 1)


def _cloud(*boxes):
    points, colours, segments = [], [], []
    for k, (p, c) in enumerate(boxes):
        points.append(p)
        colours.append(c)
        segments.append(np.full(len(p), k))
    return np.vstack(points), np.vstack(colours), np.concatenate(segments)


def test_chromaticity_ignores_shading():
    assert np.allclose(chromaticity(np.array(RED)), chromaticity(0.4 * np.array(RED)))


def test_two_same_colour_objects_of_different_sizes_are_told_apart_by_size():
    rng = np.random.default_rng(0)
    small = ObjectDescription("small_red", "box", RED, (0.06, 0.06, 0.06))
    large = ObjectDescription("large_red", "box", RED, (0.20, 0.14, 0.16))
    points, colours, segments = _cloud(_box_points((0.6, 0.2), (0.06, 0.06, 0.06), RED, rng),
                                       _box_points((0.7, -0.2), (0.20, 0.14, 0.16), RED, rng))
    for order in ([small, large], [large, small]):
        named = identify(points, colours, segments, order, TABLE_Z)
        assert set(np.unique(segments[named.objects["small_red"]])) == {0}
        assert set(np.unique(segments[named.objects["large_red"]])) == {1}


def test_two_identical_objects_keep_their_names_over_a_push():
    """Permanence: after one twin is pushed 8 cm, each keeps its name, whichever order the
    segments come in."""
    rng = np.random.default_rng(1)
    a = ObjectDescription("a", "box", BLUE, (0.08, 0.08, 0.08))
    b = ObjectDescription("b", "box", BLUE, (0.08, 0.08, 0.08))
    assert indistinguishable([a, b]) == [("a", "b")]
    last_seen = {"a": np.array([0.60, 0.10, 0.89]), "b": np.array([0.60, -0.10, 0.89])}
    pushed_a = _box_points((0.68, 0.12), (0.08, 0.08, 0.08), BLUE, rng)
    still_b = _box_points((0.60, -0.10), (0.08, 0.08, 0.08), BLUE, rng, shade=0.9)
    for boxes, a_segment in (((pushed_a, still_b), 0), ((still_b, pushed_a), 1)):
        points, colours, segments = _cloud(*boxes)
        named = identify(points, colours, segments, [a, b], TABLE_Z, last_seen)
        assert set(np.unique(segments[named.objects["a"]])) == {a_segment}
        assert set(np.unique(segments[named.objects["b"]])) == {1 - a_segment}


def test_a_segment_of_two_colours_is_split_and_an_unknown_colour_is_an_obstacle():
    rng = np.random.default_rng(2)
    red = ObjectDescription("red", "box", RED, (0.1, 0.1, 0.1))
    blue = ObjectDescription("blue", "box", BLUE, (0.1, 0.1, 0.1))
    (pr, cr), (pb, cb) = (_box_points((0.6, 0.0), (0.1, 0.1, 0.1), RED, rng),
                          _box_points((0.6, 0.1), (0.1, 0.1, 0.1), BLUE, rng))
    green = _box_points((0.8, -0.3), (0.1, 0.1, 0.1), (0.25, 0.6, 0.3), rng)
    points = np.vstack([pr, pb, green[0]])
    colours = np.vstack([cr, cb, green[1]])
    segments = np.concatenate([np.zeros(len(pr) + len(pb), int), np.ones(len(green[0]), int)])
    named = identify(points, colours, segments, [red, blue], TABLE_Z)
    red_points = set(range(len(pr)))
    assert set(named.objects["red"]) <= red_points  # dark points of no clear colour
    assert len(named.objects["red"]) >= 0.95 * len(pr)  # join the segment's largest colour
    assert set(range(len(pr), len(pr) + len(pb))) <= set(named.objects["blue"])
    assert list(named.unknown) == ["unknown_0"]
    assert len(named.unknown["unknown_0"]) == len(green[0])


@pytest.mark.parametrize("missing", ["red"])
def test_an_object_not_seen_is_noted(missing):
    rng = np.random.default_rng(3)
    red = ObjectDescription("red", "box", RED, (0.1, 0.1, 0.1))
    blue = ObjectDescription("blue", "box", BLUE, (0.1, 0.1, 0.1))
    points, colours, segments = _cloud(_box_points((0.6, 0.1), (0.1, 0.1, 0.1), BLUE, rng))
    named = identify(points, colours, segments, [red, blue], TABLE_Z)
    assert missing not in named.objects and any(missing in note for note in named.notes)


ORANGE, YELLOW = (0.95, 0.55, 0.15), (0.95, 0.8, 0.15)


@pytest.mark.parametrize("cylinder_xy", [(0.52, 0.27), (0.62, 0.14)])
def test_a_lit_face_of_another_colour_stays_with_its_object(cylinder_xy):
    """tasks-2612: the lit top of an orange box votes yellow (the cylinder's colour). With
    the cylinder 36 cm away (task-011) it was a second, overlapping unknown box; with the
    cylinder 19 cm away (task-006) a fragment of the cylinder, fitted 25 cm wide."""
    rng = np.random.default_rng(4)
    orange = ObjectDescription("orange_box", "box", ORANGE, (0.13, 0.065, 0.083))
    yellow = ObjectDescription("yellow_cylinder", "cylinder", YELLOW, (0.076, 0.076, 0.13))
    box, box_colours = _box_points((0.69, -0.05), (0.13, 0.065, 0.083), ORANGE, rng)
    box_colours[:400] = np.clip(np.array(YELLOW) + rng.normal(0, 0.01, (400, 3)), 0, 1)
    cylinder = _box_points(cylinder_xy, (0.076, 0.076, 0.13), YELLOW, rng)
    points, colours, segments = _cloud((box, box_colours), cylinder)
    named = identify(points, colours, segments, [orange, yellow], TABLE_Z)
    assert not named.unknown
    assert set(named.objects["orange_box"]) == set(range(len(box)))
    assert set(np.unique(segments[named.objects["yellow_cylinder"]])) == {1}


def test_an_undescribed_object_touching_a_described_one_stays_unknown():
    """The green points of the red box's segment vote for the green box seen elsewhere;
    together with the red box they are twice its size: another object."""
    rng = np.random.default_rng(5)
    green_rgb = (0.25, 0.6, 0.3)
    red = ObjectDescription("red", "box", RED, (0.1, 0.1, 0.1))
    green = ObjectDescription("green", "box", green_rgb, (0.1, 0.1, 0.1))
    pr, cr = _box_points((0.6, 0.0), (0.1, 0.1, 0.1), RED, rng)
    pt, ct = _box_points((0.6, 0.1), (0.1, 0.1, 0.1), green_rgb, rng)
    pg, cg = _box_points((0.8, -0.3), (0.1, 0.1, 0.1), green_rgb, rng)
    points, colours = np.vstack([pr, pt, pg]), np.vstack([cr, ct, cg])
    segments = np.concatenate([np.zeros(len(pr) + len(pt), int), np.ones(len(pg), int)])
    last_seen = {"green": np.array([0.8, -0.3, 0.9])}
    named = identify(points, colours, segments, [red, green], TABLE_Z, last_seen)
    assert set(np.unique(segments[named.objects["green"]])) == {1}
    assert list(named.unknown) == ["unknown_0"]
    touching = set(range(len(pr), len(pr) + len(pt)))
    assert len(touching & set(named.unknown["unknown_0"])) >= 0.95 * len(pt)


def test_a_saturated_orange_face_is_orange_not_yellow():
    """Lit brightly, the orange face reads (1.0, 0.73, 0.2): its red channel clipped, its
    chromaticity that of yellow (tasks-2612 020: the orange box was not seen in 3 looks)."""
    rng = np.random.default_rng(6)
    orange = ObjectDescription("orange_box", "box", ORANGE, (0.094, 0.128, 0.04))
    yellow = ObjectDescription("yellow_box", "box", YELLOW, (0.052, 0.154, 0.096))
    box, _ = _box_points((0.51, 0.16), (0.094, 0.128, 0.04), ORANGE, rng)
    lit = np.clip(1.33 * np.array(ORANGE) + rng.normal(0, 0.005, (len(box), 3)), 0, 1)
    assert np.linalg.norm(chromaticity(lit[0]) - chromaticity(np.array(YELLOW))) < \
        np.linalg.norm(chromaticity(lit[0]) - chromaticity(np.array(ORANGE)))
    other = _box_points((0.62, 0.0), (0.052, 0.154, 0.096), YELLOW, rng)
    points, colours, segments = _cloud((box, lit), other)
    named = identify(points, colours, segments, [orange, yellow], TABLE_Z)
    assert set(named.objects["orange_box"]) == set(range(len(box)))
    assert set(np.unique(segments[named.objects["yellow_box"]])) == {1}
    assert not named.unknown
