"""Decisions drawn from a support estimate: safe manipulation order (thesis §5.1.1) and the
need for a second, securing hand (§5.1.2)."""

from dataclasses import dataclass

from perception.parameters import SUPPORT, SupportParameters
from perception.scene import TABLE
from perception.support.estimate import SupportEstimate
from perception.support_graph import SupportGraph, SupportKind


def safe_order(support: SupportEstimate | SupportGraph, second_hand: bool = False) -> list[str]:
    """Objects (not the table) in the order that is most likely to make nothing else move;
    with `second_hand`, support from above that the second hand can secure does not count
    (`SupportGraph.safe_order`)."""
    graph = support.graph() if isinstance(support, SupportEstimate) else support
    return graph.safe_order(TABLE, second_hand)


@dataclass(frozen=True)
class SecuredObject:
    """An object the second hand should hold while the target is manipulated."""

    name: str
    probability: float
    """P(SUPP(name, target) ∧ SUPP(target, name)) with the target on top: the object carries
    the target and is held by it from above (support polygon analysis)."""


@dataclass(frozen=True)
class BimanualNeed:
    """Thesis §5.1.2: objects that may fall when `target` is lifted or pushed."""

    target: str
    secure: tuple[SecuredObject, ...]
    """Most probable first; empty when one hand is enough."""

    @property
    def needed(self) -> bool:
        return bool(self.secure)


def bimanual_need(
    support: SupportEstimate, target: str, params: SupportParameters = SUPPORT
) -> BimanualNeed:
    """The objects B with P(SUPP(B, A) ∧ SUPP(A, B)) above the bimanual threshold, A = target.

    Only the samples where A holds B from above count (thesis: "A still supports other objects
    from above"); pairs that support each other merely as `unknown` (α10S) do not.
    """
    a = support.index(target)
    threshold = params.bimanual_joint_probability_min
    from_above = support.top_down_probability[a]  # (N,): A holds node b from above
    secure = [
        SecuredObject(name, float(from_above[b]))
        for b, name in enumerate(support.nodes)
        if name != TABLE and b != a and from_above[b] > threshold
    ]
    secure.sort(key=lambda s: -s.probability)  # stable: ties keep scene order
    return BimanualNeed(target, tuple(secure))


def unsupported_objects(graph: SupportGraph, params: SupportParameters = SUPPORT
                        ) -> dict[str, tuple[str, ...]]:
    """The objects nothing below supports (no `act` edge into them with P above the
    probability threshold), each with the objects holding it from above (`top-down` edges
    above the threshold). In a perceived scene such an object's support is most likely
    hidden from the camera: support polygon analysis finds r_s = 0 and adds the top-down
    edges, which may stand for that hidden support."""
    threshold = params.probability_threshold
    supported = {edge.supported for edge in graph.edges
                 if edge.kind is SupportKind.ACT and edge.probability >= threshold}
    return {name: tuple(sorted(edge.supporter for edge in graph.edges
                               if edge.supported == name and edge.kind is SupportKind.TOP_DOWN
                               and edge.probability >= threshold))
            for name in graph.objects if name != TABLE and name not in supported}


def unsupported_notes(graph: SupportGraph, params: SupportParameters = SUPPORT) -> list[str]:
    """`unsupported_objects` in words, one line each."""
    return [f"{name}: nothing perceived below it supports it (its support is probably hidden "
            "from the camera)" + (f"; the top-down support from {', '.join(above)} may stand "
                                  "for that" if above else "")
            for name, above in unsupported_objects(graph, params).items()]
