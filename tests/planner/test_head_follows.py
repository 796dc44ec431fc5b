"""A look's head turns to the objects where the robot believes them to be, and sees an
object its first aim cuts off."""

import dataclasses

import numpy as np

from perception.pose import Pose
from perception.scene import Scene
from planner.scenario.loading import SCENARIOS_DIR, load_scenario

TASK = SCENARIOS_DIR / "random-tasks" / "task-015.yaml"


def _scenario_with_yellow_box_at(y_m: float):
    scenario = load_scenario(TASK)
    scene = scenario.scene
    yellow = scene.object("yellow_box")
    moved = yellow.with_pose(Pose([0.62, y_m, yellow.pose.position_m[2]], yellow.pose.quat_wxyz))
    objects = tuple(moved if obj.name == "yellow_box" else obj for obj in scene.objects)
    return dataclasses.replace(scenario, scene=Scene(scene.table, objects))


def test_a_look_turned_to_the_believed_objects_sees_the_one_the_first_aim_cuts_off():
    from planner.execution.perceiving import perceive_world, view_kept
    from planner.execution.robot_body import RobotBody
    from planner.execution.sim_world import SimWorld
    from planner.refinement.refinement_context import RefinementConfig
    from planner.scenario.object_descriptions import describe_objects

    scenario = _scenario_with_yellow_box_at(0.52)
    config = RefinementConfig()
    gaze = view_kept(scenario)
    believed = scenario.scene  # as if the robot's prediction had put it there
    assert (gaze.home.footprint_share_seen(believed.objects, config.view_margin)
            < config.view_share).any()
    camera = gaze.camera_for(believed.objects, config.view_margin, config.view_share)
    assert camera is not gaze.home
    body = RobotBody(SimWorld(scenario, "robot"))
    truth = scenario.scene.object("yellow_box").pose.position_m
    errors, notes = {}, []
    for name, view in (("first aim", None), ("turned", camera)):
        record = perceive_world(body, None, scenario, scenario.scene.table,
                                describe_objects(scenario), np.random.default_rng(0), 1,
                                believed, views=1, cameras=view and (view,))
        seen = {obj.name: obj for obj in record.scene.objects}
        errors[name] = (np.inf if "yellow_box" not in seen else
                        float(np.linalg.norm(seen["yellow_box"].pose.position_m - truth)))
        assert any("head turned" in note for note in record.warnings) is (view is not None)
        notes.append({"step": record.step, "warnings": list(record.warnings)})
    assert errors["turned"] < 0.02 < errors["first aim"], errors
    # the report says where the head turned
    from planner.reporting.report import _perception_notes_html

    assert "the head turned toward" in "".join(_perception_notes_html(notes))


def test_a_look_in_several_views_sees_objects_no_single_aim_sees():
    """The yellow box far to the left and the blue one far to the right: the neck's aim at
    the centre of all cuts them off; the look in covering views, fused, fits both."""
    from planner.execution.perceiving import perceive_world, view_kept
    from planner.execution.robot_body import RobotBody
    from planner.execution.sim_world import SimWorld
    from planner.refinement.refinement_context import RefinementConfig
    from planner.scenario.object_descriptions import describe_objects

    scenario = _scenario_with_yellow_box_at(0.52)
    scene = scenario.scene
    blue = scene.object("blue_box")
    moved = blue.with_pose(Pose([0.55, -0.50, blue.pose.position_m[2]], blue.pose.quat_wxyz))
    scene = Scene(scene.table, tuple(moved if o.name == "blue_box" else o for o in scene.objects))
    scenario = dataclasses.replace(scenario, scene=scene)
    config = RefinementConfig()
    gaze = view_kept(scenario)
    margin, share = config.view_margin, config.view_share
    centre = gaze.turned_to(scene.objects)
    assert (centre.footprint_share_seen(scene.objects, margin) < share).any()
    cameras = gaze.cameras_for(scene.objects, margin, share, config.max_look_views)
    assert len(cameras) > 1
    body = RobotBody(SimWorld(scenario, "robot"))
    errors = {}
    for label, looked in (("centre", (centre,)), ("cover", cameras)):
        record = perceive_world(body, None, scenario, scene.table, describe_objects(scenario),
                                np.random.default_rng(0), 1, scene, views=1, cameras=looked)
        seen = {obj.name: obj for obj in record.scene.objects}
        errors[label] = max(
            np.inf if name not in seen else
            float(np.linalg.norm(seen[name].pose.position_m - scene.object(name).pose.position_m))
            for name in ("yellow_box", "blue_box"))
    assert any("one view each, fused" in note for note in record.warnings)
    assert errors["cover"] < 0.02 < errors["centre"], errors
