"""Grounding the symbolic state of hand-built scenes (planner.abstraction.grounding, DESIGN §2), and
checking an action's effects on a scene."""

import numpy as np
import pytest
import shapely

from perception.errors import InputError
from perception.pose import Pose
from perception.primitives import Box
from perception.rotations import quat_from_yaw
from perception.scene import Scene, SceneObject, Table
from perception.support_graph import SupportEdge, SupportGraph, SupportKind
from planner.abstraction.grounding import (
    SIDES,
    GroundingConfig,
    check_effects,
    ground_scene,
    is_free,
    occupies,
    on_side,
    side_region,
)
from planner.pddl.domain import Domain
from planner.pddl.files import DOMAINS_DIR
from planner.pddl.symbolic import GroundAction

TABLE = Table((1.2, 1.6, 0.04), 0.85, (0.75, 0.0))
PUSH_PLANNING = Domain.from_file(DOMAINS_DIR / "push-planning.pddl")
ROBOT_ACTIONS = Domain.from_file(DOMAINS_DIR / "robot-actions.pddl")


def box(name: str, x: float, y: float, size=(0.08, 0.06, 0.06), yaw: float = 0.0,
        z: float | None = None) -> SceneObject:
    z = TABLE.top_z_m + size[2] / 2 if z is None else z
    return SceneObject(name, Box(tuple(size)), Pose([x, y, z], quat_from_yaw(yaw)), 0.2)


def scene(*objects: SceneObject) -> Scene:
    return Scene(TABLE, tuple(objects))


REFERENCE = box("ref", 0.70, 0.0)  # footprint x 0.66..0.74, y -0.03..0.03


# --- regions ---------------------------------------------------------------------------------


@pytest.mark.parametrize(("side", "bounds"), [
    ("front", (0.41, -0.08, 0.66, 0.08)),
    ("behind", (0.74, -0.08, 0.99, 0.08)),
    ("left", (0.61, 0.03, 0.79, 0.28)),
    ("right", (0.61, -0.28, 0.79, -0.03)),
])
def test_region_is_the_rectangle_next_to_the_footprint(side, bounds):
    np.testing.assert_allclose(side_region(REFERENCE, side).bounds, bounds, atol=1e-9)


def test_region_depth_and_margin_are_parameters():
    config = GroundingConfig(region_depth_m=0.10, region_margin_m=0.0)
    np.testing.assert_allclose(side_region(REFERENCE, "right", config).bounds,
                               (0.66, -0.13, 0.74, -0.03), atol=1e-9)


def test_unknown_side_is_rejected_with_the_valid_ones():
    with pytest.raises(InputError, match="front, behind, left, right"):
        side_region(REFERENCE, "above")


@pytest.mark.parametrize("field", ["region_depth_m", "region_margin_m", "margin_m"])
def test_config_rejects_negative_lengths(field):
    with pytest.raises(InputError, match=field):
        GroundingConfig(**{field: -0.1})


def test_config_rejects_a_threshold_outside_zero_one():
    with pytest.raises(InputError, match="support_threshold"):
        GroundingConfig(support_threshold=1.5)


# --- on-side, occupies, free ---------------------------------------------------------------


@pytest.mark.parametrize(("side", "x", "y"), [
    ("front", 0.55, 0.0), ("behind", 0.85, 0.0), ("left", 0.70, 0.15), ("right", 0.70, -0.15),
])
def test_an_object_in_a_region_is_on_that_side_only(side, x, y):
    other = box("other", x, y)
    assert on_side(other, REFERENCE, side)
    assert occupies(other, REFERENCE, side)
    assert not is_free(scene(REFERENCE, other), REFERENCE, side)
    for elsewhere in set(SIDES) - {side}:
        assert not on_side(other, REFERENCE, elsewhere)
        assert is_free(scene(REFERENCE, other), REFERENCE, elsewhere)


def test_centre_outside_the_region_occupies_but_is_not_on_side():
    # centre at y = -0.32 (beyond the 25 cm depth), but the 10 cm wide box reaches in
    other = box("other", 0.70, -0.32, size=(0.10, 0.10, 0.05))
    assert not on_side(other, REFERENCE, "right")
    assert occupies(other, REFERENCE, "right")


def test_overlapping_footprints_are_not_on_side():
    # a large box whose centre is in the right region but which overlaps the reference
    other = box("other", 0.70, -0.05, size=(0.30, 0.10, 0.05))
    assert not on_side(other, REFERENCE, "right")
    assert occupies(other, REFERENCE, "right")


