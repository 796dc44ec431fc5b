"""Which arm could do each candidate push, from the robot's reach map (issue 18 item 2).

The hand's path of a candidate (d, e) is the push skill's: the TCP stops
`PUSH.hand_half_width_m` behind e at the push height over the object's bottom
(`planner.robot_push_plan.push_end_m`), and starts on the push line with the hand's
leading face `PUSH.approach_offset_m` before the object (`robot.skills.push.push_waypoints`).
`robot.reach_map.push_arms` says which arm reaches its pre-pose, start, middle and end
at one of the skill's hand yaws.
"""

from collections.abc import Sequence

import numpy as np

from perception.scene import Scene
from planner.push_sampling import PushCandidate
from planner.robot_push_plan import push_end_m
from robot.reach_map import ReachMap, push_arms
from robot.skills.push import PUSH, extent_along_m

__all__ = ["candidate_arms", "hand_path_m", "reachable"]


def hand_path_m(robot: str, candidate: PushCandidate,
                scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """The TCP's start and end, each shape (3,), of `candidate` pushing in `scene`."""
    obj = scene.object(candidate.moved)
    d = np.asarray(candidate.push.direction, dtype=float)
    end = push_end_m(robot, candidate.push, obj)
    centre = np.asarray(obj.pose.position_m, dtype=float)
    back = extent_along_m(obj, -d) + PUSH.hand_half_width_m + PUSH.approach_offset_m
    begin = end - d * float((end - centre)[:2] @ d[:2] + back)
    begin[2] = end[2]
    return begin, end


def candidate_arms(reach: ReachMap, candidates: Sequence[PushCandidate],
                   scene: Scene) -> np.ndarray:
    """Shape (N, arms) bool: which arm's reach covers each candidate's hand path."""
    if not candidates:
        return np.zeros((0, 2), dtype=bool)
    paths = [hand_path_m(reach.robot, c, scene) for c in candidates]
    begin = np.array([b for b, _ in paths])
    end = np.array([e for _, e in paths])
    directions = np.array([c.push.direction[:2] for c in candidates], dtype=float)
    return push_arms(reach, begin, end, directions)


def reachable(config, candidates: Sequence[PushCandidate], scene: Scene) -> list[PushCandidate]:
    """The `candidates` an arm can follow in `scene` under `config.reach` (a
    `RefinementConfig`); all of them when it has none."""
    if config.reach is None or not candidates:
        return list(candidates)
    arms = candidate_arms(config.reach, candidates, scene).any(axis=1)
    return [c for c, ok in zip(candidates, arms, strict=True) if ok]
