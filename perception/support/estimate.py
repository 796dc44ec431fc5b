"""Support relation estimated over sampled scene geometries (thesis Alg. 4)."""

from dataclasses import dataclass

import numpy as np

from perception.support.act import KIND_OF_CODE, NO_EDGE, TOP_DOWN_EDGE
from perception.support_graph import SupportEdge, SupportGraph


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.array(array)
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class SupportEstimate:
    """P(SUPP(a, b)) and P(SUPP(a, b) ∧ SUPP(b, a)) for all node pairs; the table is node 0."""

    nodes: tuple[str, ...]
    """`table`, then the objects in scene order."""
    probability: np.ndarray
    """(N, N): probability[a, b] = P(SUPP(a, b)), the fraction of samples with that edge."""
    joint_probability: np.ndarray
    """(N, N), symmetric: fraction of samples with both SUPP(a, b) and SUPP(b, a)."""
    top_down_probability: np.ndarray
    """(N, N): fraction of samples where a holds b from above (SPA edge (a, b)); each such
    sample also has SUPP(b, a) from ACT, so this is P(SUPP(b, a) ∧ SUPP(a, b)) with a on top."""
    kind_code: np.ndarray
    """(N, N) int8: the most frequent kind of each edge over samples (act, unknown, top-down)."""
    sample_count: int

    @classmethod
    def from_samples(cls, nodes: tuple[str, ...], kinds: np.ndarray) -> "SupportEstimate":
        """Counts the per-sample support codes `kinds` (m, N, N) (thesis Alg. 4)."""
        present = kinds != NO_EDGE
        codes = sorted(KIND_OF_CODE)
        counts = np.stack([(kinds == code).sum(axis=0) for code in codes])  # (kinds, N, N)
        # argmax keeps the first of equals: act before unknown before top-down.
        majority = np.asarray(codes, dtype=np.int8)[np.argmax(counts, axis=0)]
        kind_code = np.where(present.any(axis=0), majority, NO_EDGE).astype(np.int8)
        return cls(
            nodes=tuple(nodes),
            probability=_frozen(present.mean(axis=0)),
            joint_probability=_frozen((present & np.swapaxes(present, 1, 2)).mean(axis=0)),
            top_down_probability=_frozen((kinds == TOP_DOWN_EDGE).mean(axis=0)),
            kind_code=_frozen(kind_code),
            sample_count=int(kinds.shape[0]),
        )

    def index(self, name: str) -> int:
        try:
            return self.nodes.index(name)
        except ValueError:
            raise KeyError(f"no object named {name!r}; objects: {list(self.nodes)}") from None

    def p(self, supporter: str, supported: str) -> float:
        """P(SUPP(supporter, supported))."""
        return float(self.probability[self.index(supporter), self.index(supported)])

    def joint(self, a: str, b: str) -> float:
        """P(SUPP(a, b) ∧ SUPP(b, a))."""
        return float(self.joint_probability[self.index(a), self.index(b)])

    def graph(self) -> SupportGraph:
        """Edges with p > 0, in row-major node order; all are direct (the objects touch)."""
        edges = tuple(
            SupportEdge(
                self.nodes[a],
                self.nodes[b],
                float(self.probability[a, b]),
                KIND_OF_CODE[int(self.kind_code[a, b])],
            )
            for a, b in np.argwhere(self.probability > 0.0)
        )
        return SupportGraph(objects=self.nodes, edges=edges)
