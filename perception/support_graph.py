"""Support graphs (who supports whom, with probabilities) and the safe manipulation order."""

import functools
from dataclasses import dataclass
from enum import StrEnum

import networkx as nx


class SupportKind(StrEnum):
    """How a support edge was found (thesis Fig. 3.5 colours)."""

    ACT = "act"
    """Bottom-up support from the ACT relation (black)."""
    UNKNOWN = "unknown"
    """Across a near-vertical separating plane (blue)."""
    TOP_DOWN = "top-down"
    """Support from above, found by support polygon analysis (red)."""
    REMOVAL = "removal"
    """Ground truth: the supported object moved when the supporter was removed."""
    CONTACT = "contact"
    """Ground truth for the table: the object rests on it."""


@dataclass(frozen=True)
class SupportEdge:
    supporter: str
    supported: str
    probability: float
    kind: SupportKind
    direct: bool = True
    """False when the two objects do not touch (support through other objects)."""

    def to_json(self) -> dict:
        entry = {
            "supporter": self.supporter,
            "supported": self.supported,
            "p": round(float(self.probability), 4),
            "kind": str(self.kind),
        }
        if not self.direct:
            entry["direct"] = False
        return entry


@dataclass(frozen=True)
class SupportGraph:
    """Probabilistic support relation over the objects of a scene; pairs not listed have p = 0."""

    objects: tuple[str, ...]
    """Object names, `table` first."""
    edges: tuple[SupportEdge, ...]

    @functools.cached_property
    def _by_pair(self) -> dict[tuple[str, str], SupportEdge]:
        # the order and the planner look pairs up in loops over objects: index them once
        # (the first edge of a pair, as a scan would find it)
        by_pair: dict[tuple[str, str], SupportEdge] = {}
        for edge in self.edges:
            by_pair.setdefault((edge.supporter, edge.supported), edge)
        return by_pair

    def probability(self, supporter: str, supported: str) -> float:
        edge = self._by_pair.get((supporter, supported))
        return 0.0 if edge is None else edge.probability

    def direct_edges(self) -> tuple[SupportEdge, ...]:
        return tuple(edge for edge in self.edges if edge.direct)

    def to_networkx(self) -> nx.DiGraph:
        graph = nx.DiGraph()
        graph.add_nodes_from(self.objects)
        for edge in self.edges:
            graph.add_edge(
                edge.supporter, edge.supported, p=edge.probability, kind=str(edge.kind),
                direct=edge.direct,
            )
        return graph

    def cycles(self, threshold: float = 0.5) -> list[tuple[str, ...]]:
        """The support cycles among the edges with P(SUPP) >= `threshold`, e.g. a box that
        holds its supporter from above (thesis Fig. 3.5): networkx's simple cycles, each
        from its first object in the graph's order, shortest first."""
        likely = nx.DiGraph((e.supporter, e.supported) for e in self.edges
                            if e.probability >= threshold)
        rank = {name: k for k, name in enumerate(self.objects)}
        found = []
        for cycle in nx.simple_cycles(likely):
            start = min(range(len(cycle)), key=lambda i: rank.get(cycle[i], len(rank)))
            found.append(tuple(cycle[start:] + cycle[:start]))
        return sorted(found, key=lambda c: (len(c), [rank.get(n, len(rank)) for n in c]))

    def safe_order(self, table: str = "table", second_hand: bool = False) -> list[str]:
        """Thesis §5.1.1: repeatedly take the object most likely to support nothing else.

        With `second_hand`, the object the candidate holds from above most probably (its
        most probable `top-down` edge) does not count against it: the second hand secures
        that one while the first manipulates the candidate (§5.1.2). On a support cycle the
        one-hand order can put the bottom object first (every object of the cycle supports
        another); with a second hand the top object comes first."""
        remaining = [name for name in self.objects if name != table]
        order: list[str] = []
        while remaining:
            def p_safe(candidate: str) -> float:
                others = [other for other in remaining if other != candidate]
                secured = None
                if second_hand:
                    from_above = [(self.probability(candidate, other), other) for other in others
                                  if self.kind(candidate, other) is SupportKind.TOP_DOWN]
                    secured = max(from_above)[1] if from_above else None
                product = 1.0
                for other in others:
                    if other != secured:
                        product *= 1.0 - self.probability(candidate, other)
                return product

            def supported_count(candidate: str) -> float:
                return sum(self.probability(candidate, other) for other in remaining)

            # Equal P(SAFE) (e.g. 0 on a support cycle): take the object expected to hold up
            # the fewest others; then the scene's object order (min keeps the first).
            best = min(remaining, key=lambda name: (-p_safe(name), supported_count(name)))
            order.append(best)
            remaining.remove(best)
        return order

    def kind(self, supporter: str, supported: str) -> SupportKind | None:
        """The kind of the edge (supporter, supported), None when there is none."""
        edge = self._by_pair.get((supporter, supported))
        return None if edge is None else edge.kind

    def to_json(self, table: str = "table") -> dict:
        return {
            "objects": list(self.objects),
            "support": [edge.to_json() for edge in self.edges],
            "order": self.safe_order(table),
        }
