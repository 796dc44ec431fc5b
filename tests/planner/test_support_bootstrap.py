"""Paired bootstrap of score differences over scenes
(`planner.evaluation.support_benchmark.bootstrap`)."""

import numpy as np
import pytest

from planner.evaluation.support_benchmark.bootstrap import paired_bootstrap
from planner.evaluation.support_benchmark.metrics import PairCounts


def _scenes(rng: np.random.Generator, n: int, fp_rate: float) -> list[PairCounts]:
    scenes = []
    for _ in range(n):
        true = int(rng.integers(2, 8))
        tp = int(rng.binomial(true, 0.95))
        fp = int(rng.binomial(true, fp_rate))
        scenes.append(PairCounts(30, tp, fp, true - tp, float(fp + true - tp)))
    return scenes


def test_a_strategy_against_itself_differs_by_exactly_zero() -> None:
    scenes = _scenes(np.random.default_rng(0), 40, 0.05)
    f1, brier = paired_bootstrap(scenes, scenes, np.random.default_rng(1))
    assert (f1.observed, f1.low, f1.high) == (0.0, 0.0, 0.0)
    assert (brier.observed, brier.low, brier.high) == (0.0, 0.0, 0.0)


def test_fewer_false_positives_on_every_scene_give_an_interval_above_zero() -> None:
    worse = _scenes(np.random.default_rng(2), 60, 0.0)
    worse = [PairCounts(c.pairs, c.true_positives, c.false_positives + 1, c.false_negatives,
                        c.squared_error + 1.0) for c in worse]
    better = _scenes(np.random.default_rng(2), 60, 0.0)
    f1, brier = paired_bootstrap(better, worse, np.random.default_rng(3))
    assert 0.0 < f1.low <= f1.observed <= f1.high
    assert brier.low <= brier.observed <= brier.high < 0.0


@pytest.mark.parametrize("seed", range(5))
def test_swapping_the_strategies_mirrors_the_interval(seed: int) -> None:
    rng = np.random.default_rng(seed)
    a, b = _scenes(rng, 30, 0.1), _scenes(rng, 30, 0.02)
    forward, _ = paired_bootstrap(a, b, np.random.default_rng(7))
    backward, _ = paired_bootstrap(b, a, np.random.default_rng(7))
    assert forward.observed == pytest.approx(-backward.observed)
    assert forward.low == pytest.approx(-backward.high)
    assert forward.high == pytest.approx(-backward.low)


def test_different_scene_sets_are_refused() -> None:
    with pytest.raises(ValueError, match="same scenes"):
        paired_bootstrap([PairCounts(1, 1, 0, 0, 0.0)], [], np.random.default_rng(0))
