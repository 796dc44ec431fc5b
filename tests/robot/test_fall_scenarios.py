"""Algorithm 5 end to end on the thesis's two coffee-filters cases (Fig. 5.2 / 5.4): the
same geometry, the container's mass shifted in the hidden-mass experiment.

ARMAR-III (the robot the scenarios name) lifts the coffee filters with its left hand
while its right hand secures the container's overhang; the wrist force of the securing
hand, through the median-derivative filter, tells whether the container fell.
"""

import numpy as np
import pytest

from perception.parameters import FALL_DETECTION
from perception.support_graph import SupportEdge, SupportGraph, SupportKind
from planner.scenario.loading import SCENARIOS_DIR, load_scenario
from robot.scene_world import build_robot_world, new_robot_data
from robot.settle import settle
from robot.skills.bimanual import BimanualStatus, choose_hands, execute_bimanual, hand_name

GRAPH = SupportGraph(
    ("table", "base_box", "container", "coffee_filters"),
    (
        SupportEdge("table", "base_box", 1.0, SupportKind.ACT),
        SupportEdge("base_box", "container", 1.0, SupportKind.ACT),
        SupportEdge("container", "coffee_filters", 1.0, SupportKind.ACT),
        SupportEdge("coffee_filters", "container", 0.6, SupportKind.TOP_DOWN),
    ),
)


FILES = {"top-down": SCENARIOS_DIR / "coffee-filters-top-down.yaml",
         "hidden-mass": SCENARIOS_DIR / "experiments" / "coffee-filters-hidden-mass.yaml"}


def _run(variant: str):
    scenario = load_scenario(FILES[variant])
    assert scenario.robot == "armar3"
    world = build_robot_world(scenario.scene, scenario.robot)
    data = new_robot_data(world)
    settle(world, data)
    before = world.object_poses(data)
    outcome = execute_bimanual(world, data, scenario.robot, "coffee_filters", "container", GRAPH)
    return world, data, before, outcome


@pytest.fixture(scope="module")
def top_down():
    return _run("top-down")


@pytest.fixture(scope="module")
def hidden_mass():
    return _run("hidden-mass")


def test_choose_hands_acts_with_the_hand_on_the_targets_side() -> None:
    assert choose_hands(np.array([0.6, -0.1, 1.0])) == ("right", "left")
    assert choose_hands(np.array([0.6, 0.05, 1.0])) == ("left", "right")


@pytest.mark.parametrize("variant", ["top-down", "hidden-mass"])
def test_filters_are_lifted_by_the_left_hand_while_the_right_secures(
    variant, request
) -> None:
    world, data, before, outcome = request.getfixturevalue(variant.replace("-", "_"))
    assert outcome.status is BimanualStatus.EXECUTED, outcome.reason
    assert (outcome.action_hand, outcome.securing_hand) == ("left", "right")
    assert outcome.grasp.success and outcome.grasp.lift_m >= 0.09, outcome.grasp.reason
    filters_z = world.object_poses(data)["coffee_filters"].position_m[2]
    assert filters_z - before["coffee_filters"].position_m[2] >= 0.09
    assert outcome.rate_hz == pytest.approx(100.0)
    assert outcome.force_z_n.shape == (len(outcome.force_z_n),) and len(outcome.force_z_n) > 500


def test_top_down_support_the_container_falls_into_the_securing_hand(top_down) -> None:
    world, data, before, outcome = top_down
    detection = outcome.detection
    assert detection.fired and detection.peak_n > FALL_DETECTION.force_threshold_n, outcome.reason
    model = world.model
    container, hand = model.body("container").id, model.body("Hand R Base").id
    touching = {
        frozenset((model.geom_bodyid[c.geom1], model.geom_bodyid[c.geom2]))
        for c in data.contact[:data.ncon]
    }
    assert frozenset((container, hand)) in touching  # it rests on the right hand
    tilt = 2 * np.arccos(min(1.0, abs(world.object_poses(data)["container"].quat_wxyz[0])))
    assert 0.05 < tilt < 0.5  # tipped over the base box's edge, caught a few cm down
    assert outcome.graph_new.probability(hand_name("right"), "container") == 1.0
    assert outcome.graph_corrected == GRAPH  # SUPP(filters, container) was real


def test_hidden_mass_the_detector_stays_quiet(hidden_mass) -> None:
    world, data, before, outcome = hidden_mass
    detection = outcome.detection
    assert not detection.fired and detection.peak_n < FALL_DETECTION.force_threshold_n, \
        outcome.reason
    np.testing.assert_allclose(world.object_poses(data)["container"].position_m,
                               before["container"].position_m, atol=2e-3)
    for graph in (outcome.graph_new, outcome.graph_corrected):
        assert graph.probability("coffee_filters", "container") == 0.0  # removed
        assert graph.probability("base_box", "container") == 1.0
