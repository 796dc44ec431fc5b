"""Push skill (thesis §5.2.3) executed by ARMAR-6 in MuJoCo."""

import numpy as np
import pytest

from perception.scene import Scene
from robot.scene_world import RobotHandles, build_robot_world, new_robot_data
from robot.settle import settle
from robot.skills.push import (
    PUSH,
    PushStatus,
    extent_along_m,
    plan_push,
    plan_push_by,
    push_for_displacement,
    push_waypoints,
)
from robot.skills.push_execution import execute_push, execute_push_by
from tests.robot.scenes import TABLE, TABLE_TOP_Z_M, box


def _cube_world(robot: str = "armar6", x: float = 0.6, y: float = 0.0):
    scene = Scene(TABLE, (box("cube", (0.08, 0.08, 0.08), x, y, TABLE_TOP_Z_M, 0.2),))
    world = build_robot_world(scene, robot)
    data = new_robot_data(world)
    settle(world, data)
    return world, data


def test_waypoints_pass_the_start_point_ten_cm_before_the_object() -> None:
    obj = box("cube", (0.08, 0.08, 0.08), 0.6, 0.0, TABLE_TOP_Z_M)
    d = np.array([0.0, 1.0, 0.0])
    end = push_for_displacement(obj, d, 0.10)
    path, end_index = push_waypoints(obj, d, end)
    np.testing.assert_allclose(path[end_index], end)
    np.testing.assert_allclose(path[0], path[-1])  # back to the pre-pose
    assert path[0][2] == pytest.approx(end[2] + PUSH.pre_height_m)
    low = path[np.isclose(path[:, 2], end[2])]
    start_y = low[:, 1].min()
    # the hand's leading face is 10 cm before the object's rear face at the start point
    assert (0.0 - 0.04) - (start_y + PUSH.hand_half_width_m) == pytest.approx(0.10)
    assert extent_along_m(obj, d) == pytest.approx(0.04)
    # at e the hand's face has moved the object's rear face by 10 cm
    assert end[1] + PUSH.hand_half_width_m == pytest.approx(-0.04 + 0.10)
    assert end[2] == pytest.approx(TABLE_TOP_Z_M + PUSH.tcp_height_above_support_m)


@pytest.mark.parametrize("direction", [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0)])
def test_armar6_pushes_a_cube_ten_cm(direction) -> None:
    world, data = _cube_world()
    before = world.object_poses(data)["cube"].position_m.copy()
    obj = world.current_scene(data).object("cube")
    outcome = execute_push(world, data, "armar6", "cube", direction,
                           push_for_displacement(obj, direction, 0.10))
    assert outcome.success and outcome.status is PushStatus.SUCCEEDED, outcome.reason
    assert outcome.arm in ("left", "right")
    assert -np.pi / 2 <= outcome.yaw_rad <= np.pi / 2
    moved = outcome.object_poses["cube"].position_m - before
    assert np.linalg.norm(moved - 0.10 * np.asarray(direction)) < 0.02, moved
    assert outcome.object_poses["cube"].position_m[2] == pytest.approx(before[2], abs=2e-3)


@pytest.mark.parametrize("direction", [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0)])
def test_armar3_pushes_a_cube_ten_cm(direction) -> None:
    """Commanded by displacement: e from the chosen arm's and yaw's hand lead and height."""
    world, data = _cube_world("armar3", 0.45, -0.15)
    before = world.object_poses(data)["cube"].position_m.copy()
    outcome = execute_push_by(world, data, "armar3", "cube", direction, 0.10)
    assert outcome.success and outcome.status is PushStatus.SUCCEEDED, outcome.reason
    moved = outcome.object_poses["cube"].position_m - before
    assert np.linalg.norm(moved - 0.10 * np.asarray(direction)) < 0.02, moved
    assert outcome.object_poses["cube"].position_m[2] == pytest.approx(before[2], abs=2e-3)


def test_push_plan_keeps_off_the_joint_limits() -> None:
    """Δq_min of the chosen trajectory is at least the IK's limit margin (was 0 on limits)."""
    world, data = _cube_world()
    obj = world.current_scene(data).object("cube")
    posture = RobotHandles.from_model(world.model, "armar6").posture(data)
    plan = plan_push("armar6", world, obj, (1, 0, 0),
                     push_for_displacement(obj, (1, 0, 0), 0.10), posture)
    assert plan is not None
    assert plan.min_limit_distance_rad >= PUSH.ik_limit_margin_rad - 1e-3


def test_unreachable_push_reports_no_trajectory() -> None:
    scene = Scene(TABLE, (box("cube", (0.08, 0.08, 0.08), 1.3, 0.0, TABLE_TOP_Z_M, 0.2),))
    world = build_robot_world(scene, "armar6")
    data = new_robot_data(world)
    obj = world.current_scene(data).object("cube")
    outcome = execute_push(world, data, "armar6", "cube", (1, 0, 0),
                           push_for_displacement(obj, (1, 0, 0), 0.1))
    assert not outcome.success and outcome.status is PushStatus.NO_TRAJECTORY
    assert outcome.arm is None
    np.testing.assert_allclose(outcome.object_poses["cube"].position_m, obj.pose.position_m)


