"""A push while the second hand secures (Algorithm 5 with a push), on the cereal scenes
(thesis §5.1.3, Fig. 5.3): the tray falls into the securing hand only where the small box
held it down."""

import numpy as np
import pytest

from perception.support_graph import SupportEdge, SupportGraph, SupportKind
from planner.scenario.loading import SCENARIOS_DIR, load_scenario
from robot.scene_world import build_robot_world, new_robot_data
from robot.settle import settle
from robot.skills.bimanual import BimanualStatus
from robot.skills.push import PUSH, push_for_displacement, push_tcp_height_m
from robot.skills.secured_push import execute_secured_push

GRAPH = SupportGraph(
    ("table", "cereal_box", "tray", "small_box"),
    (SupportEdge("tray", "small_box", 1.0, SupportKind.ACT),
     SupportEdge("small_box", "tray", 0.9, SupportKind.TOP_DOWN)),
)


def _push_off(variant: str):
    scenario = load_scenario(SCENARIOS_DIR / f"cereal-push-{variant}.yaml")
    world = build_robot_world(scenario.scene, scenario.robot)
    data = new_robot_data(world)
    settle(world, data)
    box = world.current_scene(data).object("small_box")
    direction = np.array([1.0, 0.0, 0.0])  # away from the robot, off the tray's back edge
    end = push_for_displacement(box, direction, 0.08, PUSH,
                                tcp_height_m=push_tcp_height_m(scenario.robot))
    return world, data, execute_secured_push(world, data, scenario.robot, "small_box", "tray",
                                             direction, end, GRAPH)


@pytest.mark.slow
def test_the_tray_held_down_from_above_falls_into_the_securing_hand():
    world, data, outcome = _push_off("top-down")
    assert outcome.status is BimanualStatus.EXECUTED, outcome.reason
    assert outcome.action_hand != outcome.securing_hand
    assert outcome.detection.fired
    assert outcome.graph_new.probability(f"{outcome.securing_hand}_hand", "tray") == 1.0
    assert world.object_poses(data)["tray"].position_m[2] > 0.95  # caught, not on the table


@pytest.mark.slow
def test_a_supported_tray_stays_and_the_suspected_edge_is_removed():
    _world, _data, outcome = _push_off("supported")
    assert outcome.status is BimanualStatus.EXECUTED, outcome.reason
    assert not outcome.detection.fired
    assert outcome.graph_corrected.probability("small_box", "tray") == 0.0
