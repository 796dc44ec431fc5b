"""Scores of a support hypothesis against ground truth (thesis eq. 3.8 and §3.4.2).

Convention: the pairs scored are the ordered pairs (A, B) with A the table or an object, B an
object and A != B; for n objects these are n² pairs (the table is never supported, and an
object never supports itself, so those pairs are left out rather than counted as trivially
right). Ground truth is the set of direct support edges (objects that touch, as KIT-SR
annotates them; the table supports what rests on it). A hypothesis gives P(SUPP(A, B)) for
each pair (pairs it does not list have p = 0); it claims support where p > 0.5.
Precision = TP / (TP + FP), recall = TP / (TP + FN), F1 their harmonic mean, Brier score the
mean of (p - [A supports B])² over the pairs. Summing `PairCounts` pools scenes: a group's
scores are over all pairs of all its scenes.
"""

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from perception.scene import TABLE

THRESHOLD = 0.5
"""P(SUPP) above which a hypothesis claims support (thesis §3.4.2)."""

Pair = tuple[str, str]


def scored_pairs(objects: Iterable[str]) -> list[Pair]:
    """The ordered pairs (supporter, supported) scored for a scene's objects (table excluded)."""
    names = [name for name in objects if name != TABLE]
    return [(a, b) for a in (TABLE, *names) for b in names if a != b]


@dataclass(frozen=True)
class PairCounts:
    """Confusion counts and summed squared error over a set of scored pairs."""

    pairs: int = 0
    true_positives: int = 0
    false_positives: int = 0
    false_negatives: int = 0
    squared_error: float = 0.0

    def __add__(self, other: "PairCounts") -> "PairCounts":
        return PairCounts(
            self.pairs + other.pairs,
            self.true_positives + other.true_positives,
            self.false_positives + other.false_positives,
            self.false_negatives + other.false_negatives,
            self.squared_error + other.squared_error,
        )

    @property
    def precision(self) -> float:
        claimed = self.true_positives + self.false_positives
        return self.true_positives / claimed if claimed else float("nan")

    @property
    def recall(self) -> float:
        actual = self.true_positives + self.false_negatives
        return self.true_positives / actual if actual else float("nan")

    @property
    def f1(self) -> float:
        denominator = 2 * self.true_positives + self.false_positives + self.false_negatives
        return 2 * self.true_positives / denominator if denominator else float("nan")

    @property
    def brier(self) -> float:
        return self.squared_error / self.pairs if self.pairs else float("nan")

    def to_json(self) -> dict:
        def number(value: float) -> float | None:
            return None if value != value else round(value, 6)

        return {
            "pairs": self.pairs, "tp": self.true_positives, "fp": self.false_positives,
            "fn": self.false_negatives, "precision": number(self.precision),
            "recall": number(self.recall), "f1": number(self.f1), "brier": number(self.brier),
        }


@dataclass(frozen=True)
class Mistake:
    """A pair the binarized hypothesis gets wrong."""

    supporter: str
    supported: str
    probability: float
    truth: bool
    draw: int = 0
    """Which perception of the scene (`EvalOptions.draws`)."""


def score(objects: Iterable[str], truth: Iterable[Pair],
          hypothesis: Mapping[Pair, float], draw: int = 0) -> tuple[PairCounts, list[Mistake]]:
    """Counts over the scene's scored pairs, and the pairs that are wrong after binarizing.

    `truth` pairs outside the scored pairs (a supported table, a self-loop) are ignored.
    """
    true_pairs = set(truth)
    counts = PairCounts()
    mistakes: list[Mistake] = []
    for pair in scored_pairs(objects):
        p = float(hypothesis.get(pair, 0.0))
        actual = pair in true_pairs
        claimed = p > THRESHOLD
        counts += PairCounts(1, int(claimed and actual), int(claimed and not actual),
                             int(actual and not claimed), (p - float(actual)) ** 2)
        if claimed != actual:
            mistakes.append(Mistake(pair[0], pair[1], p, actual, draw))
    return counts, mistakes


@dataclass(frozen=True)
class AddedEdges:
    """The edges support polygon analysis adds to a strategy's graph (claimed with SPA, not
    without), by truth, and how many of them go to an object the strategy without SPA gives
    no supporter at all (it floats in that geometry: its support is hidden, r_s = 0)."""

    true: int = 0
    false: int = 0
    true_to_unsupported: int = 0
    false_to_unsupported: int = 0

    def __add__(self, other: "AddedEdges") -> "AddedEdges":
        return AddedEdges(self.true + other.true, self.false + other.false,
                          self.true_to_unsupported + other.true_to_unsupported,
                          self.false_to_unsupported + other.false_to_unsupported)

    def to_json(self) -> dict:
        return {"true": self.true, "false": self.false,
                "true_to_unsupported": self.true_to_unsupported,
                "false_to_unsupported": self.false_to_unsupported}


def added_edges(objects: Iterable[str], truth: Iterable[Pair], without: Mapping[Pair, float],
                with_spa: Mapping[Pair, float]) -> AddedEdges:
    """`AddedEdges` of one scene from the two hypotheses (binarized as `score` does)."""
    true_pairs = set(truth)
    claimed_without = {pair for pair, p in without.items() if p > THRESHOLD}
    supported = {b for _, b in claimed_without}
    counts = AddedEdges()
    for pair in scored_pairs(objects):
        if with_spa.get(pair, 0.0) > THRESHOLD and pair not in claimed_without:
            actual, floating = pair in true_pairs, pair[1] not in supported
            counts += AddedEdges(int(actual), int(not actual), int(actual and floating),
                                 int(floating and not actual))
    return counts
