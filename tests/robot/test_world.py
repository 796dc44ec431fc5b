"""World builder and settling."""

import mujoco
import numpy as np
import pytest

from perception.pose import Pose
from perception.primitives import Cylinder, Sphere
from perception.rotations import quat_from_yaw
from perception.scene import Scene, SceneObject
from robot.physics import PHYSICS
from robot.settle import RestCriteria, build_and_settle, settle
from robot.world import build_world
from tests.robot.scenes import TABLE, TABLE_TOP_Z_M, box, two_stack


def test_objects_become_free_bodies_with_their_physical_properties() -> None:
    scene = Scene(TABLE, (
        box("b", (0.2, 0.1, 0.05), 0.6, 0.0, TABLE_TOP_Z_M, 0.7, (0.03, 0.0, 0.0)),
        SceneObject("c", Cylinder(0.04, 0.12), Pose([0.6, 0.3, 0.91], quat_from_yaw(0.0)), 0.2,
                    friction=0.9),
        SceneObject("s", Sphere(0.05), Pose([0.8, -0.3, 0.90], [1, 0, 0, 0]), 0.1),
    ))
    world = build_world(scene)
    model = world.model
    assert model.opt.timestep == PHYSICS.timestep_s
    for obj in scene.objects:
        body = model.body(obj.name)
        assert body.mass[0] == pytest.approx(obj.mass_kg)
        np.testing.assert_allclose(body.ipos, obj.com_offset_m)
        assert model.geom(obj.name).friction[0] == pytest.approx(obj.friction)
    assert model.nq == 7 * 3
    np.testing.assert_allclose(world.object_qpos(world.new_data())[:, :3], scene.positions_m())


def test_stable_two_stack_settles_where_placed() -> None:
    world, data, result = build_and_settle(two_stack())
    assert result.at_rest and result.moving == ()
    settled = world.object_poses(data)
    np.testing.assert_allclose(settled["bottom"].position_m, [0.6, 0.0, 0.90], atol=1.5e-3)
    np.testing.assert_allclose(settled["top"].position_m, [0.6, 0.0, 0.99], atol=2e-3)
    for pose in settled.values():
        assert abs(pose.quat_wxyz[0]) > np.cos(np.deg2rad(0.5) / 2)  # turned < 0.5 degrees


def test_settle_reports_objects_still_moving_at_the_time_limit() -> None:
    dropped = Scene(TABLE, (
        box("resting", (0.1, 0.1, 0.1), 0.6, 0.2, TABLE_TOP_Z_M),
        box("falling", (0.1, 0.1, 0.1), 0.6, -0.2, TABLE_TOP_Z_M + 0.6),
    ))
    world = build_world(dropped)
    data = world.new_data()
    result = settle(world, data, RestCriteria(max_time_s=0.25, hold_s=0.1))
    assert not result.at_rest
    assert result.moving == ("falling",)
    assert result.time_s == pytest.approx(0.25, abs=0.02)


def test_settling_is_deterministic() -> None:
    scene = Scene(TABLE, (box("a", (0.1, 0.1, 0.1), 0.6, 0.0, TABLE_TOP_Z_M + 0.05),))
    runs = []
    for _ in range(2):
        world, data, _ = build_and_settle(scene)
        runs.append(data.qpos.copy())
    np.testing.assert_array_equal(runs[0], runs[1])


def test_world_steps_without_warnings() -> None:
    world, data, _ = build_and_settle(two_stack())
    assert all(data.warning[i].number == 0 for i in range(len(data.warning)))
    mujoco.mj_step(world.model, data, nstep=100)
    assert np.isfinite(data.qpos).all()
