"""Rigid push simulation and push data generation (thesis §4.1.1-4.1.2)."""

from prediction.push.hand import ARMAR6_HAND, PADDLE_HAND, HandGeometry
from prediction.push.simulate import (
    PUSH_REST,
    PushOutcome,
    PushSimulator,
    benchmark_simulate,
    simulate_push,
)
from prediction.push.trajectory import PUSH_MOTION, PushAction, PushMotion

__all__ = [
    "ARMAR6_HAND", "PADDLE_HAND", "PUSH_MOTION", "PUSH_REST", "HandGeometry", "PushAction",
    "PushMotion", "PushOutcome", "PushSimulator", "benchmark_simulate", "simulate_push",
]
