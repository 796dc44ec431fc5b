"""Where one look's support is in doubt (issue 21), and the space a second look should see."""

import numpy as np

from perception.parameters import LOOK_AGAIN
from perception.pose import Pose
from perception.primitives import Box
from perception.scene import Scene, SceneObject, Table
from perception.support.depth_view import DepthView, DepthViews
from perception.support.doubt import Doubt, doubtful_region_points, in_doubt, support_doubts
from perception.support_graph import SupportEdge, SupportGraph, SupportKind

TABLE = Table((1.2, 1.6, 0.04), 0.85, (0.75, 0.0))


def _graph(*edges: tuple[str, str, float, SupportKind]) -> SupportGraph:
    return SupportGraph(("table", "a", "b"), tuple(SupportEdge(s, t, p, k) for s, t, p, k in edges))


def test_a_certain_graph_has_no_doubt() -> None:
    graph = _graph(("table", "a", 1.0, SupportKind.ACT), ("a", "b", 0.97, SupportKind.ACT))
    assert support_doubts(graph, {}) == ()


def test_unsupported_objects_and_uncertain_top_down_edges_are_in_doubt() -> None:
    graph = _graph(("table", "a", 1.0, SupportKind.ACT), ("a", "b", 0.5, SupportKind.TOP_DOWN))
    doubts = {d.name: d for d in support_doubts(graph, {})}
    assert doubts["b"].score == 1.0 and doubts["b"].below  # nothing below b, and the edge
    assert doubts["a"].score == 1.0 and not doubts["a"].below  # P = 0.5: the most doubt
    edge_only = _graph(("table", "a", 1.0, SupportKind.ACT), ("table", "b", 1.0, SupportKind.ACT),
                       ("a", "b", 0.75, SupportKind.TOP_DOWN))
    scores = {d.name: d.score for d in support_doubts(edge_only, {})}
    assert scores == {"a": 0.5, "b": 0.5}
    assert [d.name for d in in_doubt(support_doubts(edge_only, {}))] == ["a", "b"]


def test_resting_completions_are_doubt_in_proportion() -> None:
    graph = _graph(("table", "a", 1.0, SupportKind.ACT), ("table", "b", 1.0, SupportKind.ACT))
    small, large = LOOK_AGAIN.completion_m / 2, 3 * LOOK_AGAIN.completion_m
    doubts = support_doubts(graph, {}, completed_m={"a": small, "b": large})
    assert [(d.name, d.score, d.below) for d in doubts] == [("b", 1.0, True)]


def _box(name: str, size, centre) -> SceneObject:
    return SceneObject(name, Box(size), Pose(centre, (1.0, 0.0, 0.0, 0.0)), 1.0)


def test_the_region_below_lies_under_the_object_and_above_the_table() -> None:
    plank = _box("plank", (0.2, 0.1, 0.02), (0.6, 0.0, 0.95))
    scene = Scene(TABLE, (plank,))
    below = doubtful_region_points(scene, Doubt("plank", 1.0, ("test",), below=True))
    around = doubtful_region_points(scene, Doubt("plank", 1.0, ("test",)))
    assert len(below) and len(around) > len(below)
    assert np.all(below[:, 2] > TABLE.top_z_m) and np.all(below[:, 2] < plank.bottom_z_m)
    assert np.all(np.abs(below[:, 0] - 0.6) < 0.1) and np.all(np.abs(below[:, 1]) < 0.05)
    assert np.all(around[:, 2] < plank.top_z_m)
    on_table = _box("cube", (0.05, 0.05, 0.05), (0.6, 0.0, 0.875))
    nothing = Scene(TABLE, (on_table,))
    assert len(doubtful_region_points(nothing, Doubt("cube", 1.0, (), below=True))) == 0
    assert len(doubtful_region_points(nothing, Doubt("gone", 1.0, ()))) == 0


def test_several_views_see_what_any_of_them_sees() -> None:
    # two cameras looking down at a plane 1 m below; the second sees only its right half
    depth = np.full((20, 20), 1.0)
    half = depth.copy()
    half[:, :10] = np.nan
    one = DepthView(depth, 20.0, np.array([0.0, 0.0, 1.0]), np.eye(3))
    other = DepthView(half, 20.0, np.array([0.0, 0.0, 1.0]), np.eye(3))
    points = np.array([[-0.2, 0.0, 0.5], [0.2, 0.0, 0.5], [0.2, 0.0, -0.5]])
    seen, free = DepthViews((other,)).seen_and_free(points, 0.01)
    assert seen.tolist() == [False, True, True] and free.tolist() == [False, True, False]
    both = DepthViews((other, one)).seen_and_free(points, 0.01)
    assert both[0].tolist() == [True, True, True] and both[1].tolist() == [True, True, False]
    np.testing.assert_array_equal(DepthViews((one,)).seen_and_free(points, 0.01),
                                  one.seen_and_free(points, 0.01))
