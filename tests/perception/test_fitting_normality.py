"""Henze–Zirkler normality test (thesis Appendix C)."""

import numpy as np
import pytest

from perception.errors import InputError
from perception.fitting import (
    fit_primitive,
    henze_zirkler,
    hypothesis_normality,
    visible_surface_points,
)
from perception.pose import Pose
from perception.primitives import Sphere


def test_gaussian_samples_are_not_rejected():
    rng = np.random.default_rng(0)
    mixing = rng.normal(size=(4, 4))
    result = henze_zirkler(rng.normal(size=(300, 4)) @ mixing + 5.0)
    assert result.p_value > 0.05
    assert result.dimension == 4
    # Appendix C: beta = 2^-0.5 ((2d + 1) n / 4)^(1 / (d + 4)).
    assert result.beta == pytest.approx(2**-0.5 * (9 * 300 / 4) ** (1 / 8))


def test_null_rejection_rate_is_near_alpha():
    rng = np.random.default_rng(1)
    p_values = [henze_zirkler(rng.normal(size=(80, 3))).p_value for _ in range(200)]
    assert 0.01 <= np.mean(np.array(p_values) < 0.05) <= 0.12


@pytest.mark.parametrize("kind", ["uniform", "bimodal"])
def test_non_gaussian_samples_are_rejected(kind):
    rng = np.random.default_rng(2)
    if kind == "uniform":
        samples = rng.random((200, 3))
    else:
        samples = np.vstack([rng.normal(size=(100, 2)), rng.normal(size=(100, 2)) + 4.0])
    assert henze_zirkler(samples).rejects_normality(0.05)


def test_statistic_is_affine_invariant():
    rng = np.random.default_rng(3)
    samples = rng.random((60, 3))
    transform = np.array([[2.0, 0.3, 0.0], [0.0, 0.5, 0.1], [0.2, 0.0, 1.5]])
    a = henze_zirkler(samples)
    b = henze_zirkler(samples @ transform.T + [1.0, -2.0, 3.0])
    assert b.statistic == pytest.approx(a.statistic, rel=1e-9)


def test_equal_weights_match_unweighted_and_zero_weights_drop_samples():
    rng = np.random.default_rng(4)
    samples = rng.normal(size=(50, 2))
    plain = henze_zirkler(samples)
    weighted = henze_zirkler(samples, np.full(50, 3.0))
    assert weighted.statistic == pytest.approx(plain.statistic)
    padded = np.vstack([samples, 100.0 * np.ones((5, 2))])
    masked = henze_zirkler(padded, np.r_[np.ones(50), np.zeros(5)])
    assert masked.statistic == pytest.approx(plain.statistic)


def test_bad_input_is_an_input_error():
    with pytest.raises(InputError):
        henze_zirkler(np.zeros((2, 3)))
    with pytest.raises(InputError), pytest.warns(RuntimeWarning, match="constant"):
        henze_zirkler(np.ones((10, 2)))
    with pytest.raises(InputError):
        henze_zirkler(np.random.default_rng(0).normal(size=(10, 2)), -np.ones(10))


def test_runs_on_weighted_ransac_hypotheses():
    rng = np.random.default_rng(5)
    camera = np.array([-0.6, 0.2, 0.6])
    points, _ = visible_surface_points(
        Sphere(0.05), Pose([0.0, 0.0, 0.05], [1.0, 0.0, 0.0, 0.0]), camera, 800, rng, 0.002
    )
    result = fit_primitive(points, rng=rng)
    test = hypothesis_normality(result.hypotheses_of("sphere"))
    assert test.dimension == 4
    assert 0.0 <= test.p_value <= 1.0
    assert test.sample_size == pytest.approx(
        result.object.gaussians["sphere"].effective_sample_size
    )
