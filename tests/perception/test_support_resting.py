"""Resting prior, hidden tops: a supporter whose top is hidden by the object on it is raised to
that object (`perception.support.resting`)."""

from dataclasses import replace

import numpy as np
import pytest

from perception.fitting import BoxModel, ProbabilisticObject, StateGaussian
from perception.scene import Table
from perception.support import RESTING, DepthView, rest_hidden_bottoms
from perception.support.resting import _completed

TABLE = Table(size_m=(1.2, 1.6, 0.04), top_z_m=0.85, center_xy_m=(0.75, 0.0))


def _box_fit(x: float, size_xy: tuple[float, float], bottom_m: float,
             top_m: float) -> ProbabilisticObject:
    mean = np.array([x, 0.0, (bottom_m + top_m) / 2, 0, 0, 0, *size_xy, top_m - bottom_m])
    covariance = np.diag([1e-6] * 6 + [1e-6, 1e-6, 4e-4])
    gaussian = StateGaussian(BoxModel(), mean, covariance, np.eye(3), 50.0)
    return ProbabilisticObject({"box": 1.0}, {"box": gaussian})


def _camera() -> tuple[np.ndarray, np.ndarray]:
    """Eye and camera-to-world rotation of a camera in front of and above the objects."""
    eye, target = np.array([0.1, 0.0, 1.4]), np.array([0.7, 0.0, 0.92])
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    return eye, np.column_stack([right, np.cross(right, forward), -forward])


def _view(depth_m: float) -> DepthView:
    """The camera seeing a constant depth everywhere."""
    eye, rotation = _camera()
    return DepthView(np.full((120, 160), depth_m), 140.0, eye, rotation)


def _rendered(boxes: list[tuple[np.ndarray, np.ndarray]]) -> DepthView:
    """The camera's depth image of axis-aligned boxes (lower, upper corners) on the table."""
    eye, rotation = _camera()
    height, width, focal = 120, 160, 140.0
    column, row = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    local = np.stack([(column - width / 2) / focal, (height / 2 - row) / focal,
                      -np.ones_like(column)], axis=-1)  # depth 1 along the optical axis
    rays = local @ rotation.T
    hit = np.where(rays[..., 2] < 0, (TABLE.top_z_m - eye[2]) / rays[..., 2], np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        for lower, upper in boxes:
            near = np.fmax.reduce([np.fmin((lower[a] - eye[a]) / rays[..., a],
                                           (upper[a] - eye[a]) / rays[..., a]) for a in range(3)])
            far = np.fmin.reduce([np.fmax((lower[a] - eye[a]) / rays[..., a],
                                          (upper[a] - eye[a]) / rays[..., a]) for a in range(3)])
            hit = np.where((near <= far) & (near > 0), np.minimum(hit, near), hit)
    return DepthView(np.where(np.isfinite(hit), hit, np.nan), focal, eye, rotation)


def _extent(fitted: ProbabilisticObject) -> tuple[float, float]:
    primitive, pose = fitted.mean_primitive()
    half = primitive.half_height_m(pose.rotation)
    return float(pose.position_m[2] - half), float(pose.position_m[2] + half)


TRUE_SUPPORT = (np.array([0.65, -0.05, 0.85]), np.array([0.75, 0.05, 0.94]))
PLANK = (np.array([0.55, -0.08, 0.94]), np.array([0.85, 0.08, 0.98]))


def _plank_over_hidden_top() -> dict[str, ProbabilisticObject]:
    """A 10 cm support (true top at 0.94 m) fitted up to 0.90 m only, its top hidden under a
    30 cm plank lying on it; the plank's own bottom is seen, so it floats."""
    return {"support": _box_fit(0.7, (0.10, 0.10), 0.85, 0.90),
            "plank": _box_fit(0.7, (0.30, 0.16), 0.94, 0.98)}


def test_hidden_top_of_the_supporter_is_raised_to_the_floating_object() -> None:
    fits = _plank_over_hidden_top()
    raised = rest_hidden_bottoms(fits, TABLE, _rendered([TRUE_SUPPORT, PLANK]))
    assert _extent(raised["support"]) == pytest.approx((0.85, 0.94))
    assert raised["plank"].gaussians["box"] is fits["plank"].gaussians["box"]
    # Without the raise the plank stays floating: under it the camera saw the table.
    bottoms_only = replace(RESTING, raise_hidden_tops=False, extend_hidden_sides=False)
    kept = rest_hidden_bottoms(fits, TABLE, _rendered([TRUE_SUPPORT, PLANK]), bottoms_only)
    assert kept["support"].gaussians["box"] is fits["support"].gaussians["box"]
    assert kept["plank"].gaussians["box"] is fits["plank"].gaussians["box"]


RAISE_ONLY = replace(RESTING, extend_hidden_sides=False)
"""The raise in isolation (hidden sides: `test_support_hidden_sides.py`)."""


def test_seen_free_space_keeps_the_fit() -> None:
    # The plank overhangs away from the camera, which sees the gap over the support's front.
    fits = {"support": _box_fit(0.7, (0.10, 0.10), 0.85, 0.90),
            "plank": _box_fit(0.8, (0.30, 0.16), 0.94, 0.98)}
    low_support = (TRUE_SUPPORT[0], np.array([0.75, 0.05, 0.90]))  # a real gap over it
    far_plank = (np.array([0.65, -0.08, 0.94]), np.array([0.95, 0.08, 0.98]))
    hanging = rest_hidden_bottoms(fits, TABLE, _rendered([low_support, far_plank]), RAISE_ONLY)
    assert hanging["support"].gaussians["box"] is fits["support"].gaussians["box"]
    touching = rest_hidden_bottoms(fits, TABLE, _rendered([TRUE_SUPPORT, far_plank]),
                                   RAISE_ONLY)
    assert _extent(touching["support"]) == pytest.approx((0.85, 0.94))


def test_a_resting_object_raises_nothing() -> None:
    fits = {"support": _box_fit(0.7, (0.10, 0.10), 0.85, 0.90),
            "plank": _box_fit(0.7, (0.30, 0.16), 0.902, 0.94)}
    result = rest_hidden_bottoms(fits, TABLE, _view(0.3), RAISE_ONLY)
    assert result["support"].gaussians["box"] is fits["support"].gaussians["box"]


@pytest.mark.parametrize("seed", range(10))
@pytest.mark.parametrize("keep_top", [True, False])
def test_completion_keeps_one_face_and_pins_the_other(seed: int, keep_top: bool) -> None:
    rng = np.random.default_rng(seed)
    factor = rng.normal(size=(9, 9)) * 0.01
    mean = np.array([0.7, 0.0, 0.9, 0, 0, 0, 0.1, 0.1, 0.1]) + rng.normal(0, 0.01, 9)
    gaussian = StateGaussian(BoxModel(), mean, factor @ factor.T + 1e-8 * np.eye(9),
                             np.eye(3), 50.0)
    index, face_z = 8, float(rng.uniform(0.85, 1.0))
    completed = _completed(gaussian, index, face_z, keep_top, RESTING)
    top, bottom = np.zeros(9), np.zeros(9)
    top[2], top[index], bottom[2], bottom[index] = 1.0, 0.5, 1.0, -0.5
    kept, moved = (top, bottom) if keep_top else (bottom, top)
    assert kept @ completed.mean == pytest.approx(kept @ gaussian.mean)
    assert kept @ completed.covariance @ kept == pytest.approx(kept @ gaussian.covariance @ kept)
    assert moved @ completed.mean == pytest.approx(face_z)
    assert moved @ completed.covariance @ moved == pytest.approx(RESTING.bottom_std_m**2)
