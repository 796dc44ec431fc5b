"""Hidden sides of box fits: a supporter whose top is covered by the object on it is extended
under that object, never into space the camera saw (`perception.support.hidden_sides`)."""

from dataclasses import replace

import numpy as np
import pytest
from shapely.geometry import box as rectangle

from perception.fitting import BoxModel, StateGaussian
from perception.support import RESTING, rest_hidden_bottoms
from perception.support.hidden_sides import extended_gaussian, side_extension_m
from tests.perception.test_support_resting import TABLE, _box_fit, _rendered

SUPPORT = (np.array([0.65, -0.05, 0.85]), np.array([0.75, 0.05, 0.94]))
PLANK = (np.array([0.55, -0.08, 0.94]), np.array([0.85, 0.08, 0.98]))


def _footprint_x(fitted) -> tuple[float, float]:
    primitive, pose = fitted.mean_primitive()
    bounds = primitive.footprint(pose).bounds
    return bounds[0], bounds[2]


def test_the_hidden_back_of_a_covered_supporter_is_extended_under_the_cover() -> None:
    # The support's back half (x 0.70-0.75) is hidden under the plank resting on it.
    fits = {"support": _box_fit(0.675, (0.05, 0.10), 0.85, 0.94),
            "plank": _box_fit(0.7, (0.30, 0.16), 0.94, 0.98)}
    result = rest_hidden_bottoms(fits, TABLE, _rendered([SUPPORT, PLANK]))
    front, back = _footprint_x(result["support"])
    assert 0.70 < back <= 0.85  # extended, but only under the plank
    assert back - 0.70 > 0.65 - front  # the front is seen but for the plank's thin shadow
    extent_std = np.sqrt(result["support"].gaussians["box"].covariance[6, 6])
    assert extent_std > np.sqrt(fits["support"].gaussians["box"].covariance[6, 6])
    assert result["plank"].gaussians["box"] is fits["plank"].gaussians["box"]  # nothing on it
    off = rest_hidden_bottoms(fits, TABLE, _rendered([SUPPORT, PLANK]),
                              replace(RESTING, extend_hidden_sides=False))
    assert off["support"].gaussians["box"] is fits["support"].gaussians["box"]


def test_a_side_whose_top_is_seen_is_not_extended() -> None:
    # The box stands alone: behind its back face the camera sees the table (free space).
    view = _rendered([SUPPORT])
    cover = rectangle(0.4, -0.3, 1.0, 0.3)
    centre = np.array([0.7, 0.0, 0.895])
    for outward in ([1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]):
        d_max = side_extension_m(centre, np.array(outward), np.array([0.0, 1.0, 0.0]), 0.05,
                                 0.05, 0.85, 0.94, view, [], cover, RESTING.free_space_depth_m,
                                 RESTING.max_free_fraction)
        assert d_max <= 0.01


@pytest.mark.parametrize("seed", range(8))
def test_extension_keeps_the_opposite_face_and_adds_uniform_moments(seed: int) -> None:
    rng = np.random.default_rng(seed)
    factor = rng.normal(size=(9, 9)) * 0.01
    mean = np.array([0.7, 0.0, 0.9, *rng.normal(0, 0.1, 3), 0.1, 0.08, 0.06])
    gaussian = StateGaussian(BoxModel(), mean, factor @ factor.T + 1e-8 * np.eye(9),
                             np.eye(3), 50.0)
    axis, sign, d_max = int(rng.integers(0, 3)), float(rng.choice([-1.0, 1.0])), 0.04
    extended = extended_gaussian(gaussian, axis, sign, d_max)
    _, pose = gaussian.realize(gaussian.mean)
    direction = pose.rotation[:, axis]
    opposite = lambda g: g.mean[:3] @ direction - sign * g.mean[6 + axis] / 2  # noqa: E731
    assert opposite(extended) == pytest.approx(opposite(gaussian))
    assert extended.mean[6 + axis] == pytest.approx(gaussian.mean[6 + axis] + d_max / 2)
    assert extended.covariance[6 + axis, 6 + axis] == pytest.approx(
        gaussian.covariance[6 + axis, 6 + axis] + d_max**2 / 12)
    assert np.all(np.linalg.eigvalsh(extended.covariance) > 0)


def test_a_cover_whose_hidden_bottom_dips_into_the_supporter_still_covers_it() -> None:
    # The plank's bottom is hidden on the support and fitted 2.5 cm too low, into the
    # support's height range: it still rests on the support, and it is no obstacle there.
    fits = {"support": _box_fit(0.675, (0.05, 0.10), 0.85, 0.94),
            "plank": _box_fit(0.7, (0.30, 0.16), 0.915, 0.98)}
    result = rest_hidden_bottoms(fits, TABLE, _rendered([SUPPORT, PLANK]))
    _, back = _footprint_x(result["support"])
    assert 0.72 < back <= 0.85  # as fitted: 0.70
