"""Safe manipulation order (thesis §5.1.1), the need for a second hand (§5.1.2), and the
objects nothing below supports."""

import numpy as np

from perception.parameters import SupportParameters
from perception.primitives import Box
from perception.scene import Scene
from perception.support import (
    BimanualNeed,
    ExtractionStrategy,
    GaussianGeometry,
    GeometryNoise,
    SecuredObject,
    bimanual_need,
    deterministic_support,
    probabilistic_support,
    safe_order,
    unsupported_notes,
)
from perception.support_graph import SupportEdge, SupportGraph, SupportKind
from tests.perception.test_support_scenes import (
    overhang_scene,
    placed,
    side_by_side_scene,
    stack_scene,
    top_of,
    two_stack_scene,
)


def test_stack_is_taken_from_the_top() -> None:
    assert safe_order(deterministic_support(stack_scene())) == ["B", "A", "C"]
    assert safe_order(deterministic_support(stack_scene()).graph()) == ["B", "A", "C"]


def test_two_stacks_order_takes_tops_before_bottoms() -> None:
    order = safe_order(deterministic_support(two_stack_scene()))
    assert order.index("a2") < order.index("a1") and order.index("b2") < order.index("b1")


def test_top_object_over_an_overhang_needs_a_second_hand() -> None:
    support = deterministic_support(overhang_scene())  # Fig. 3.7b: B holds A from above
    assert bimanual_need(support, "B") == BimanualNeed("B", (SecuredObject("A", 1.0),))
    assert not bimanual_need(support, "A").needed
    assert not bimanual_need(support, "C").needed


def test_plain_stack_and_side_by_side_need_one_hand() -> None:
    for built, strategy in [(stack_scene(), "a10n+spa"), (side_by_side_scene(), "a10s+spa")]:
        support = deterministic_support(built, ExtractionStrategy.from_name(strategy))
        assert not any(bimanual_need(support, name).needed for name in built.names)


def test_threshold_is_a_parameter() -> None:
    c = placed("C", Box((0.34, 0.14, 0.10)), 0.47, 0.0)
    a = placed("A", Box((0.40, 0.10, 0.05)), 0.56, 0.0, top_of(c))  # r_s = 0.7 exactly
    b = placed("B", Box((0.08, 0.08, 0.08)), 0.45, 0.0, top_of(a))
    built = Scene(stack_scene().table, (c, a, b))
    noise = GeometryNoise(position_std_m=0.002, yaw_std_rad=0.01, size_std_m=0.001)
    distributions = {o.name: GaussianGeometry.from_object(o, noise) for o in built.objects}
    # A's centre is inside C, so only Algorithm 2 as printed (no centre-of-mass check) sees
    # the borderline r_s.
    as_printed = SupportParameters(centre_of_mass_margin_m=None)
    support = probabilistic_support(built.table, distributions, np.random.default_rng(1), 100,
                                    params=as_printed)
    p = support.joint("A", "B")
    assert 0.1 < p < 0.9
    need = bimanual_need(support, "B")
    assert need.needed and need.secure[0].name == "A"
    assert need.secure[0].probability == support.top_down_probability[3, 2] == p
    strict = SupportParameters(bimanual_joint_probability_min=0.95)
    assert not bimanual_need(support, "B", strict).needed


def test_objects_nothing_below_supports_get_a_note_naming_the_top_down_edges() -> None:

    act, top_down = SupportKind.ACT, SupportKind.TOP_DOWN
    graph = SupportGraph(("table", "base", "plank", "weight", "loose"), (
        SupportEdge("table", "base", 1.0, act),
        SupportEdge("plank", "weight", 0.96, act),
        SupportEdge("weight", "plank", 0.93, top_down),
        SupportEdge("table", "loose", 0.3, act),  # P <= 0.5: not supported either
    ))
    notes = unsupported_notes(graph)
    assert len(notes) == 2
    assert notes[0].startswith("plank: nothing perceived below it supports it")
    assert "top-down support from weight" in notes[0]
    assert notes[1].startswith("loose:") and "top-down" not in notes[1]
    assert unsupported_notes(SupportGraph(("table", "base"), graph.edges[:1])) == []


def test_with_a_second_hand_support_from_above_does_not_put_the_bottom_first() -> None:
    act, top_down = SupportKind.ACT, SupportKind.TOP_DOWN
    cycle = SupportGraph(("table", "base", "container", "filters"), (
        SupportEdge("table", "base", 1.0, act),
        SupportEdge("base", "container", 0.92, act),
        SupportEdge("container", "filters", 0.96, act),
        SupportEdge("filters", "container", 0.96, top_down),
    ))
    assert safe_order(cycle) == ["base", "container", "filters"]  # §5.1.1 as written
    assert safe_order(cycle, second_hand=True) == ["filters", "container", "base"]
    plain = SupportGraph(cycle.objects, cycle.edges[:3])  # no support from above
    assert safe_order(plain, second_hand=True) == safe_order(plain)


def test_the_second_hand_secures_only_one_object() -> None:
    act, top_down = SupportKind.ACT, SupportKind.TOP_DOWN
    graph = SupportGraph(("table", "left", "right", "bridge"), (
        SupportEdge("table", "left", 1.0, act),
        SupportEdge("table", "right", 1.0, act),
        SupportEdge("left", "bridge", 0.9, act),
        SupportEdge("right", "bridge", 0.9, act),
        SupportEdge("bridge", "left", 0.8, top_down),
        SupportEdge("bridge", "right", 0.6, top_down),
    ))
    # one hand: P(SAFE) of left and right 1 - 0.9, of the bridge (1 - 0.8)(1 - 0.6) = 0.08;
    # two hands: left (0.8) is secured, right still counts: 1 - 0.6 = 0.4 > 0.1
    assert safe_order(graph)[0] != "bridge"
    assert safe_order(graph, second_hand=True)[0] == "bridge"
    only_right = SupportGraph(graph.objects, graph.edges[:4] + graph.edges[5:])
    assert safe_order(only_right, second_hand=True)[0] == "bridge"  # 1.0: nothing left
