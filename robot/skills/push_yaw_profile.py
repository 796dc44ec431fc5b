"""Δq_min against the hand yaw for each arm, for one push (thesis §5.2.3, Fig. 5.8).

`push_plans` over finely sampled yaws (`PushOptions.yaw_samples`, default here 37: every
5° of [-π/2, π/2]), kept per arm and yaw as the best Δq_min over the IK solutions and
transits found there; NaN where that arm has no plan at that yaw. The largest value is
`plan_push`'s choice with the same yaw samples (§5.2.3's arg max).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from perception.scene import SceneObject
from robot.models.robot_data import SIDES, RobotName, Side
from robot.skills.push import PUSH, PushOptions, PushPlan, push_plans
from robot.world import World

__all__ = ["YAW_PROFILE_SAMPLES", "YawProfile", "yaw_profile"]

YAW_PROFILE_SAMPLES = 37


@dataclass(frozen=True)
class YawProfile:
    """Best Δq_min per arm and hand yaw for one push."""

    yaws_rad: np.ndarray
    """Hand yaws relative to the push direction, shape (Y,)."""
    min_limit_distance_rad: dict[Side, np.ndarray]
    """Arm -> best Δq_min at each yaw, shape (Y,); NaN where the arm has no plan."""
    best: PushPlan | None
    """The plan of largest Δq_min (`plan_push`'s choice); None when no arm can push."""
    time_s: float
    """Wall time of the planning."""

    def __post_init__(self) -> None:
        for array in (self.yaws_rad, *self.min_limit_distance_rad.values()):
            array.setflags(write=False)


def yaw_profile(
    robot: RobotName, world: World, obj: SceneObject, direction, end_m,
    posture: dict[str, float], yaw_samples: int = YAW_PROFILE_SAMPLES,
    options: PushOptions = PUSH,
) -> YawProfile:
    """The profile of the push of `obj` along `direction` to the TCP endpoint `end_m`, the
    robot at `posture` in `world`, over `yaw_samples` yaws (the rest of `options` as given)."""
    if yaw_samples < 2:
        raise ValueError(f"yaw_samples: found {yaw_samples}, expected at least 2")
    t0 = time.perf_counter()
    fine = dataclasses.replace(options, yaw_samples=yaw_samples)
    plans = push_plans(robot, world, obj, direction, end_m, posture, fine)
    yaws = np.linspace(-np.pi / 2, np.pi / 2, yaw_samples)
    curves = {side: np.full(yaw_samples, np.nan) for side in SIDES}
    for plan in plans:
        k = int(np.argmin(np.abs(yaws - plan.yaw_rad)))
        curves[plan.arm][k] = np.fmax(curves[plan.arm][k], plan.min_limit_distance_rad)
    return YawProfile(yaws, curves, plans[0] if plans else None, time.perf_counter() - t0)
