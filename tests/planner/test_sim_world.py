"""The run's simulated world: the robot's push is planned once, from the perceived scene, and
the same motion is tried in dry runs and then done in the world."""

from pathlib import Path

import numpy as np
import pytest

from planner.push_sampling import PushCandidate
from planner.scenario import load_scenario
from planner.sim_world import SimWorld
from prediction.push.trajectory import PushAction

SCENARIO = Path(__file__).parents[2] / "scenarios" / "default.yaml"


@pytest.fixture(scope="module")
def world() -> SimWorld:
    return SimWorld(load_scenario(SCENARIO), "robot")


def _sponge_push(world: SimWorld, travel_m: float = 0.06) -> PushCandidate:
    """The sponge pushed away from the robot (+x) by `travel_m`."""
    sponge = world.visible_scene().object("sponge")
    d = np.array([1.0, 0.0, 0.0])
    centre = np.asarray(sponge.pose.position_m)
    end = centre - d * 0.05 + d * travel_m  # the hand's face: behind the sponge, then on
    goal = centre + d * travel_m
    return PushCandidate(0, "sponge", PushAction(d, end), travel_m, (goal[0], goal[1]))


def test_a_dry_run_follows_the_plan_and_leaves_the_world_as_it_was(world: SimWorld) -> None:
    perceived = world.visible_scene()
    candidate = _sponge_push(world)
    plan = world.push_plan(candidate, perceived)
    assert plan is not None
    # the arm stops where the candidate puts the hand, at the push height
    np.testing.assert_allclose(plan.waypoints_m[plan.end_index],
                               world.push_end_m(candidate, perceived), atol=1e-9)
    qpos = world.data.qpos.copy()
    start, outcome, after = world.dry_run_in(plan, perceived)
    np.testing.assert_array_equal(world.data.qpos, qpos)
    assert outcome.success, outcome.reason
    moved_m = (np.asarray(after.object("sponge").pose.position_m)
               - np.asarray(start.object("sponge").pose.position_m))
    assert moved_m[0] > 0.02 and abs(moved_m[1]) < 0.03, moved_m
    # the same motion, done in the world the dry run was built like, ends where it did
    real = world.push_with_robot(plan)
    assert real.success, real.reason
    np.testing.assert_allclose(world.visible_scene().object("sponge").pose.position_m,
                               after.object("sponge").pose.position_m, atol=0.01)
