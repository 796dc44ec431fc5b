"""Wrist force filter and fall detector of the safe manipulation strategy (thesis §5.1.2).

The median-derivative filter of Algorithm 5 compares the median of the latest v force
samples with the median of the latest w >> v samples:

    f̂(k) = median(F_v(k)) - median(F_w(k)),   F_w(k) = {f(k), ..., f(k - w + 1)},

where f(k) is the wrist force along gravity [N]. A constant force, slow drift and
single-sample spikes give f̂ ≈ 0; an object caught by the hand gives a peak of about its
weight. A fall is detected when max_k f̂(k) > F_max.

Window lengths come from `FallDetectionParameters` in seconds and the sensor rate:
n = round(window_s · rate_hz) + 1 samples (the window spans `window_s` from its first to
its last sample), which gives the thesis's v = 11, w = 101 at its ~33.3 Hz. Before w
samples exist, the signal is taken as constant at its first value (edge padding), so the
filter starts at zero; the recorded (`filter_force`) and streaming (`MedianDerivativeFilter`)
forms give identical values.

A linear drift of slope s [N/s] gives f̂ ≈ s · (long_window_s - short_window_s) / 2, so with
the default parameters drifts below F_max / 1.35 s ≈ 0.15 N/s never fire.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import mujoco
import numpy as np

from perception.parameters import FALL_DETECTION, FallDetectionParameters
from perception.support_graph import SupportEdge, SupportGraph, SupportKind


def window_samples(window_s: float, rate_hz: float) -> int:
    """Samples in a window spanning `window_s` at `rate_hz` (thesis: 0.3 s -> 11 at 33.3 Hz)."""
    if window_s <= 0.0 or rate_hz <= 0.0:
        raise ValueError(f"window_s and rate_hz must be > 0, got {window_s} and {rate_hz}")
    return int(round(window_s * rate_hz)) + 1


@dataclass(frozen=True)
class FilterWindows:
    """Median window lengths [samples]; `short` = v, `long` = w, with v < w."""

    short: int
    long: int

    def __post_init__(self) -> None:
        if not 1 <= self.short < self.long:
            raise ValueError(f"need 1 <= short < long samples, got {self.short}, {self.long}")

    @classmethod
    def from_parameters(
        cls, rate_hz: float, params: FallDetectionParameters = FALL_DETECTION
    ) -> FilterWindows:
        return cls(
            window_samples(params.short_window_s, rate_hz),
            window_samples(params.long_window_s, rate_hz),
        )


def filter_force(force_z_n: np.ndarray, windows: FilterWindows) -> np.ndarray:
    """f̂ of a recorded force signal, shape (K,) -> (K,) [N] (vectorized)."""
    force = np.asarray(force_z_n, dtype=float)
    if force.ndim != 1:
        raise ValueError(f"force_z_n must have shape (K,), got {force.shape}")
    if force.size == 0:
        return np.zeros(0)
    padded = np.concatenate([np.full(windows.long - 1, force[0]), force])
    long_median = np.median(np.lib.stride_tricks.sliding_window_view(padded, windows.long), axis=1)
    short_view = np.lib.stride_tricks.sliding_window_view(
        padded[windows.long - windows.short:], windows.short
    )
    return np.median(short_view, axis=1) - long_median


class MedianDerivativeFilter:
    """The same filter, online: `update(f)` takes one sample and returns f̂(k) [N]."""

    def __init__(self, windows: FilterWindows):
        self.windows = windows
        self._samples: deque[float] = deque(maxlen=windows.long)
        self.peak_n = -np.inf
        """Largest f̂ so far (FT.MaxForceValue.z of Algorithm 5)."""

    @classmethod
    def from_parameters(
        cls, rate_hz: float, params: FallDetectionParameters = FALL_DETECTION
    ) -> MedianDerivativeFilter:
        return cls(FilterWindows.from_parameters(rate_hz, params))

    def update(self, force_z_n: float) -> float:
        if not self._samples:
            self._samples.extend([float(force_z_n)] * self.windows.long)
        else:
            self._samples.append(float(force_z_n))
        values = np.fromiter(self._samples, dtype=float, count=self.windows.long)
        filtered = float(np.median(values[-self.windows.short:]) - np.median(values))
        self.peak_n = max(self.peak_n, filtered)
        return filtered


@dataclass(frozen=True)
class FallDetection:
    """Outcome of the detector on one recording."""

    fired: bool
    peak_n: float
    """max_k f̂(k) [N] (0 for an empty recording)."""
    time_s: float | None
    """Time of the first sample with f̂ > F_max, from the first sample [s]; None if not fired."""


def detect_fall(
    force_z_n: np.ndarray, rate_hz: float, params: FallDetectionParameters = FALL_DETECTION
) -> FallDetection:
    """Algorithm 5's test `FT.MaxForceValue.z > F_max` on a recorded signal, shape (K,) [N]."""
    filtered = filter_force(force_z_n, FilterWindows.from_parameters(rate_hz, params))
    if filtered.size == 0:
        return FallDetection(False, 0.0, None)
    above = np.flatnonzero(filtered > params.force_threshold_n)
    time_s = float(above[0] / rate_hz) if above.size else None
    return FallDetection(bool(above.size), float(filtered.max()), time_s)


def apply_fall_outcome(
    graph: SupportGraph, hand: str, target: str, supporting: str, detection: FallDetection
) -> tuple[SupportGraph, SupportGraph]:
    """Algorithm 5's result: (G_new, G_corr) after acting on `target` while securing `supporting`.

    Fired: G_new = G ∪ {(hand, S)} (the hand now holds S), G_corr = G (SUPP(T, S) was real).
    Not fired: G_new = G_corr = G \\ {(T, S)} (the uncertain edge did not exist).
    """
    for name in (target, supporting):
        if name not in graph.objects:
            raise KeyError(f"{name!r} is not in the support graph; objects: {list(graph.objects)}")
    if detection.fired:
        objects = graph.objects if hand in graph.objects else (*graph.objects, hand)
        held = SupportEdge(hand, supporting, 1.0, SupportKind.CONTACT)
        kept = tuple(e for e in graph.edges if (e.supporter, e.supported) != (hand, supporting))
        return SupportGraph(objects, (*kept, held)), graph
    corrected = SupportGraph(
        graph.objects,
        tuple(e for e in graph.edges if (e.supporter, e.supported) != (target, supporting)),
    )
    return corrected, corrected


def wrist_force_along_gravity_n(model: mujoco.MjModel, data: mujoco.MjData, side: str) -> float:
    """Load on the `side` hand along gravity [N] from sensor `ft_{side}_force`.

    MuJoCo's force sensor gives the force the forearm exerts on the hand, in the `ft_{side}`
    site frame; the load along gravity is minus its world component along gravity, so a
    resting hand reads its own weight and an object falling on it raises the reading.
    """
    force_in_site = data.sensor(f"ft_{side}_force").data
    force_in_world = data.site(f"ft_{side}").xmat.reshape(3, 3) @ force_in_site
    gravity = np.asarray(model.opt.gravity, dtype=float)
    down = gravity / np.linalg.norm(gravity)
    return float(-force_in_world @ down)
