"""Putting a held object down (robot.skills.place): the object ends where it was meant to,
upright, at rest on the table, out of the hand."""

import numpy as np
import pytest

from perception.scene import Scene
from robot.scene_world import build_robot_world, new_robot_data
from robot.settle import settle
from robot.skills.grasp import execute_grasp, fingers_touching
from robot.skills.place import PLACE, HeldGrasp, execute_place_plan, plan_place
from tests.robot.scenes import TABLE, TABLE_TOP_Z_M, box

BOX = (0.06, 0.06, 0.08)


@pytest.mark.parametrize(("robot", "start", "spot"), [
    ("armar6", (0.55, -0.1), (0.50, -0.40)),
    ("armar3", (0.45, 0.15), (0.45, 0.40)),
])
def test_a_lifted_box_is_put_down_at_the_spot(robot, start, spot) -> None:
    world = build_robot_world(Scene(TABLE, (box("cube", BOX, *start, TABLE_TOP_Z_M, 0.2),)),
                              robot)
    data = new_robot_data(world)
    settle(world, data)
    seen = world.current_scene(data).object("cube")  # as a perfect camera would see it
    grasp = execute_grasp(world, data, robot, "cube")
    assert grasp.success, grasp.reason
    held = HeldGrasp(grasp.arm, grasp.grasp_tcp_m, grasp.grasp_rotation, seen.pose.position_m,
                     float(grasp.grasp_tcp_m[2] - seen.bottom_z_m))
    plan = plan_place(robot, world, data, held, [(*spot, 0.0)], TABLE_TOP_Z_M, seen.top_z_m,
                      ignore=("cube",))
    assert plan is not None
    outcome = execute_place_plan(world, data, robot, plan)
    assert outcome.success, outcome.reason
    settle(world, data)
    cube = world.current_scene(data).object("cube")
    assert np.linalg.norm(cube.pose.position_m[:2] - spot) < 0.02
    assert cube.bottom_z_m == pytest.approx(TABLE_TOP_Z_M, abs=0.003)  # on the table
    assert abs(cube.pose.rotation[2, 2]) > np.cos(np.radians(3))  # upright
    assert not fingers_touching(world.model, data, grasp.arm, "cube")  # let go


def test_an_unreachable_spot_has_no_plan() -> None:
    world = build_robot_world(Scene(TABLE, (box("cube", BOX, 0.55, -0.1, TABLE_TOP_Z_M, 0.2),)),
                              "armar6")
    data = new_robot_data(world)
    settle(world, data)
    seen = world.current_scene(data).object("cube")
    grasp = execute_grasp(world, data, "armar6", "cube")
    held = HeldGrasp(grasp.arm, grasp.grasp_tcp_m, grasp.grasp_rotation, seen.pose.position_m,
                     float(grasp.grasp_tcp_m[2] - seen.bottom_z_m))
    far = [(2.2, 0.0, 0.0)]  # beyond the arms' reach, torso and all
    assert plan_place("armar6", world, data, held, far, TABLE_TOP_Z_M, seen.top_z_m,
                      options=PLACE) is None