def test_touching_objects_do_not_overlap():
    other = box("other", 0.70, -0.06)  # y -0.09..-0.03: touches the reference's right face
    assert on_side(other, REFERENCE, "right")


def test_margin_makes_the_checks_conservative():
    near_edge = box("other", 0.70, -0.265)  # centre 1.5 cm inside the region's far edge
    strict = GroundingConfig(margin_m=0.02)
    assert on_side(near_edge, REFERENCE, "right")
    assert not on_side(near_edge, REFERENCE, "right", strict)
    just_out = box("out", 0.70, -0.325)  # footprint y -0.355..-0.295: 1.5 cm clear of it
    assert is_free(scene(REFERENCE, just_out), REFERENCE, "right")
    assert not is_free(scene(REFERENCE, just_out), REFERENCE, "right", strict)


def test_rotated_footprints_count():
    # yawed 45°, a 20 cm box centred 12 cm to the right reaches into the reference's region
    other = box("other", 0.70, -0.16, size=(0.20, 0.04, 0.05), yaw=np.pi / 4)
    assert occupies(other, REFERENCE, "right")


# --- the grounded state --------------------------------------------------------------------


THESIS_SCENE = scene(
    box("large_box", 0.70, 0.20, size=(0.20, 0.12, 0.10)),
    box("small_box", 0.70, 0.0),
    box("sponge", 0.70, -0.13, size=(0.09, 0.06, 0.03)),
)


def test_grounds_the_thesis_scene():
    state = ground_scene(THESIS_SCENE, PUSH_PLANNING)
    facts = set(state.pddl_facts())
    assert {"(on-side large_box small_box left)", "(occupies large_box small_box left)",
            "(on-side sponge small_box right)", "(occupies sponge small_box right)",
            "(free small_box front)", "(free small_box behind)"} <= facts
    assert "(free small_box right)" not in facts
    assert "(free small_box left)" not in facts
    assert "(on-side small_box large_box right)" in facts


def test_objects_are_typed_as_the_domains_expect():
    state = ground_scene(THESIS_SCENE, PUSH_PLANNING)
    assert dict(state.objects) == {"table": "item", "large_box": "movable",
                                   "small_box": "movable", "sponge": "movable",
                                   "left_hand": "hand", "right_hand": "hand"}


def test_only_declared_predicates_are_grounded():
    state = ground_scene(THESIS_SCENE, PUSH_PLANNING, support={("table", "sponge"): 1.0})
    assert {atom[0] for atom in state.facts} <= {"on-side", "free", "occupies"}
    state = ground_scene(THESIS_SCENE, ROBOT_ACTIONS, support={("table", "sponge"): 1.0})
    assert {atom[0] for atom in state.facts} == {"supp", "hand-free"}


def test_supp_holds_from_the_threshold_on():
    graph = SupportGraph(("table", "a", "b"), (
        SupportEdge("table", "a", 0.99, SupportKind.ACT),
        SupportEdge("a", "b", 0.5, SupportKind.ACT),
        SupportEdge("b", "a", 0.49, SupportKind.TOP_DOWN),
    ))
    stack = scene(box("a", 0.7, 0.0), box("b", 0.7, 0.0, z=TABLE.top_z_m + 0.09))
    facts = set(ground_scene(stack, ROBOT_ACTIONS, graph).pddl_facts())
    assert {"(supp table a)", "(supp a b)"} <= facts
    assert "(supp b a)" not in facts
    facts = set(ground_scene(stack, ROBOT_ACTIONS, graph,
                             GroundingConfig(support_threshold=0.4)).pddl_facts())
    assert "(supp b a)" in facts


def test_hands_are_free_unless_busy():
    state = ground_scene(THESIS_SCENE, ROBOT_ACTIONS, busy_hands=["left_hand"])
    assert ("hand-free", "right_hand") in state.facts
    assert ("hand-free", "left_hand") not in state.facts


def test_names_are_lower_case_in_pddl():
    state = ground_scene(scene(box("Big", 0.70, 0.20), box("small", 0.70, 0.0)), PUSH_PLANNING)
    assert ("on-side", "big", "small", "left") in state.facts
    assert state.scene_names["big"] == "Big"


