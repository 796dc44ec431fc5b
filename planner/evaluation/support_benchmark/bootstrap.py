"""How sure a difference between two strategies' pooled scores is: a paired bootstrap over
scenes. Both strategies are scored on the same resampled scenes, so what the scenes share
(an object the camera missed costs both) cancels; the interval says whether the ordering
would survive another draw of scenes like these."""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from planner.evaluation.support_benchmark.metrics import PairCounts


@dataclass(frozen=True)
class Difference:
    """Pooled score of strategy a minus that of b, and a percentile bootstrap interval."""

    observed: float
    low: float
    high: float

    def to_json(self) -> dict:
        return {"observed": round(self.observed, 6), "low": round(self.low, 6),
                "high": round(self.high, 6)}


def _columns(counts: Sequence[PairCounts]) -> np.ndarray:
    return np.array([[c.true_positives, c.false_positives, c.false_negatives, c.pairs,
                      c.squared_error] for c in counts], dtype=float)


def _f1_and_brier(sums: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    tp, fp, fn, pairs, squared = np.moveaxis(sums, -1, 0)
    denominator = 2 * tp + fp + fn
    f1 = np.divide(2 * tp, denominator, out=np.full_like(tp, np.nan), where=denominator > 0)
    brier = np.divide(squared, pairs, out=np.full_like(pairs, np.nan), where=pairs > 0)
    return f1, brier


def paired_bootstrap(counts_a: Sequence[PairCounts], counts_b: Sequence[PairCounts],
                     rng: np.random.Generator, resamples: int = 2000, level: float = 0.95
                     ) -> tuple[Difference, Difference]:
    """ΔF1 and ΔBrier (a − b) of the counts pooled over scenes (one entry per scene, the same
    scenes in both), with the `level` interval of `resamples` resamplings of the scenes."""
    a, b = _columns(counts_a), _columns(counts_b)
    if a.shape != b.shape or len(a) == 0:
        raise ValueError(f"need the same scenes for both strategies; got {len(a)} and {len(b)}")
    observed = [x - y for x, y in zip(_f1_and_brier(a.sum(axis=0)),
                                      _f1_and_brier(b.sum(axis=0)), strict=True)]
    picks = rng.integers(0, len(a), size=(resamples, len(a)))
    resampled = [x - y for x, y in zip(_f1_and_brier(a[picks].sum(axis=1)),
                                       _f1_and_brier(b[picks].sum(axis=1)), strict=True)]
    tail = 100.0 * (1.0 - level) / 2.0
    return tuple(  # type: ignore[return-value]
        Difference(float(value), float(np.nanpercentile(spread, tail)),
                   float(np.nanpercentile(spread, 100.0 - tail)))
        for value, spread in zip(observed, resampled, strict=True))
