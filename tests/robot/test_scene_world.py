"""The robot attached to a scene's world."""

import mujoco
import numpy as np
import pytest

from perception.scene import Scene
from robot.ik import arm_solver
from robot.scene_world import (
    START_KEY,
    RobotHandles,
    build_robot_world,
    fingers_down_rotation,
    ik_spec,
    new_robot_data,
    reachable_mask,
    start_posture,
)
from robot.settle import settle
from tests.robot.scenes import TABLE, TABLE_TOP_Z_M, box, two_stack


@pytest.mark.parametrize("robot", ["armar6", "armar3"])
def test_world_keeps_robot_and_world_names_and_holds_the_start_posture(robot: str) -> None:
    scene = two_stack()
    world = build_robot_world(scene, robot)
    model = world.model
    for name in ("tcp_left", "tcp_right", "ft_left", "ft_right"):
        model.site(name)
    for name in ("ft_left_force", "ft_right_torque"):
        model.sensor(name)
    model.geom("table_top"), model.body("table"), model.camera("head_depth")
    assert model.opt.timestep == pytest.approx(0.002)
    handles = RobotHandles.from_model(model, robot)
    assert len(handles.joint_names) == model.nu - 2  # every joint actuator, grippers apart
    data = new_robot_data(world)
    np.testing.assert_allclose(world.object_qpos(data)[:, :3], scene.positions_m())
    posture = start_posture(scene, robot)
    np.testing.assert_allclose(handles.q(data), [posture.get(n, 0.0) for n in handles.joint_names])
    np.testing.assert_allclose(data.ctrl[handles.actuator_ids], handles.q(data))
    # nothing of the robot touches the table or the objects at the start
    world_bodies = {model.body(n).id for n in ("table", *scene.names)}
    for contact in data.contact[:data.ncon]:
        bodies = {model.geom_bodyid[contact.geom1], model.geom_bodyid[contact.geom2]}
        assert not (bodies & world_bodies and bodies - world_bodies - {0}), bodies
    q0 = handles.q(data)
    result = settle(world, data)
    assert result.at_rest
    assert np.abs(handles.q(data) - q0).max() < 1e-3
    for side in ("left", "right"):
        assert data.site(f"tcp_{side}").xpos[2] > TABLE_TOP_Z_M + 0.1
    assert model.key(START_KEY).ctrl.shape == (model.nu,)


def test_armar6_start_posture_has_fingers_down_hands_above_the_table() -> None:
    world = build_robot_world(two_stack(), "armar6")
    data = new_robot_data(world)
    for side, y in (("left", 0.30), ("right", -0.30)):
        site = data.site(f"tcp_{side}")
        np.testing.assert_allclose(site.xpos, [0.35, y, TABLE_TOP_Z_M + 0.20], atol=2e-3)


def test_scene_object_named_like_a_robot_body_is_rejected() -> None:
    with pytest.raises(ValueError, match="torso"):
        build_robot_world(Scene(TABLE, (box("torso", (0.1, 0.1, 0.1), 0.6, 0.0, 0.85),)),
                          "armar6")


def test_fingers_down_rotation_points_the_fingers_down_and_is_a_rotation() -> None:
    model = build_robot_world(two_stack(), "armar6").model
    site = model.site("tcp_left")
    palm_to_tcp = np.zeros(9)
    mujoco.mju_quat2Mat(palm_to_tcp, site.quat)
    for heading in (-1.2, 0.0, 0.7):
        rotation = fingers_down_rotation("armar6", "left", heading)
        np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(rotation) == pytest.approx(1.0)
        palm = rotation @ palm_to_tcp.reshape(3, 3).T
        np.testing.assert_allclose(palm @ [0, -1, 0], [0, 0, -1], atol=1e-12)
        np.testing.assert_allclose(palm @ [1, 0, 0], [np.cos(heading), np.sin(heading), 0],
                                   atol=1e-12)


def test_armar6_reaches_the_table_front_with_both_hands() -> None:
    scene = two_stack()
    points = np.array([[x, y, TABLE_TOP_Z_M + 0.07] for x in (0.55, 0.65, 0.75)
                       for y in (-0.2, 0.0, 0.2)])
    for side in ("left", "right"):
        assert reachable_mask(scene, "armar6", side, points).all()
    assert not reachable_mask(scene, "armar6", "left", np.array([[2.0, 0.0, 0.92]])).any()


def test_ik_spec_exposes_the_table_to_the_ik_collision_limit() -> None:
    solver = arm_solver("armar6", "left", spec=ik_spec(two_stack(), "armar6"))
    assert len(solver.limits) == 2 and len(solver._collision_pairs()) == 2