def test_mirrored_scene_swaps_left_and_right():
    mirrored = Scene(TABLE, tuple(
        obj.with_pose(Pose(obj.pose.position_m * [1, -1, 1], obj.pose.quat_wxyz))
        for obj in THESIS_SCENE.objects))
    swap = {"left": "right", "right": "left", "front": "front", "behind": "behind"}
    original = ground_scene(THESIS_SCENE, PUSH_PLANNING).facts
    expected = {(*atom[:-1], swap[atom[-1]]) for atom in original}
    assert ground_scene(mirrored, PUSH_PLANNING).facts == expected


# --- effects on a (predicted) scene --------------------------------------------------------


def test_push_to_side_effects_hold_where_the_target_ended_on_that_side():
    after = scene(box("large_box", 0.70, -0.20, size=(0.20, 0.12, 0.10)),
                  box("small_box", 0.70, 0.0))
    check = check_effects(GroundAction("push-to-side", ("large_box", "small_box", "right")),
                          PUSH_PLANNING, after)
    assert check.adds_hold and check.holds
    assert "hold" in check.describe()


def test_push_to_side_effects_fail_where_the_target_fell_short():
    short = scene(box("large_box", 0.55, 0.10, size=(0.20, 0.12, 0.10)),
                  box("small_box", 0.70, 0.0))
    check = check_effects(GroundAction("push-to-side", ("large_box", "small_box", "right")),
                          PUSH_PLANNING, short)
    assert not check.adds_hold
    assert ("on-side", "large_box", "small_box", "right") in check.missing_adds
    assert "does not hold" in check.describe()


def test_make_side_free_effects():
    away = scene(box("small_box", 0.70, 0.0), box("sponge", 0.90, -0.13, size=(0.09, 0.06, 0.03)))
    check = check_effects(GroundAction("make-side-free", ("sponge", "small_box", "right")),
                          PUSH_PLANNING, away)
    assert check.holds
    still = scene(box("small_box", 0.70, 0.0), box("sponge", 0.78, -0.13, size=(0.09, 0.06, 0.03)))
    check = check_effects(GroundAction("make-side-free", ("sponge", "small_box", "right")),
                          PUSH_PLANNING, still)
    assert not check.adds_hold
    assert ("free", "small_box", "right") in check.missing_adds
    assert ("occupies", "sponge", "small_box", "right") in check.surviving_deletes


def test_make_side_free_fails_when_another_object_still_occupies_the_side():
    other = scene(box("small_box", 0.70, 0.0), box("sponge", 0.95, -0.13),
                  box("cup", 0.70, -0.20))
    check = check_effects(GroundAction("make-side-free", ("sponge", "small_box", "right")),
                          PUSH_PLANNING, other)
    assert ("free", "small_box", "right") in check.missing_adds


# --- what the camera cannot show -----------------------------------------------------------


def test_hidden_state_follows_the_unobservable_effects_of_a_lift():
    from planner.abstraction.grounding import NOTHING_HIDDEN

    lift = GroundAction("lift-secured", ("a", "b", "left_hand", "right_hand"))
    after = NOTHING_HIDDEN.after(ROBOT_ACTIONS, lift)
    assert ("lifted", "a") in after.facts and ("supp", "left_hand", "a") in after.facts
    assert ("supp", "right_hand", "b") in after.facts
    assert after.busy_hands == {"left_hand", "right_hand"}
    assert not any(atom[0] == "supp" and atom[1] == "a" for atom in after.facts)  # observable
    state = ground_scene(scene(box("b", 0.6, 0.0)), ROBOT_ACTIONS, hidden=after)
    assert state.holds(("lifted", "a")) and not state.holds(("hand-free", "left_hand"))
    put_down = after.without("lifted", "a").without("supp", "left_hand", "a") \
        .freeing("left_hand")
    assert ground_scene(scene(box("b", 0.6, 0.0)), ROBOT_ACTIONS,
                        hidden=put_down).holds(("hand-free", "left_hand"))


@pytest.mark.parametrize("margin_m", [0.01, -0.01, -0.2])
def test_regions_grow_and_shrink_as_their_mitred_buffers(margin_m: float) -> None:
    from planner.abstraction.grounding import _grown

    rng = np.random.default_rng(7)
    for _ in range(20):
        x, y = rng.uniform(-1, 1, 2)
        w, h = rng.uniform(0.01, 0.4, 2)
        rectangle = shapely.box(x, y, x + w, y + h)
        buffered = rectangle.buffer(margin_m, join_style="mitre")
        grown = _grown(rectangle, margin_m)
        assert grown.is_empty == buffered.is_empty
        if not grown.is_empty:
            assert grown.symmetric_difference(buffered).area < 1e-12
