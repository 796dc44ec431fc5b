"""Which arm could do each candidate push, from the robot's reach map (issue 18 item 2).

The hand's path of a candidate (d, e) is the push skill's: the TCP stops
`PUSH.hand_half_width_m` behind e at the push height over the object's bottom (as
`planner.execution.robot_push_plan.push_end_m` puts it), and starts on the push line with the hand's
leading face `PUSH.approach_offset_m` before the object (`robot.skills.push.push_waypoints`).
`robot.reach_map.push_arms` says which arm reaches its pre-pose, start, middle and end
at one of the skill's hand yaws.
"""

from collections.abc import Sequence

import numpy as np

from perception.scene import Scene
from planner.refinement.push_sampling import PushCandidate
from robot.reach_map import ReachMap, push_arms
from robot.skills.push import PUSH, push_tcp_height_m

__all__ = ["candidate_arms", "hand_path_m", "hand_paths_m", "reachable", "reachable_mask"]


def hand_path_m(robot: str, candidate: PushCandidate,
                scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """The TCP's start and end, each shape (3,), of `candidate` pushing in `scene`."""
    begins, ends = hand_paths_m(robot, [candidate], scene)
    return begins[0], ends[0]


def hand_paths_m(robot: str, candidates: Sequence[PushCandidate],
                 scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """`hand_path_m` of every candidate at once: starts and ends, each shape (N, 3)."""
    directions = np.array([c.push.direction for c in candidates], dtype=float)
    ends = np.array([c.push.end_m for c in candidates], dtype=float)
    ends = ends - directions * PUSH.hand_half_width_m
    begins = np.empty_like(ends)
    moved = np.array([c.moved for c in candidates])
    for name in np.unique(moved):  # one footprint per pushed object
        obj = scene.object(str(name))
        rows = np.flatnonzero(moved == name)
        d = directions[rows]
        ends[rows, 2] = obj.bottom_z_m + push_tcp_height_m(robot)
        centre = np.asarray(obj.pose.position_m, dtype=float)
        corners = np.asarray(obj.footprint().exterior.coords)[:, :2] - centre[:2]
        back = (corners @ -d[:, :2].T).max(axis=0) + PUSH.hand_half_width_m + \
            PUSH.approach_offset_m
        along = np.einsum("ij,ij->i", ends[rows, :2] - centre[:2], d[:, :2])
        begins[rows] = ends[rows] - d * (along + back)[:, None]
        begins[rows, 2] = ends[rows, 2]
    return begins, ends


def candidate_arms(reach: ReachMap, candidates: Sequence[PushCandidate],
                   scene: Scene) -> np.ndarray:
    """Shape (N, arms) bool: which arm's reach covers each candidate's hand path."""
    if not candidates:
        return np.zeros((0, 2), dtype=bool)
    begins, ends = hand_paths_m(reach.robot, candidates, scene)
    directions = np.array([c.push.direction[:2] for c in candidates], dtype=float)
    return push_arms(reach, begins, ends, directions)


def reachable_mask(config, candidates: Sequence[PushCandidate], scene: Scene) -> np.ndarray:
    """(N,) whether an arm can follow each candidate in `scene` under `config.reach` (a
    `RefinementConfig`), in one batch; all True when it has none."""
    if config.reach is None or not candidates:
        return np.ones(len(candidates), dtype=bool)
    return candidate_arms(config.reach, candidates, scene).any(axis=1)


def reachable(config, candidates: Sequence[PushCandidate], scene: Scene) -> list[PushCandidate]:
    """The `candidates` an arm can follow in `scene` (`reachable_mask`)."""
    mask = reachable_mask(config, candidates, scene)
    return [c for c, ok in zip(candidates, mask, strict=True) if ok]
