"""The robot attached to a scene's world."""

import mujoco
import numpy as np
import pytest

from perception.scene import Scene
from robot.hand_frames import FINGERS_DOWN_AXES, FINGERS_DOWN_TILT_RAD, fingers_down_rotation
from robot.ik import arm_solver
from robot.models.hands import HAND_GEOMETRY
from robot.scene_world import (
    START_KEY,
    RobotHandles,
    arm_limit_distance_rad,
    build_robot_world,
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


@pytest.mark.parametrize("robot", ["armar6", "armar3"])
def test_start_posture_has_fingers_down_hands_above_the_table_off_the_limits(robot) -> None:
    world = build_robot_world(two_stack(), robot)
    data = new_robot_data(world)
    for side, y in (("left", 0.30), ("right", -0.30)):
        site = data.site(f"tcp_{side}")
        np.testing.assert_allclose(site.xpos, [0.35, y, TABLE_TOP_Z_M + 0.20], atol=2e-3)
        # the fingers-down hand of some heading, not the zero posture
        down = site.xmat.reshape(3, 3) @ _tcp_axis(robot, side, "down")
        assert down[2] < -0.7
        assert arm_limit_distance_rad(robot, side, world.model, data.qpos) > 0.1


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


def _tcp_axis(robot: str, side: str, which: str) -> np.ndarray:
    """A FINGERS_DOWN_AXES palm axis expressed in the TCP frame."""
    site = build_robot_world(two_stack(), robot).model.site(f"tcp_{side}")
    palm_to_tcp = np.zeros(9)
    mujoco.mju_quat2Mat(palm_to_tcp, site.quat)
    down, heading = FINGERS_DOWN_AXES[robot]
    return palm_to_tcp.reshape(3, 3).T @ np.array(down if which == "down" else heading)


@pytest.mark.parametrize("side", ["left", "right"])
def test_armar3_hand_is_pitched_fingertips_forward_and_closes_horizontally(side) -> None:
    tilt = FINGERS_DOWN_TILT_RAD["armar3"]
    assert 0.5 < tilt < 0.9
    model = build_robot_world(two_stack(), "armar3").model
    site = model.site(f"tcp_{side}")
    palm_to_tcp = np.zeros(9)
    mujoco.mju_quat2Mat(palm_to_tcp, site.quat)
    closing_in_tcp = palm_to_tcp.reshape(3, 3).T @ np.array(HAND_GEOMETRY["armar3"].closing_axis)
    for heading in (-0.8, 0.0, 0.6):
        rotation = fingers_down_rotation("armar3", side, heading)
        np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)
        forward = np.array([np.cos(heading), np.sin(heading), 0.0])
        down = rotation @ _tcp_axis("armar3", side, "down")
        expected = np.cos(tilt) * np.array([0.0, 0.0, -1.0]) + np.sin(tilt) * forward
        np.testing.assert_allclose(down, expected, atol=1e-12)
        assert abs((rotation @ closing_in_tcp)[2]) < 1e-12  # the fingers close horizontally


def test_armar3_reaches_the_table_front_on_each_side() -> None:
    """Fingertips 1.5 cm above the table, x 0.4-0.7 m, from its own side to the midline."""
    scene = two_stack()
    z = TABLE_TOP_Z_M + 0.085
    right = np.array([[0.4, -0.25, z], [0.55, -0.1, z], [0.7, -0.2, z], [0.5, 0.0, z]])
    left = right * [1, -1, 1]
    assert reachable_mask(scene, "armar3", "right", right).all()
    assert reachable_mask(scene, "armar3", "left", left).all()


def test_armar6_reaches_the_table_front_with_both_hands() -> None:
    scene = two_stack()
    points = np.array([[x, y, TABLE_TOP_Z_M + 0.07] for x in (0.55, 0.65, 0.75)
                       for y in (-0.2, 0.0, 0.2)])
    for side in ("left", "right"):
        assert reachable_mask(scene, "armar6", side, points).all()
    assert not reachable_mask(scene, "armar6", "left", np.array([[2.0, 0.0, 0.92]])).any()


def test_ik_spec_exposes_the_table_to_the_ik_collision_limit() -> None:
    solver = arm_solver("armar6", "left", spec=ik_spec(two_stack(), "armar6"))
    pairs = solver._collision_pairs()
    assert len(solver.limits) == 2 and len(pairs) == 3  # arms; hands-table; upper arm-table
    table = solver.model.geom("table").id
    upper_arm = {solver.model.body(solver.model.geom_bodyid[g]).name for g in pairs[2][0]}
    assert pairs[2][1] == [table] and upper_arm == {"arm_t12_r0", "arm_t45_r0"}


@pytest.mark.parametrize("robot", ["armar6", "armar3"])
def test_head_camera_looks_down_at_the_table(robot: str) -> None:
    from robot.scene_world import build_robot_world, new_robot_data
    from tests.robot.scenes import two_stack

    world = build_robot_world(two_stack(), robot)
    data = new_robot_data(world)
    camera = world.model.camera("head_depth").id
    axes = data.cam_xmat[camera].reshape(3, 3)
    view, up = -axes[:, 2], axes[:, 1]
    assert view[0] > 0.3 and view[2] < -0.5  # forward and clearly down
    assert abs(up[1]) < 0.1  # image not rolled
