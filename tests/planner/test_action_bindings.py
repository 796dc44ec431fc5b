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
            if parameter is not None:  # with_role changes that argument alone
                changed = bind(action.with_role(role, "new"))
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
