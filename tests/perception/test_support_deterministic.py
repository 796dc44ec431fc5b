"""Deterministic support extraction: ACT, vertical planes, support polygon analysis."""

import numpy as np
import pytest

from perception.parameters import SupportParameters
from perception.primitives import Box
from perception.scene import TABLE, Scene
from perception.support import (
    ExtractionStrategy,
    VerticalPlanePolicy,
    extract_support,
    support_area_ratio,
)
from perception.support.act import ACT_EDGE, UNKNOWN_EDGE, act_support
from perception.support.contacts import ContactField
from tests.perception.test_support_scenes import (
    ALL_SCENES,
    bridge_scene,
    mirrored,
    mixed_shapes_scene,
    overhang_scene,
    placed,
    scene,
    side_by_side_scene,
    stack_scene,
    top_of,
    two_stack_scene,
)

A10N = ExtractionStrategy(VerticalPlanePolicy.ALPHA10N, support_polygon=False)
A10S = ExtractionStrategy(VerticalPlanePolicy.ALPHA10S, support_polygon=False)
A0 = ExtractionStrategy(VerticalPlanePolicy.ALPHA0, support_polygon=False)
A10N_SPA = ExtractionStrategy(VerticalPlanePolicy.ALPHA10N, support_polygon=True)


def edges(built: Scene, strategy: ExtractionStrategy | str = A10N_SPA) -> set[tuple[str, str, str]]:
    graph = extract_support(built, strategy)
    assert all(edge.probability == 1.0 for edge in graph.edges)
    return {(e.supporter, e.supported, str(e.kind)) for e in graph.edges}


def test_stack_has_only_bottom_up_edges() -> None:  # Fig. 3.7a
    expected = {(TABLE, "C", "act"), ("C", "A", "act"), ("A", "B", "act")}
    assert edges(stack_scene(), A10N) == expected
    assert edges(stack_scene(), A10N_SPA) == expected


def test_overhang_gets_top_down_edge_from_spa() -> None:  # Fig. 3.7b
    bottom_up = {(TABLE, "C", "act"), ("C", "A", "act"), ("A", "B", "act")}
    assert edges(overhang_scene(), A10N) == bottom_up
    assert edges(overhang_scene(), A10N_SPA) == bottom_up | {("B", "A", "top-down")}


def test_overhang_edge_depends_on_the_area_ratio_threshold() -> None:
    # A rests on C with a quarter of its footprint: r_s = 0.25.
    lenient = SupportParameters(support_area_ratio_min=0.2)
    graph = extract_support(overhang_scene(), A10N_SPA, lenient)
    assert graph.probability("B", "A") == 0.0


def test_vertical_plane_strategies() -> None:  # Fig. 3.7c
    common = {(TABLE, "A", "act"), (TABLE, "C", "act"), ("A", "B", "act")}
    assert edges(side_by_side_scene(), "a10n") == common
    unknown = {("A", "C", "unknown"), ("C", "A", "unknown")}
    assert edges(side_by_side_scene(), "a10s") == common | unknown
    hard = edges(side_by_side_scene(), "a0") - common
    assert len(hard) == 1 and hard <= {("A", "C", "act"), ("C", "A", "act")}


@pytest.mark.parametrize(
    "tilt_deg, expected",
    [
        (
            5.0,
            {
                "a0": {(1, 2, ACT_EDGE)},
                "a10n": set(),
                "a10s": {(1, 2, UNKNOWN_EDGE), (2, 1, UNKNOWN_EDGE)},
            },
        ),
        (15.0, {"a0": {(1, 2, ACT_EDGE)}, "a10n": {(1, 2, ACT_EDGE)}, "a10s": {(1, 2, ACT_EDGE)}}),
        (
            -5.0,
            {
                "a0": {(2, 1, ACT_EDGE)},
                "a10n": set(),
                "a10s": {(1, 2, UNKNOWN_EDGE), (2, 1, UNKNOWN_EDGE)},
            },
        ),
    ],
)
def test_plane_angle_threshold(tilt_deg: float, expected: dict) -> None:
    # Two objects (nodes 1, 2) whose separating plane is tilted by tilt_deg from vertical:
    # the normal from 1 to 2 points up by that angle, so 2 lies above the plane.
    n = 3
    tilt = np.radians(tilt_deg)
    normal = np.zeros((1, n, n, 3))
    normal[0, 1, 2] = [np.cos(tilt), 0.0, np.sin(tilt)]
    normal[0, 2, 1] = -normal[0, 1, 2]
    touching = np.zeros((1, n, n), dtype=bool)
    touching[0, 1, 2] = touching[0, 2, 1] = True
    field = ContactField(touching, normal, np.where(touching, 0.0, np.inf))
    center_z = np.zeros((1, n))
    for name, want in expected.items():
        kinds = act_support(
            field, center_z, ExtractionStrategy.from_name(name), SupportParameters()
        )
        found = {(int(a), int(b), int(kinds[0, a, b])) for a, b in np.argwhere(kinds[0])}
        assert found == want, name


