"""The table binding each PDDL action to its refinement and skill, checked against the
shipped domains."""

import pytest

from perception.errors import InputError
from planner.action_bindings import (
    ACTION_BINDINGS,
    ROLES,
    ActionBinding,
    Refinement,
    Skill,
    bind,
    names_of,
)
from planner.pddl.domain import Domain
from planner.pddl.files import DOMAINS_DIR
from planner.pddl.symbolic import GroundAction

DOMAINS = [Domain.from_file(path) for path in sorted(DOMAINS_DIR.glob("*.pddl"))]


def test_every_action_of_the_shipped_domains_is_bound_by_its_parameter_names() -> None:
    bound = set()
    for domain in DOMAINS:
        for name, schema in domain.actions.items():
            binding = ACTION_BINDINGS[name]
            assert binding.parameters == schema.roles, name
            bound.add(name)
    assert bound == set(ACTION_BINDINGS)  # no entry for an action no domain has


def test_roles_read_the_argument_of_their_parameter_whatever_its_position() -> None:
    for binding in ACTION_BINDINGS.values():
        args = tuple(f"x{i}" for i in range(len(binding.parameters)))
        action = bind(GroundAction(binding.action, args))
        for role in ROLES:
            parameter = getattr(binding, role)
            expected = None if parameter is None else args[binding.parameters.index(parameter)]
            assert action.role(role) == expected
            if parameter is not None:  # with_roles changes that argument alone
                changed = bind(action.with_roles(**{role: "new"}))
                assert changed.role(role) == "new"
                assert sum(a != b for a, b in zip(changed.action.args, args, strict=True)) == 1


def test_the_derived_groups_follow_the_table() -> None:
    assert names_of([Refinement.FREE_PUSH]) == ("push", "push-secured")
    assert names_of(secured=True) == ("push-secured", "lift-secured")
    assert set(names_of(skill=Skill.PUSH)) == {
        "push-to-side", "make-side-free", "push-out-of-side", "clear-path", "push",
        "push-secured"}
    assert set(names_of(strokes=True)) <= set(names_of(skill=Skill.PUSH))


def test_an_unbound_action_or_role_is_refused() -> None:
    with pytest.raises(InputError, match="wipe with 1 arguments is not bound"):
        bind(GroundAction("wipe", ("sponge",)))
    with pytest.raises(InputError, match="not bound"):
        bind(GroundAction("push-to-side", ("a", "b")))  # wrong arity
    with pytest.raises(ValueError, match="role side names \\?q"):
        ActionBinding("x", ("a",), Refinement.INTO_REGION, Skill.PUSH, moved="a", side="q")


def test_a_new_action_is_one_entry_and_its_arguments_are_read_by_role(tmp_path, monkeypatch):
    """`push-beside` (push-to-side with its parameters in another order: ?s ?obj ?tgt) is
    added to a copy of push-planning and bound by one entry; refinement then pushes ?tgt,
    the third argument, into region(?obj, ?s), and the plan's goal holds."""
    import numpy as np

    from perception.scene import Scene
    from planner.abstraction.grounding import ground_scene
    from planner.refinement.plan_refinement import (
        RefinementConfig,
        RefinementContext,
        RefinementStatus,
        refine_plan,
    )
    from tests.planner.test_refinement import TABLE, KinematicEffects, box

    text = (DOMAINS_DIR / "push-planning.pddl").read_text(encoding="utf-8").rstrip()
    assert text.endswith(")")
    beside = """
  (:action push-beside
    :parameters (?s - side ?obj - item ?tgt - movable)
    :precondition (and (not (= ?tgt ?obj)) (free ?obj ?s) (not (on-side ?tgt ?obj ?s)))
    :effect (and (on-side ?tgt ?obj ?s) (occupies ?tgt ?obj ?s) (not (free ?obj ?s))))"""
    path = tmp_path / "push-planning-beside.pddl"
    path.write_text(text[:-1] + beside + ")\n", encoding="utf-8")
    monkeypatch.setitem(ACTION_BINDINGS, "push-beside", ActionBinding(
        "push-beside", ("s", "obj", "tgt"), Refinement.INTO_REGION, Skill.PUSH,
        moved="tgt", reference="obj", side="s"))
    assert Domain.from_file(path).actions["push-beside"].roles == ("s", "obj", "tgt")

    goal = "(on-side large_box small_box right)"
    context = RefinementContext.create(path, goal, KinematicEffects(),
                                       RefinementConfig(samples_per_action=48,
                                                        second_round=False))
    scene = Scene(TABLE, (box("large_box", 0.45, -0.12, (0.20, 0.12, 0.10)),
                          box("small_box", 0.70, 0.0)))
    action = GroundAction("push-beside", ("right", "small_box", "large_box"))
    result = refine_plan([action], scene, context, np.random.default_rng(0))
    assert result.status is RefinementStatus.SOLVED, result.reason
    (refined,) = result.actions
    assert refined.chosen.candidate.moved == "large_box"  # ?tgt, not the first argument
    state = ground_scene(refined.predicted, context.domain)
    assert ("on-side", "large_box", "small_box", "right") in state.facts
