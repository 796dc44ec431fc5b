"""Pinocchio and MuJoCo agree on the TCP and wrist frames; limit distances behave."""

import mujoco
import numpy as np
import pytest

from robot.models.mjcf_builder import build_robot_spec
from robot.models.robot_data import ROBOT_NAMES, load_robot_data
from tests.robot.pinocchio_kinematics import robot_kinematics


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_fk_agrees_with_mujoco(name):
    kin = robot_kinematics(name)
    model = build_robot_spec(name).compile()
    data = mujoco.MjData(model)
    index = kin.qpos_indices(model)
    rng = np.random.default_rng(3)
    for _ in range(50):
        q = kin.random_configuration(rng)
        assert kin.within_limits(q)
        data.qpos[index] = q
        mujoco.mj_kinematics(model, data)
        for frame in ("tcp_left", "tcp_right", "ft_left", "ft_right"):
            pose = kin.frame_pose(q, frame)
            np.testing.assert_allclose(pose[:3, 3], data.site(frame).xpos, atol=1e-6)
            np.testing.assert_allclose(pose[:3, :3], data.site(frame).xmat.reshape(3, 3), atol=1e-6)


def test_armar6_zero_tcp_matches_data():
    kin = robot_kinematics("armar6")
    expected = load_robot_data("armar6").raw["tcp"]["left"]["zero_config_in_world"]["xyz"]
    np.testing.assert_allclose(kin.tcp_pose(kin.neutral(), "left")[:3, 3], expected, atol=1e-6)


def test_armar3_faces_forward():
    kin = robot_kinematics("armar3")
    left = kin.tcp_pose(kin.neutral(), "left")[:3, 3]
    right = kin.tcp_pose(kin.neutral(), "right")[:3, 3]
    assert left[0] > 0.4 and right[0] > 0.4  # hands in front (+x)
    assert left[1] > 0 > right[1]  # left hand on +y


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_jacobian_matches_finite_differences(name):
    kin = robot_kinematics(name)
    q = kin.random_configuration(np.random.default_rng(1))
    jac = kin.frame_jacobian(q, "tcp_left")
    eps = 1e-6
    for i in range(kin.nq):
        dq = np.zeros(kin.nq)
        dq[i] = eps
        dp = (kin.tcp_pose(q + dq, "left")[:3, 3] - kin.tcp_pose(q - dq, "left")[:3, 3]) / (2 * eps)
        np.testing.assert_allclose(jac[:3, i], dp, atol=1e-5)


def test_distance_to_limits():
    kin = robot_kinematics("armar6")
    q = kin.neutral()
    distance = kin.distance_to_limits(q)
    assert distance[kin.index(["torso_joint"])[0]] == pytest.approx(0.0)
    assert np.isinf(distance[kin.index(["arm_t23_joint_r0"])[0]])
    q[kin.index(["arm_t12_joint_r0"])[0]] = 2.0
    assert not kin.within_limits(q)


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_the_robots_limit_distance_is_pinocchios(name):
    """Δq_min from the MuJoCo model's ranges equals the independent model's, inside and
    outside the limits, bit for bit."""
    from robot.models.robot_data import SIDES
    from robot.scene_world import arm_limit_distance_rad

    kin = robot_kinematics(name)
    model = build_robot_spec(name).compile()
    index = kin.qpos_indices(model)
    rng = np.random.default_rng(0)
    for _ in range(100):
        q = kin.random_configuration(rng) + rng.normal(0.0, 0.3, kin.nq)
        qpos = np.zeros(model.nq)
        qpos[index] = q
        for side in SIDES:
            arm = kin.index(kin.arm_joints[side])
            assert arm_limit_distance_rad(name, side, model, qpos) == float(
                np.min(kin.distance_to_limits(q)[arm]))

