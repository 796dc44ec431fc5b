"""Δq_min against the hand yaw (thesis Fig. 5.8): `robot.skills.push_yaw_profile`."""

import dataclasses

import numpy as np
import pytest

from perception.scene import Scene
from robot.scene_world import RobotHandles, build_robot_world, new_robot_data
from robot.skills.push import PUSH, plan_push, push_for_displacement, push_plans
from robot.skills.push_yaw_profile import yaw_profile
from tests.robot.scenes import TABLE, TABLE_TOP_Z_M, box

YAWS = 9  # every 22.5°: the same properties as 37 samples, at a quarter of the planning


@pytest.mark.slow
def test_the_profile_holds_every_plan_and_peaks_at_plan_pushs_choice() -> None:
    scene = Scene(TABLE, (box("cube", (0.08, 0.08, 0.08), 0.6, 0.1, TABLE_TOP_Z_M),))
    world = build_robot_world(scene, "armar6")
    data = new_robot_data(world)
    obj = world.current_scene(data).object("cube")
    posture = RobotHandles.from_model(world.model, "armar6").posture(data)
    d = np.array([0.0, 1.0, 0.0])
    end = push_for_displacement(obj, d, 0.06)
    profile = yaw_profile("armar6", world, obj, d, end, posture, YAWS)

    np.testing.assert_allclose(profile.yaws_rad, np.linspace(-np.pi / 2, np.pi / 2, YAWS))
    fine = dataclasses.replace(PUSH, yaw_samples=YAWS)
    plans = push_plans("armar6", world, obj, d, end, posture, fine)
    assert plans, "the cube in front of the robot is pushable"
    feasible = {(p.arm, int(np.argmin(np.abs(profile.yaws_rad - p.yaw_rad)))) for p in plans}
    for arm, values in profile.min_limit_distance_rad.items():
        assert values.shape == (YAWS,)
        for k, value in enumerate(values):
            # a value exactly where that arm has a plan, the best of its plans there
            assert np.isfinite(value) == ((arm, k) in feasible)
            if np.isfinite(value):
                there = [p.min_limit_distance_rad for p in plans
                         if p.arm == arm and np.isclose(p.yaw_rad, profile.yaws_rad[k])]
                assert value == pytest.approx(max(there))
    chosen = plan_push("armar6", world, obj, d, end, posture, fine)
    peak = max(np.nanmax(v) for v in profile.min_limit_distance_rad.values()
               if np.isfinite(v).any())
    assert peak == pytest.approx(chosen.min_limit_distance_rad)
    assert (profile.best.arm, profile.best.yaw_rad) == (chosen.arm, chosen.yaw_rad)
    assert profile.time_s > 0.0


def test_fewer_than_two_yaws_are_refused() -> None:
    with pytest.raises(ValueError, match="yaw_samples"):
        yaw_profile("armar6", None, None, (1, 0, 0), (0.6, 0, 0.9), {}, 1)
