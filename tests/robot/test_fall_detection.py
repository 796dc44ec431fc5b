"""Median-derivative force filter and fall detector (thesis §5.1.2, Algorithm 5)."""

import mujoco
import numpy as np
import pytest

from perception.parameters import FALL_DETECTION, FallDetectionParameters
from perception.support_graph import SupportEdge, SupportGraph, SupportKind
from robot.fall_detection import (
    FilterWindows,
    MedianDerivativeFilter,
    apply_fall_outcome,
    detect_fall,
    filter_force,
    wrist_force_along_gravity_n,
)
from robot.models.mjcf_builder import build_robot_spec

THESIS_RATE_HZ = 100.0 / 3.0  # v = 11, w = 101 over 0.3 s / 3 s
RATE_HZ = 500.0  # the simulation's sensor rate (2 ms steps)
BASE_N = 10.65  # a resting ARMAR-6 hand


def _time(duration_s: float, rate_hz: float = RATE_HZ) -> np.ndarray:
    return np.arange(int(duration_s * rate_hz)) / rate_hz


def test_windows_match_the_thesis_at_its_rate() -> None:
    assert FilterWindows.from_parameters(THESIS_RATE_HZ) == FilterWindows(11, 101)
    assert FilterWindows.from_parameters(RATE_HZ) == FilterWindows(151, 1501)
    with pytest.raises(ValueError):
        FilterWindows(5, 5)


@pytest.mark.parametrize("rate_hz", [THESIS_RATE_HZ, RATE_HZ])
def test_step_of_one_newton_fires_soon_after_the_step(rate_hz: float) -> None:
    t = _time(8.0, rate_hz)
    force = BASE_N + 1.0 * (t >= 4.0)
    detection = detect_fall(force, rate_hz)
    assert detection.fired
    assert detection.peak_n == pytest.approx(1.0, abs=1e-9)
    # the short median crosses after half its window
    assert 4.0 < detection.time_s <= 4.0 + FALL_DETECTION.short_window_s / 2 + 2 / rate_hz


def test_single_sample_spike_is_rejected_by_the_median() -> None:
    force = np.full(_time(6.0).size, BASE_N)
    force[1500] += 5.0
    detection = detect_fall(force, RATE_HZ)
    assert not detection.fired and detection.time_s is None
    assert abs(detection.peak_n) < 1e-9


def test_noise_does_not_fire() -> None:
    rng = np.random.default_rng(0)
    for rate_hz in (THESIS_RATE_HZ, RATE_HZ):
        force = BASE_N + rng.normal(0.0, 0.05, _time(30.0, rate_hz).size)
        detection = detect_fall(force, rate_hz)
        assert not detection.fired and detection.peak_n < 0.15


def test_slow_drift_does_not_fire_but_fast_ramp_does() -> None:
    t = _time(20.0)
    assert not detect_fall(BASE_N + 0.05 * t, RATE_HZ).fired  # 1 N over 20 s
    # f̂ of a ramp is its slope times half the window difference
    ramp = filter_force(BASE_N + 0.05 * t, FilterWindows.from_parameters(RATE_HZ))
    assert ramp[-1] == pytest.approx(0.05 * (3.0 - 0.3) / 2, rel=0.01)
    assert detect_fall(BASE_N + 0.5 * t, RATE_HZ).fired


def test_streaming_equals_recorded() -> None:
    rng = np.random.default_rng(1)
    t = _time(5.0, THESIS_RATE_HZ)
    force = BASE_N + rng.normal(0.0, 0.05, t.size) + 2.0 * (t > 2.5)
    windows = FilterWindows.from_parameters(THESIS_RATE_HZ)
    online = MedianDerivativeFilter(windows)
    streamed = np.array([online.update(f) for f in force])
    np.testing.assert_allclose(streamed, filter_force(force, windows), atol=1e-12)
    assert online.peak_n == pytest.approx(streamed.max())


def test_filter_ignores_a_constant_offset_and_scales_linearly() -> None:
    rng = np.random.default_rng(2)
    force = rng.normal(0.0, 0.3, 600)
    windows = FilterWindows(11, 101)
    base = filter_force(force, windows)
    np.testing.assert_allclose(filter_force(force + 7.0, windows), base, atol=1e-12)
    np.testing.assert_allclose(filter_force(3.0 * force, windows), 3.0 * base, atol=1e-12)


def test_threshold_parameter_is_used() -> None:
    force = BASE_N + 0.3 * (_time(8.0) >= 4.0)
    assert detect_fall(force, RATE_HZ).fired
    assert not detect_fall(force, RATE_HZ, FallDetectionParameters(force_threshold_n=0.5)).fired
    assert detect_fall(np.zeros(0), RATE_HZ) == detect_fall(np.zeros(0), RATE_HZ)


def _graph() -> SupportGraph:
    return SupportGraph(("table", "T", "S"), (
        SupportEdge("table", "S", 1.0, SupportKind.ACT),
        SupportEdge("S", "T", 0.9, SupportKind.ACT),
        SupportEdge("T", "S", 0.4, SupportKind.TOP_DOWN),
    ))


def test_fired_adds_the_hand_edge_and_keeps_the_initial_graph() -> None:
    graph = _graph()
    new, corrected = apply_fall_outcome(graph, "hand_left", "T", "S", detect_fall(
        BASE_N + (_time(8.0) >= 4.0), RATE_HZ))
    assert corrected == graph
    assert new.probability("hand_left", "S") == 1.0
    assert "hand_left" in new.objects
    assert set(graph.edges) < set(new.edges)


def test_not_fired_removes_the_uncertain_edge() -> None:
    graph = _graph()
    new, corrected = apply_fall_outcome(graph, "hand_left", "T", "S",
                                        detect_fall(np.full(4000, BASE_N), RATE_HZ))
    assert corrected.probability("T", "S") == 0.0
    assert corrected.probability("S", "T") == 0.9
    assert new == corrected
    with pytest.raises(KeyError):
        apply_fall_outcome(graph, "hand_left", "X", "S", detect_fall(np.zeros(3), RATE_HZ))


def test_resting_hand_reads_its_weight_along_gravity() -> None:
    model = build_robot_spec("armar6").compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    for side in ("left", "right"):
        assert wrist_force_along_gravity_n(model, data, side) == pytest.approx(BASE_N, abs=0.1)
