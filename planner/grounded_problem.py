"""The planning problem of a grounded scene, ground, as a unified-planning `Problem`.

    problem = GroundedProblem.build(domain, state.objects, state.facts, goal, bans)
    result = solve(problem.problem)                         # planner.symbolic, pyperplan
    plan = [problem.action_of(a) for a in result.plan]      # back to domain actions

The executive grounds the domain itself (`planner.strips`) instead of handing the planner
the lifted PDDL, for two reasons:

- **PDDL's delete-before-add.** ``push-to-side`` deletes ``(on-side ?tgt ?obj front)``
  and adds ``(on-side ?tgt ?obj ?s)``; for ?s = front the atom ends up true. Compiled for
  pyperplan (negative preconditions become complementary atoms), the lifted action both
  adds and deletes ``not_on-side``, and pyperplan keeps both, so its plans can rely on
  ``(not (on-side ...))`` where it is false (the validator then rejects them). Ground,
  an atom both added and deleted is simply added.
- **Bans** (`planner.forbid`): a banned ground action is replaced by copies with the
  conditions under which it is still allowed.

Equalities are decided while grounding, and so are atoms no action adds that are not
initially true (`obstructs`), so the only compilation pyperplan needs is
negative-conditions removal. Object names are the state's; every object is of one type
(types only select the groundings, which is done here).
"""

import itertools
from collections import OrderedDict
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

from unified_planning.model import Fluent, InstantaneousAction, Object, Problem
from unified_planning.shortcuts import get_environment

from planner.forbid import ForbiddenAction, escape_conditions
from planner.sexpr import SExpr
from planner.strips import Atom, Domain, GroundOperator
from planner.symbolic import GroundAction

__all__ = ["GroundedProblem", "simplify"]

_TRUE: SExpr = ["and"]
_FALSE: SExpr = ["or"]


def simplify(formula: SExpr, is_false: Callable[[Atom], bool] | None = None) -> SExpr:
    """Decides equalities, and the atoms `is_false` says are false for good, and simplifies
    and/or/not around them (and p with its negation); nested conjunctions (an expanded
    forall) and disjunctions are flattened; ``(and)`` is true and ``(or)`` false."""
    head = formula[0]
    if head == "=":
        return _TRUE if formula[1] == formula[2] else _FALSE
    if head == "not":
        inner = simplify(formula[1], is_false)
        if inner == _TRUE:
            return _FALSE
        if inner == _FALSE:
            return _TRUE
        return ["not", inner]
    if head in ("and", "or"):
        unit, zero = (_TRUE, _FALSE) if head == "and" else (_FALSE, _TRUE)
        parts = []
        for part in formula[1:]:
            part = simplify(part, is_false)
            if part == zero:
                return zero
            for piece in (part[1:] if part[0] == head else [part]):
                if piece != unit and piece not in parts:
                    parts.append(piece)
        # p and (not p): a conjunction is false, a disjunction true
        if any(["not", part] in parts for part in parts):
            return zero
        return parts[0] if len(parts) == 1 else [head, *parts]
    if head == "imply":
        return simplify(["or", ["not", formula[1]], formula[2]], is_false)
    if is_false is not None and is_false(tuple(formula)):
        return _FALSE
    return formula


def _never_added(domain: Domain, facts: frozenset[Atom]) -> Callable[[Atom], bool]:
    """Whether an atom is false in every reachable state: not initially true, and of a
    predicate no action adds (as `obstructs`, which only the executive's refinement
    asserts). Deciding them while grounding keeps facts that are absent from costing the
    planner anything (each ``(not (obstructs ...))`` of push-to-side)."""
    added = {atom[0] for schema in domain.actions.values() for atom in schema.add}
    added |= {effect.atom[0] for schema in domain.actions.values()
              for effect in schema.universal if effect.positive}
    return lambda atom: atom[0] not in added and atom not in facts


def _groundings(domain: Domain, objects: Mapping[str, str]) -> Iterable[GroundAction]:
    of_type = domain.members(objects)
    for schema in domain.actions.values():
        choices = [of_type(wanted) for _, wanted in schema.parameters]
        for args in itertools.product(*choices):
            yield GroundAction(schema.name, tuple(args))


@dataclass(frozen=True)
class GroundedProblem:
    """A ground unified-planning problem and the domain action behind each of its actions."""

    problem: Problem
    actions: Mapping[str, GroundAction]
    """Name of each ground action (and copy) -> the domain action it stands for."""

    def action_of(self, planned: GroundAction) -> GroundAction:
        return self.actions[planned.name]

    @classmethod
    def build(
        cls,
        domain: Domain,
        objects: Mapping[str, str],
        facts: Iterable[Atom],
        goal: SExpr,
        bans: Sequence[ForbiddenAction] = (),
        name: str = "task",
    ) -> "GroundedProblem":
        environment = get_environment()
        environment.credits_stream = None
        types = environment.type_manager
        thing = types.UserType("thing")
        problem = Problem(name, environment)
        names = list(dict.fromkeys([*domain.constants, *objects]))
        up_objects = {n: Object(n, thing, environment) for n in names}
        problem.add_objects(up_objects.values())
        fluents = {}
        for predicate, arity in domain.predicates.items():
            signature = OrderedDict((f"p{i}", thing) for i in range(arity))
            fluent = Fluent(predicate, types.BoolType(), signature, environment)
            fluents[predicate] = fluent
            problem.add_fluent(fluent, default_initial_value=False)
        manager = environment.expression_manager

        def expression(formula: SExpr):
            head = formula[0]
            if head in ("and", "or"):
                parts = [expression(part) for part in formula[1:]]
                if not parts:
                    return manager.TRUE() if head == "and" else manager.FALSE()
                return manager.And(parts) if head == "and" else manager.Or(parts)
            if head == "not":
                return manager.Not(expression(formula[1]))
            return fluents[str(head)](*(up_objects[str(arg)] for arg in formula[1:]))

        def add_action(action_name: str, operator: GroundOperator, precondition: SExpr) -> None:
            action = InstantaneousAction(action_name, _env=environment)
            if precondition != _TRUE:
                action.add_precondition(expression(precondition))
            for atom in sorted(operator.delete - operator.add):  # delete-before-add
                action.add_effect(expression(list(atom)), False)
            for atom in sorted(operator.add):
                action.add_effect(expression(list(atom)), True)
            problem.add_action(action)

        known = set(names)
        mapping: dict[str, GroundAction] = {}
        present = {n: t for n, t in objects.items() if n in known}
        facts = frozenset(facts)
        never = _never_added(domain, facts)
        for action in _groundings(domain, present):
            operator = domain.operator(action, present)
            precondition = simplify(operator.precondition, never)
            if precondition == _FALSE:
                continue
            base = "__".join((action.name, *action.args))
            escapes = escape_conditions(action, precondition, bans)
            for k, escape in enumerate(escapes):
                condition = simplify(["and", precondition,
                                      *(list(a) if v else ["not", list(a)] for a, v in escape)],
                                     never)
                if condition == _FALSE:
                    continue
                action_name = base if escapes == [()] else f"{base}__allowed{k}"
                add_action(action_name, operator, condition)
                mapping[action_name] = action
        for atom in facts:
            if atom[0] in fluents and all(arg in up_objects for arg in atom[1:]):
                problem.set_initial_value(expression(list(atom)), True)
        goal = simplify(goal)
        if goal != _TRUE:
            problem.add_goal(expression(goal))
        return cls(problem, MappingProxyType(mapping))
