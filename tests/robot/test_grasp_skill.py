"""Grasp-and-lift skill: grasp poses from primitives, and both robots lifting a box."""

import numpy as np
import pytest

from perception.pose import Pose
from perception.primitives import Cylinder
from perception.rotations import quat_from_yaw
from perception.scene import Scene, SceneObject
from robot.hand_frames import finger_points_m, palm_points_m
from robot.models.hands import HAND_GEOMETRY
from robot.scene_world import build_robot_world, new_robot_data
from robot.settle import settle
from robot.skills.grasp import GraspStatus, execute_grasp, fingers_touching
from robot.skills.grasp_poses import GRASP, GraspKind, side_grasps, top_grasps
from tests.robot.scenes import TABLE, TABLE_TOP_Z_M, box

BOX = (0.06, 0.06, 0.08)


def _closing_axis(robot: str, side: str, rotation: np.ndarray) -> np.ndarray:
    fingers = finger_points_m(robot, side, rotation, 0.0)
    axis = fingers[:8].mean(axis=0) - fingers[8:].mean(axis=0)
    return axis / np.linalg.norm(axis)


@pytest.mark.parametrize("robot", ["armar6", "armar3"])
def test_top_grasps_close_across_the_box_with_the_palm_above_it(robot) -> None:
    obj = box("b", (0.05, 0.09, 0.08), 0.5, -0.1, TABLE_TOP_Z_M)
    obj = obj.with_pose(Pose(obj.pose.position_m, quat_from_yaw(0.4)))
    candidates = top_grasps(robot, "right", obj)
    assert len(candidates) == 4  # two face pairs fit, two headings each
    x_axis = np.array([np.cos(0.4), np.sin(0.4), 0.0])
    top = TABLE_TOP_Z_M + 0.08
    for grasp in candidates:
        assert grasp.kind is GraspKind.TOP
        np.testing.assert_allclose(grasp.tcp_m[:2], obj.pose.position_m[:2])
        np.testing.assert_allclose(grasp.approach, [0, 0, -1])
        closing = _closing_axis(robot, "right", grasp.rotation)
        assert abs(closing[2]) < 1e-9
        width = 0.05 if abs(closing @ x_axis) > 0.99 else 0.09
        assert grasp.width_m == pytest.approx(width)
        assert min(abs(closing @ x_axis), 1 - abs(closing @ x_axis)) < 1e-9
        palm = palm_points_m(robot, "right", grasp.rotation) + grasp.tcp_m
        fingers = finger_points_m(robot, "right", grasp.rotation, 0.0) + grasp.tcp_m
        assert palm[:, 2].min() >= top + GRASP.palm_clearance_m - 1e-9
        assert fingers[:, 2].min() >= TABLE_TOP_Z_M + GRASP.fingertip_clearance_m - 1e-9
        assert fingers[:, 2].min() <= top - GRASP.min_finger_overlap_m
        assert grasp.pre_grasp_m()[2] == pytest.approx(grasp.tcp_m[2] + GRASP.pre_grasp_m)


def test_objects_wider_than_the_gripper_have_no_grasp() -> None:
    wide = box("wide", (0.12, 0.14, 0.08), 0.5, 0.0, TABLE_TOP_Z_M)
    assert top_grasps("armar6", "left", wide) == []
    assert side_grasps("armar6", "left", wide, np.array([0.0, 0.3])) == []
    world = build_robot_world(Scene(TABLE, (wide,)), "armar6")
    outcome = execute_grasp(world, new_robot_data(world), "armar6", "wide")
    assert not outcome.success and outcome.status is GraspStatus.NO_GRASP
    assert "fits" in outcome.reason


def test_side_grasps_of_a_cylinder_point_the_fingers_at_its_axis() -> None:
    can = SceneObject("can", Cylinder(0.035, 0.12), Pose([0.55, 0.2, TABLE_TOP_Z_M + 0.06],
                                                         [1, 0, 0, 0]), 0.2)
    shoulder = np.array([0.0, 0.3])
    grasps = side_grasps("armar6", "left", can, shoulder)
    assert grasps and all(g.kind is GraspKind.SIDE for g in grasps)
    for grasp in grasps:
        assert abs(grasp.approach[2]) < 1e-12
        assert grasp.approach[:2] @ (can.pose.position_m[:2] - shoulder) > 0
        assert abs(_closing_axis("armar6", "left", grasp.rotation) @ grasp.approach) < 1e-9
        assert grasp.width_m == pytest.approx(0.07)


@pytest.mark.parametrize(("robot", "x", "y"), [("armar6", 0.55, -0.1), ("armar3", 0.45, -0.15)])
def test_robot_grasps_lifts_a_box_ten_cm_and_holds_it_two_seconds(robot, x, y) -> None:
    world = build_robot_world(Scene(TABLE, (box("cube", BOX, x, y, TABLE_TOP_Z_M, 0.2),)), robot)
    data = new_robot_data(world)
    settle(world, data)
    z0 = world.object_poses(data)["cube"].position_m[2]
    outcome = execute_grasp(world, data, robot, "cube")
    assert outcome.success and outcome.status is GraspStatus.SUCCEEDED, outcome.reason
    assert outcome.kind is GraspKind.TOP and outcome.arm in ("left", "right")
    assert outcome.object_poses["cube"].position_m[2] - z0 >= 0.09
    assert outcome.lift_m >= 0.09
    assert fingers_touching(world.model, data, outcome.arm, "cube")  # still in the hand
    travel = data.qpos[world.model.joint(f"gripper_{outcome.arm}_a").qposadr[0]]
    open_gap = 2 * HAND_GEOMETRY[robot].open_half_gap_m
    assert open_gap - 2 * travel == pytest.approx(BOX[0], abs=0.006)  # fingers on the faces


def test_armar6_side_grasp_lifts_a_box() -> None:
    world = build_robot_world(
        Scene(TABLE, (box("cube", BOX, 0.55, -0.1, TABLE_TOP_Z_M, 0.2),)), "armar6"
    )
    data = new_robot_data(world)
    settle(world, data)
    outcome = execute_grasp(world, data, "armar6", "cube", kinds=(GraspKind.SIDE,))
    assert outcome.success and outcome.kind is GraspKind.SIDE, outcome.reason
    assert outcome.lift_m >= 0.09


@pytest.mark.parametrize("thickness_m", [0.029, 0.03, 0.031])
def test_a_thin_board_has_a_top_grasp_whatever_millimetre_the_camera_sees(thickness_m):
    board = box("board", (0.08, 0.20, thickness_m), 0.6, 0.0, TABLE_TOP_Z_M + 0.13, 0.1)
    grasps = top_grasps("armar6", "left", board)
    assert grasps
    for grasp in grasps:  # the fingers reach at least half the board's thickness down
        fingers = finger_points_m("armar6", "left", grasp.rotation, 0.0) + grasp.tcp_m
        assert fingers[:, 2].min() <= board.top_z_m - thickness_m / 2 + 1e-9