def test_direction_must_be_horizontal() -> None:
    obj = box("cube", (0.08, 0.08, 0.08), 0.6, 0.0, TABLE_TOP_Z_M)
    with pytest.raises(ValueError):
        push_for_displacement(obj, (0.0, 0.0, 1.0), 0.1)


def test_joint_move_clearance_sees_a_box_in_the_arm_s_way() -> None:
    """The move from the start posture to a push start behind the cube passes clear; the
    same move with a second box placed on the hand's way does not (sampled finely)."""
    from robot.skills.motion import WorldClearance

    world, data = _cube_world()
    handles = RobotHandles.from_model(world.model, "armar6")
    cube = world.current_scene(data).object("cube")
    d = np.array([0.0, -1.0, 0.0])
    plan = plan_push("armar6", world, cube, d, push_for_displacement(cube, d, 0.05),
                     handles.posture(data))
    assert plan is not None
    q_now = handles.q_of(data, plan.joint_names)
    clearance = WorldClearance(world, handles)
    assert clearance.joint_move_clear(data, plan.joint_names, q_now, plan.joint_waypoints[0], 50)
    # the hand's position half-way along the move, with a box put there
    halfway = q_now + 0.5 * (plan.joint_waypoints[0] - q_now)
    scratch = type(data)(world.model)
    scratch.qpos[:] = data.qpos
    for name, value in zip(plan.joint_names, halfway, strict=True):
        scratch.qpos[world.model.joint(name).qposadr[0]] = value
    import mujoco

    mujoco.mj_kinematics(world.model, scratch)
    tcp = scratch.site(f"tcp_{plan.arm}").xpos.copy()
    address = world.model.joint(world.model.body("cube").jntadr[0]).qposadr[0]
    blocked = data.qpos.copy()
    blocked[address:address + 3] = tcp
    moved = type(data)(world.model)
    moved.qpos[:] = blocked
    mujoco.mj_kinematics(world.model, moved)
    assert not clearance.joint_move_clear(moved, plan.joint_names, q_now,
                                          plan.joint_waypoints[0], 50)


def test_the_hand_goes_over_the_objects_from_its_posture_and_back() -> None:
    """The transit: up from the posture's TCP, over at the transit height, down to the
    pre-pose; the push; and back the same way, ending where the hand started."""
    from robot.skills.push import transit_height_m

    world, data = _cube_world()
    obj = world.current_scene(data).object("cube")
    handles = RobotHandles.from_model(world.model, "armar6")
    plan = plan_push("armar6", world, obj, (1, 0, 0), push_for_displacement(obj, (1, 0, 0), 0.1),
                     handles.posture(data))
    assert plan is not None and plan.pre_index > 0
    k, path = plan.pre_index, plan.waypoints_m
    np.testing.assert_allclose(path[0], data.site(f"tcp_{plan.arm}").xpos, atol=1e-6)
    np.testing.assert_allclose(path[-1], path[0])
    np.testing.assert_allclose(path[k], path[len(path) - 1 - k])  # the pre-pose, both ways
    height = transit_height_m("armar6", world.scene)
    assert path[:k + 1, 2].max() == pytest.approx(max(height, path[k, 2], path[0, 2]))
    assert np.all(path[:k + 1, 2] >= path[k, 2] - 1e-9)  # the way in never dips below it


def test_armar3_pushes_before_its_midline_only_with_its_hip() -> None:
    """A cube on ARMAR-III's midline, pushed 8 cm away from it: no arm alone reaches the
    path; an arm with the hip (pitch, roll, yaw) does, and the robot follows it in MuJoCo."""
    import dataclasses

    world, data = _cube_world("armar3", x=0.75, y=0.0)
    obj = world.current_scene(data).object("cube")
    d = np.array([1.0, 0.0, 0.0])
    posture = RobotHandles.from_model(world.model, "armar3").posture(data)
    still = dataclasses.replace(PUSH, use_torso=False)
    assert plan_push_by("armar3", world, obj, d, 0.08, posture, still) is None
    plan = plan_push_by("armar3", world, obj, d, 0.08, posture, PUSH)
    assert plan is not None and {"Hip Pitch", "Hip Roll", "Hip Yaw"} <= set(plan.joint_names)
    before = world.object_poses(data)["cube"].position_m.copy()
    outcome = execute_push_by(world, data, "armar3", "cube", d, 0.08)
    assert outcome.success, outcome.reason
    moved = outcome.object_poses["cube"].position_m - before
    assert np.linalg.norm(moved - 0.08 * d) < 0.03, moved
