"""The hand paths refinement asks the reach map about are the push skill's own."""

import numpy as np

from perception.scene import Scene
from planner.execution.robot_push_plan import push_end_m
from planner.refinement.push_reach import candidate_arms, hand_paths_m
from planner.refinement.push_sampling import sample_detours
from robot.reach_map import load_reach_map
from robot.skills.push import PUSH, push_waypoints
from tests.planner.test_refinement import TABLE, box


def scene() -> Scene:
    return Scene(TABLE, (box("a", 0.55, 0.1, yaw=0.4),
                         box("b", 0.7, -0.15, size=(0.12, 0.05, 0.08))))


def test_the_batched_hand_paths_are_the_push_skills_waypoints() -> None:
    world = scene()
    rng = np.random.default_rng(3)
    candidates = [c for o in world.objects for c in sample_detours(world, o.name, rng, 40, 0)]
    begins, ends = hand_paths_m("armar6", candidates, world)
    for candidate, begin, end in zip(candidates, begins, ends, strict=True):
        obj = world.object(candidate.moved)
        tcp_end = push_end_m("armar6", candidate.push, obj)
        np.testing.assert_allclose(end, tcp_end, atol=1e-9)
        path, _ = push_waypoints(obj, candidate.push.direction, tcp_end)
        pre_pose = path[0]  # the pre-pose is PUSH.pre_height_m above the start
        np.testing.assert_allclose(begin, pre_pose - [0.0, 0.0, PUSH.pre_height_m], atol=1e-9)


def test_moving_every_object_out_of_reach_leaves_no_arm() -> None:
    world = scene()
    candidates = sample_detours(world, "a", np.random.default_rng(0), 20, 0)
    reach = load_reach_map("armar6", TABLE)
    assert candidate_arms(reach, candidates, world).any()
    far = Scene(TABLE, tuple(o.with_pose(type(o.pose)(o.pose.position_m + [2.0, 0.0, 0.0],
                                                       o.pose.quat_wxyz))
                             for o in world.objects))
    shifted = [type(c)(c.index, c.moved, type(c.push)(c.push.direction,
                                                       np.asarray(c.push.end_m) + [2.0, 0, 0]),
                       c.travel_m, c.goal_xy_m) for c in candidates]
    assert not candidate_arms(reach, shifted, far).any()
