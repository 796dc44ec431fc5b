"""How sure the robot is of a goal decision it makes from one noisy look."""

import dataclasses
import re

import numpy as np

from perception.pose import Pose
from perception.scene import Scene
from planner.abstraction.grounding import HiddenState
from planner.refinement.plan_refinement import goal_holds
from planner.refinement.refinement_context import RefinementContext

__all__ = ["goal_is_close", "goal_words"]

_SHIFTS = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])


def goal_words(goal_text: str) -> set[str]:
    """The lower-case names a PDDL goal mentions (predicates and objects alike)."""
    return set(re.findall(r"[\w-]+", goal_text.lower()))


def goal_is_close(context: RefinementContext, scene: Scene, hidden: HiddenState,
                  margin_m: float) -> bool:
    """Whether moving one object the goal names by `margin_m` along x or y flips the goal's
    verdict in `scene`: an object within a centimetre of a region's border, say."""
    holds = goal_holds(context, scene, hidden=hidden)
    named = goal_words(context.goal_text)
    for k, obj in enumerate(scene.objects):
        if obj.name.lower() not in named:
            continue
        for shift in _SHIFTS * margin_m:
            moved = obj.with_pose(Pose(obj.pose.position_m + [*shift, 0.0],
                                       obj.pose.quat_wxyz))
            objects = (*scene.objects[:k], moved, *scene.objects[k + 1:])
            if goal_holds(context, dataclasses.replace(scene, objects=objects),
                          hidden=hidden) != holds:
                return True
    return False
