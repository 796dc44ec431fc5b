"""Decisions drawn from a support estimate: safe manipulation order (thesis §5.1.1) and the
need for a second, securing hand (§5.1.2)."""

from dataclasses import dataclass

from perception.parameters import SUPPORT, SupportParameters
from perception.scene import TABLE
from perception.support.estimate import SupportEstimate
from perception.support_graph import SupportGraph


def safe_order(support: SupportEstimate | SupportGraph) -> list[str]:
    """Objects (not the table) in the order that is most likely to make nothing else move."""
    graph = support.graph() if isinstance(support, SupportEstimate) else support
    return graph.safe_order(TABLE)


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