def test_two_stacks_are_independent() -> None:
    assert edges(two_stack_scene()) == {
        (TABLE, "a1", "act"),
        ("a1", "a2", "act"),
        (TABLE, "b1", "act"),
        ("b1", "b2", "act"),
    }


def test_bridge_is_supported_by_both_boxes_and_its_hull() -> None:
    # The two overlaps cover 57 % of the plank, their convex hull 86 %: no top-down edge.
    assert edges(bridge_scene()) == {
        (TABLE, "L", "act"),
        (TABLE, "R", "act"),
        ("L", "P", "act"),
        ("R", "P", "act"),
        ("P", "T", "act"),
    }


def test_cylinders_and_spheres() -> None:
    assert edges(mixed_shapes_scene()) == {
        (TABLE, "roll", "act"),
        ("roll", "lid", "act"),
        (TABLE, "can", "act"),
        ("can", "ball", "act"),
    }


@pytest.mark.parametrize("gap_m, touching", [(0.005, True), (0.015, False)])
def test_contact_margin(gap_m: float, touching: bool) -> None:
    low = placed("low", Box((0.1, 0.1, 0.1)), 0.6, 0.0)
    high = placed("high", Box((0.1, 0.1, 0.1)), 0.6, 0.0, top_of(low) + gap_m)
    found = edges(scene(low, high), A10N)
    assert (("low", "high", "act") in found) is touching
    assert (TABLE, "low", "act") in found


@pytest.mark.parametrize("name", sorted(ALL_SCENES))
@pytest.mark.parametrize("strategy", ["a0", "a10n", "a10s+spa"])
def test_mirrored_scene_has_the_same_edges(name: str, strategy: str) -> None:
    original = ALL_SCENES[name]()
    assert edges(mirrored(original), strategy) == edges(original, strategy)


@pytest.mark.parametrize("name", sorted(ALL_SCENES))
def test_object_order_and_translation_do_not_matter(name: str) -> None:
    original = ALL_SCENES[name]()
    reversed_scene = Scene(original.table, tuple(reversed(original.objects)))
    assert edges(reversed_scene, "a10s+spa") == edges(original, "a10s+spa")
    shift = np.array([0.05, -0.03, 0.0])
    moved = original.with_poses(
        {o.name: o.pose.with_position(o.pose.position_m + shift) for o in original.objects}
    )
    assert edges(moved) == edges(original)


def test_table_is_never_supported() -> None:
    for build in ALL_SCENES.values():
        graph = extract_support(build(), "a10s+spa")
        assert all(edge.supported != TABLE for edge in graph.edges)


def test_support_area_ratio() -> None:
    low = placed("low", Box((0.1, 0.1, 0.1)), 0.6, 0.0)
    high = placed("high", Box((0.2, 0.1, 0.1)), 0.65, 0.0, top_of(low))
    assert support_area_ratio(high.footprint(), [low.footprint()]) == pytest.approx(0.5)
    assert support_area_ratio(high.footprint(), []) == 0.0


def test_strategy_names_round_trip() -> None:
    for name in ["a0", "a10n", "a10s", "a0+spa", "a10n+spa", "a10s+spa"]:
        assert ExtractionStrategy.from_name(name).name == name
