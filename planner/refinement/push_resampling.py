"""More push candidates around earlier ones (the second round of thesis Algorithm 6's
sampling, `planner.refinement.action_attempts`): aimed past near misses, or shorter along
the least harmful pushes."""

import numpy as np

from perception.scene import Scene
from planner.pddl.symbolic import GroundAction
from planner.refinement.push_sampling import (
    SAMPLING,
    PushCandidate,
    SamplingConfig,
    candidate_along,
    moved_object,
)

__all__ = ["resample_around", "resample_free_around"]


def resample_around(
    action: GroundAction,
    scene: Scene,
    scene_names: dict[str, str],
    rng: np.random.Generator,
    n: int,
    near_misses: list[tuple[PushCandidate, np.ndarray]],
    first_index: int,
    config: SamplingConfig = SAMPLING,
) -> list[PushCandidate]:
    """`n` candidates around near misses: (candidate, predicted centre xy of the pushed
    object). Each aims at its old aim corrected by the predicted error (aim + gain * (aim -
    predicted), so a push that fell short aims further), with a little noise."""
    if not near_misses:
        return []
    moved = moved_object(action, scene_names)
    obj = scene.object(moved)
    centre = obj.pose.position_m[:2]
    low, high = config.travel_range_m
    candidates = []
    for k in range(n):
        seed, predicted = near_misses[k % len(near_misses)]
        aim = np.asarray(seed.goal_xy_m)
        goal = aim + config.correction_gain * (aim - np.asarray(predicted)[:2])
        goal = goal + rng.normal(0.0, config.resample_goal_m, size=2)
        offset = goal - centre
        yaw = float(np.arctan2(offset[1], offset[0]) + rng.normal(0.0, config.resample_yaw_rad))
        travel = float(np.clip(offset @ [np.cos(yaw), np.sin(yaw)], low, high))
        candidates.append(candidate_along(first_index + k, moved, obj, yaw, travel, goal, rng,
                                          config, scene.table.top_z_m))
    return candidates


def resample_free_around(
    scene: Scene,
    moved: str,
    rng: np.random.Generator,
    n: int,
    seeds: list[PushCandidate],
    first_index: int,
    min_travel_m: float,
    config: SamplingConfig = SAMPLING,
) -> list[PushCandidate]:
    """push / push-secured: `n` candidates near `seeds` (pushes that moved something else
    too much), each along its seed's direction with a little noise and shorter, between
    `min_travel_m` and the seed's travel: a narrow set of safe pushes is found by looking
    where the least harmful ones pointed."""
    if not seeds:
        return []
    obj = scene.object(moved)
    centre = obj.pose.position_m[:2]
    candidates = []
    for k in range(n):
        seed = seeds[k % len(seeds)]
        d0 = np.asarray(seed.push.direction[:2])
        yaw = float(np.arctan2(d0[1], d0[0]) + rng.normal(0.0, config.resample_yaw_rad))
        travel = float(rng.uniform(min_travel_m, max(min_travel_m, seed.travel_m)))
        goal = centre + np.array([np.cos(yaw), np.sin(yaw)]) * travel
        candidates.append(candidate_along(first_index + k, moved, obj, yaw, travel, goal, rng,
                                          config, scene.table.top_z_m))
    return candidates
