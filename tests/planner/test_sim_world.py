"""The robot's body in the run's world: a push planned in the robot's model of the scene and
dry-run there leaves the world as it was, and predicts the push the robot then does."""

from pathlib import Path

import numpy as np
import pytest

from planner.execution.robot_body import RobotBody
from planner.execution.sim_world import SimWorld
from planner.refinement.push_sampling import PushCandidate
from planner.scenario.loading import load_scenario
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
    perceived = world.visible_scene()  # here the truth stands in for a perfect perception
    candidate = _sponge_push(world)
    body = RobotBody(world)
    qpos = world.data.qpos.copy()
    plan = body.plan_push(candidate, perceived)
    assert plan is not None
    start, outcome, after = body.dry_run(plan, perceived)
    np.testing.assert_array_equal(world.data.qpos, qpos)
    assert outcome.success, outcome.reason
    moved_m = (np.asarray(after.object("sponge").pose.position_m)
               - np.asarray(start.object("sponge").pose.position_m))
    assert moved_m[0] > 0.02 and abs(moved_m[1]) < 0.03, moved_m
    # the same plan followed in the world ends where the dry run did; the outcome the
    # executive gets says nothing of where the objects went
    real = body.push(plan)
    assert real.success, real.reason
    assert real.object_poses == {}
    np.testing.assert_allclose(world.visible_scene().object("sponge").pose.position_m,
                               after.object("sponge").pose.position_m, atol=0.01)


def test_planning_and_dry_runs_share_one_compiled_model_of_a_scene(
        world: SimWorld, monkeypatch: pytest.MonkeyPatch) -> None:
    """The perceived scene is compiled once for the push's planning and all its dry runs,
    whose data each start from the same settled copy."""
    import robot.scene_world

    built = []
    build = robot.scene_world.build_robot_world
    monkeypatch.setattr(robot.scene_world, "build_robot_world",
                        lambda *args: built.append(args) or build(*args))
    perceived = world.visible_scene()
    body = RobotBody(world)
    plan = body.plan_push(_sponge_push(world), perceived)
    first = body.dry_run(plan, perceived)[2]
    second = body.dry_run(plan, perceived)[2]
    assert len(built) == 1
    for name in ("sponge", "small_box", "large_box"):
        np.testing.assert_array_equal(first.object(name).pose.position_m,
                                      second.object(name).pose.position_m)


def test_a_push_whose_arm_would_sweep_another_object_is_left_to_the_dry_run(
        world: SimWorld) -> None:
    """The sweep check sees an object in the arm's way: the same push is planned clear in
    the scene as it is; once a box stands where the hand passes, every plan touches it, and
    the best of them comes back with the box named, for the dry run to judge (which sees
    the box shoved)."""
    import dataclasses

    from perception.pose import Pose
    from perception.primitives import Box
    from perception.scene import Scene, SceneObject

    perceived = world.visible_scene()
    candidate = _sponge_push(world)
    body = RobotBody(world)
    plan = body.plan_push(candidate, perceived)
    assert plan is not None
    where = np.asarray(plan.waypoints_m[plan.pre_index], dtype=float)  # every way passes it
    block = SceneObject("block", Box((0.04, 0.04, 0.04)),
                        Pose(np.array([where[0], where[1], where[2]]), np.array([1, 0, 0, 0.0])),
                        0.1)
    blocked = Scene(perceived.table, (*perceived.objects, block))
    clear, _, nothing, _ = body.plan_push_why(candidate, perceived)
    assert nothing == frozenset()
    touching, why_not, swept, regions = body.plan_push_why(candidate, dataclasses.replace(blocked))
    assert clear is not None and touching is not None
    # each arm says why: the one that reaches would sweep the block
    assert any(reason.endswith("would sweep block") for reason in why_not), why_not
    assert swept == {"block"}
    # where the arm passes low enough to touch the block: over the block, not everywhere
    import shapely

    assert set(regions) == {"block"}
    assert regions["block"].covers(shapely.Point(where[0], where[1]))
    for dx in (0.3, 0.5):  # beyond the hand: the arm never passes there
        assert not regions["block"].intersects(shapely.Point(where[0] + dx, where[1]))
    assert {reason.split(" arm:")[0] for reason in why_not} == {"left", "right"}
    before, _, after = body.dry_run(touching, blocked)
    moved = np.linalg.norm(after.object("block").pose.position_m[:2]
                           - before.object("block").pose.position_m[:2])
    assert moved > 0.03  # the dry run shows the touch: the block is shoved


def test_a_push_out_of_reach_says_for_each_arm_where_the_hand_would_go(world: SimWorld) -> None:
    perceived = world.visible_scene()
    far = world.visible_scene().object("large_box")
    d = np.array([1.0, 0.0, 0.0])
    end = np.asarray(far.pose.position_m) + d * 1.0  # a metre on: past the table's far edge
    candidate = PushCandidate(0, "large_box", PushAction(d, end), 1.0, (end[0], end[1]))
    plan, why_not, _, _ = RobotBody(world).plan_push_why(candidate, perceived)
    assert plan is None
    assert len(why_not) == 2 and all("no IK solution along the push" in r for r in why_not)
    assert [r.split(" arm:")[0] for r in why_not] == ["left", "right"]
