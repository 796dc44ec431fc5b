"""The planning problem of a grounded scene, ground, as a unified-planning `Problem`.

    task = PlanningTask.build(domain, state.objects, state.facts, goal, bans)
    result = solve(task.problem)                          # planner.pddl.symbolic, pyperplan
    plan = [task.action_of(a) for a in result.plan]       # back to domain actions

The actions are ground by unified-planning (`planner.pddl.domain`), then three passes
prepare them for the engine:

- **Delete before add.** ``push-to-side`` deletes ``(on-side ?tgt ?obj front)`` and adds
  ``(on-side ?tgt ?obj ?s)``; for ?s = front the atom ends up true (PDDL). Compiled for
  pyperplan (negative preconditions become complementary atoms), such an action both adds
  and deletes ``not_on-side``, and pyperplan keeps both, so its plans can rely on
  ``(not (on-side ...))`` where it is false (the validator then rejects them). A ground
  delete of an atom the same action adds is dropped here, before that compilation.
- **Never added.** An atom no action adds that is not initially true (``obstructs``,
  which only refinement asserts) is false in every reachable state; it is decided here,
  so that absent facts cost the planner nothing.
- **Bans** (`planner.refinement.forbid`): a banned ground action is replaced by copies with the
  conditions under which it is still allowed.

What remains for pyperplan is negative-conditions removal (`planner.pddl.engines`).
"""

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

from unified_planning.model import FNode, InstantaneousAction, Problem

from planner.pddl.atoms import Atom, atom_of, expression_of
from planner.pddl.domain import Domain, GroundOperator, conjuncts
from planner.pddl.progression import task_problem
from planner.pddl.symbolic import GroundAction
from planner.refinement.forbid import ForbiddenAction, escape_conditions

__all__ = ["PlanningTask", "added_predicates", "fixed_literals"]


def added_predicates(domain: Domain) -> frozenset[str]:
    """The predicates some action of `domain` makes true."""
    return frozenset(effect.fluent.fluent().name for action in domain.lifted.actions
                     for effect in action.effects if not effect.value.is_false())


def fixed_literals(preconditions: Sequence[FNode]) -> dict[Atom, bool]:
    """The atoms a conjunction of ground `preconditions` requires true or false."""
    fixed: dict[Atom, bool] = {}
    for part in preconditions:
        if part.is_fluent_exp():
            fixed[atom_of(part)] = True
        elif part.is_not() and part.arg(0).is_fluent_exp():
            fixed[atom_of(part.arg(0))] = False
    return fixed


@dataclass(frozen=True)
class PlanningTask:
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
        goal: str,
        bans: Sequence[ForbiddenAction] = (),
        name: str = "task",
    ) -> "PlanningTask":
        facts = frozenset(facts)
        grounding = domain.grounding(objects)
        lifted = grounding.problem
        environment = lifted.environment
        manager = environment.expression_manager
        problem = Problem(name, environment)
        fluents = {f.name: f for f in lifted.fluents}
        for fluent in fluents.values():
            problem.add_fluent(fluent, default_initial_value=False)
        up_objects = {o.name: o for o in lifted.all_objects}
        problem.add_objects(up_objects.values())
        never = _NeverTrue(added_predicates(domain), facts, manager.FALSE())
        mapping: dict[str, GroundAction] = {}
        for action in grounding.all_actions():
            operator = grounding.ground(action)
            if operator is None:
                continue
            preconditions = never.decide(operator.preconditions)
            if preconditions is None:
                continue
            base = "__".join((action.name, *action.args))
            escapes = escape_conditions(action, fixed_literals(preconditions), bans)
            for k, escape in enumerate(escapes):
                literals = [expression_of(a, fluents, up_objects) for a, _ in escape]
                extra = [e if value else manager.Not(e)
                         for e, (_, value) in zip(literals, escape, strict=True)]
                condition = environment.simplifier.simplify(manager.And(*preconditions, *extra))
                if condition.is_false():
                    continue
                action_name = base if escapes == [()] else f"{base}__allowed{k}"
                problem.add_action(_ground_action(action_name, operator, condition,
                                                  environment))
                mapping[action_name] = action
        for atom in facts:
            if atom[0] in fluents and all(arg in up_objects for arg in atom[1:]):
                problem.set_initial_value(expression_of(atom, fluents, up_objects), True)
        for expression in task_problem(domain, objects, goal).expanded.goals:
            simplified = environment.simplifier.simplify(expression)
            if not simplified.is_true():
                problem.add_goal(simplified)
        return cls(problem, MappingProxyType(mapping))


class _NeverTrue:
    """Decides the atoms that are false in every reachable state: not initially true, and
    of a predicate no action adds."""

    def __init__(self, added: frozenset[str], facts: frozenset[Atom], false: FNode):
        self.added = added
        self.facts = facts
        self.false = false

    def decide(self, preconditions: Sequence[FNode]) -> list[FNode] | None:
        """The preconditions with those atoms decided and simplified; None when false."""
        decided: list[FNode] = []
        for part in preconditions:
            environment = part.environment
            atoms = {e for e in environment.free_vars_extractor.get(part)
                     if e.fluent().name not in self.added and atom_of(e) not in self.facts}
            if atoms:
                part = environment.simplifier.simplify(
                    part.substitute({atom: self.false for atom in atoms}))
            if part.is_false():
                return None
            decided += conjuncts([part])
        return decided


def _ground_action(name: str, operator: GroundOperator, condition: FNode,
                   environment) -> InstantaneousAction:
    """`operator` as an action of the ground problem, deletes of added atoms dropped."""
    action = InstantaneousAction(name, _env=environment)
    for part in conjuncts([condition]):
        action.add_precondition(part)
    added = {effect.fluent for effect in operator.ground.effects if effect.value.is_true()}
    for effect in operator.ground.effects:
        if effect.value.is_true() or effect.fluent not in added:
            action.add_effect(effect.fluent, effect.value)
    return action
