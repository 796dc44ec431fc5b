"""Ground-truth support by removal on canonical scenes (thesis §3.4.1, Fig. 3.7)."""

import pytest

from perception.support_graph import SupportGraph
from robot.settle import build_and_settle
from robot.support_truth import support_by_removal
from tests.robot import scenes


def truth(scene) -> SupportGraph:
    world, data, result = build_and_settle(scene)
    assert result.at_rest
    return support_by_removal(world, data.qpos.copy())


def edge_set(graph: SupportGraph, direct_only: bool = False) -> set[tuple[str, str]]:
    edges = graph.direct_edges() if direct_only else graph.edges
    return {(edge.supporter, edge.supported) for edge in edges}


def test_two_stack() -> None:
    graph = truth(scenes.two_stack())
    assert edge_set(graph) == {("table", "bottom"), ("bottom", "top")}
    assert graph.safe_order() == ["top", "bottom"]


def test_side_by_side_boxes_support_nothing() -> None:
    assert edge_set(truth(scenes.side_by_side())) == {("table", "left_box"),
                                                       ("table", "right_box")}


def test_bridge_rests_on_both_pillars() -> None:
    assert edge_set(truth(scenes.bridge())) == {
        ("table", "left_pillar"), ("table", "right_pillar"),
        ("left_pillar", "plank"), ("right_pillar", "plank"),
    }


def test_overhang_with_mass_over_the_void_is_supported_from_above() -> None:
    graph = truth(scenes.overhang(container_com_y_m=0.0))
    assert ("B", "A") in edge_set(graph, direct_only=True)  # top-down: removing B drops A
    assert ("A", "B") in edge_set(graph, direct_only=True)
    indirect = {(e.supporter, e.supported) for e in graph.edges if not e.direct}
    assert indirect == {("C", "B")}


def test_overhang_with_mass_over_the_support_has_no_top_down_edge() -> None:
    graph = truth(scenes.overhang(container_com_y_m=0.07))
    assert ("B", "A") not in edge_set(graph)
    assert edge_set(graph, direct_only=True) == {("table", "C"), ("C", "A"), ("A", "B")}


@pytest.mark.parametrize("make", [scenes.overhang, scenes.bridge], ids=["overhang", "bridge"])
def test_mirrored_scene_has_the_same_support(make) -> None:
    assert edge_set(truth(make())) == edge_set(truth(scenes.mirrored(make())))


def test_probabilities_are_zero_or_one_and_json_matches_design() -> None:
    graph = truth(scenes.overhang())
    document = graph.to_json()
    assert document["objects"][0] == "table"
    assert {entry["p"] for entry in document["support"]} == {1.0}
    assert set(document["order"]) == {"A", "B", "C"}
    assert all(entry.get("direct", True) is False for entry in document["support"]
               if (entry["supporter"], entry["supported"]) == ("C", "B"))
