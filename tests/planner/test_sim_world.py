"""The run's simulated world: a dry run of the robot's push happens in a world of its own,
and predicts the push the robot then does in the world."""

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


def test_a_dry_run_leaves_the_world_as_it_was_and_predicts_the_push(world: SimWorld) -> None:
    perceived = world.visible_scene()
    candidate = _sponge_push(world)
    qpos = world.data.qpos.copy()
    start, outcome, after = world.dry_run_in(candidate, perceived, perceived)
    np.testing.assert_array_equal(world.data.qpos, qpos)
    assert outcome.success, outcome.reason
    moved_m = (np.asarray(after.object("sponge").pose.position_m)
               - np.asarray(start.object("sponge").pose.position_m))
    assert moved_m[0] > 0.02 and abs(moved_m[1]) < 0.03, moved_m
    # the robot's push in the world the dry run was built like ends where the dry run did
    real = world.push_with_robot(candidate, perceived)
    assert real.success, real.reason
    np.testing.assert_allclose(world.visible_scene().object("sponge").pose.position_m,
                               after.object("sponge").pose.position_m, atol=0.01)
