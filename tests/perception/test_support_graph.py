"""Support graphs: cycles found by networkx."""

from perception.support_graph import SupportEdge, SupportGraph, SupportKind


def test_cycles_are_the_likely_mutual_supports_from_their_first_object() -> None:
    graph = SupportGraph(("table", "a", "b", "c"), (
        SupportEdge("table", "a", 1.0, SupportKind.ACT),
        SupportEdge("a", "b", 0.9, SupportKind.ACT),
        SupportEdge("b", "a", 0.8, SupportKind.TOP_DOWN),
        SupportEdge("b", "c", 0.9, SupportKind.ACT),
        SupportEdge("c", "b", 0.3, SupportKind.TOP_DOWN),  # unlikely: no cycle
    ))
    assert graph.cycles() == [("a", "b")]
    assert graph.cycles(threshold=0.2) == [("a", "b"), ("b", "c")]
    assert SupportGraph(("table",), ()).cycles() == []
