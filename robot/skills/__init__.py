"""Robot skills executed in a MuJoCo world with the robot in it."""

from robot.skills.push import (
    PushOptions,
    PushOutcome,
    PushPlan,
    PushStatus,
    execute_push,
    plan_push,
)

__all__ = ["PushOptions", "PushOutcome", "PushPlan", "PushStatus", "execute_push", "plan_push"]
