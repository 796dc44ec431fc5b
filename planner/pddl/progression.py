"""Symbolic progression and goal tests with unified-planning's SequentialSimulator.

    outcome = progress(domain, state.facts, plan, goal, state.objects)
    outcome.valid, outcome.failed_at, outcome.unmet, outcome.final

The refinement and the executive use it to check, without a planner call, whether a
(predicted or observed) state still lets the rest of a plan reach the goal. The simulator
applies PDDL's semantics, delete before add included; quantifiers range over the objects.
"""

import functools
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from unified_planning.engines import CompilationKind
from unified_planning.model import FNode, Problem, UPState
from unified_planning.model.walkers import StateEvaluator
from unified_planning.shortcuts import Compiler, SequentialSimulator

from planner.pddl.atoms import Atom, expression_of, pddl_text
from planner.pddl.domain import Domain, conjuncts
from planner.pddl.files import PddlText, problem_text, read_problem_text
from planner.pddl.symbolic import GroundAction

__all__ = ["Progression", "TaskProblem", "goal_holds", "normal_goal", "progress",
           "task_problem"]

NO_GOAL = "(and)"


def normal_goal(goal: str | None) -> str:
    """A goal formula on one line (how messages show it)."""
    return " ".join((goal or NO_GOAL).split())


@dataclass(frozen=True)
class Progression:
    """Outcome of applying a plan symbolically from a state."""

    valid: bool
    """Every action was applicable and the goal (if given) holds at the end."""
    failed_at: int | None
    """Index of the first inapplicable action; None if all applied."""
    unmet: tuple[str, ...]
    """Its false preconditions, or the goal when only the goal failed."""
    final: frozenset[Atom]


class TaskProblem:
    """A domain with typed objects and a goal, as unified-planning problems: `problem` as
    read, `expanded` with its quantifiers expanded over the objects (what the simulator
    runs, so that a failing ``forall`` names the atom that fails)."""

    def __init__(self, domain: Domain, objects: Mapping[str, str], goal: str):
        self.domain = domain
        self.goal = goal
        declared = {n: t for n, t in objects.items() if n not in domain.constants}
        text = problem_text(domain.name, goal, declared, ())
        self.problem: Problem = read_problem_text(
            PddlText(domain.text, domain.origin),
            PddlText(text, f"problem generated from goal {goal!r} and {len(declared)} objects"))
        self.expanded: Problem = Compiler(name="up_quantifiers_remover").compile(
            self.problem, CompilationKind.QUANTIFIERS_REMOVING).problem
        self.simulator = SequentialSimulator(self.expanded)
        self._evaluator = StateEvaluator(self.expanded)
        self._fluents = {f.name: f for f in self.expanded.fluents}
        self._objects = {o.name: o for o in self.expanded.all_objects}
        self._true = self.expanded.environment.expression_manager.TRUE()

    def state(self, facts: Iterable[Atom]) -> UPState:
        """The closed-world state where exactly `facts` hold (those over unknown names are
        left out)."""
        values = {expression_of(atom, self._fluents, self._objects): self._true
                  for atom in facts
                  if atom[0] in self._fluents and all(a in self._objects for a in atom[1:])}
        return UPState(values, self.expanded)

    def holds(self, expression: FNode, state: UPState) -> bool:
        return self._evaluator.evaluate(expression, state).bool_constant_value()

    def true_atoms(self, state: UPState, candidates: Iterable[Atom]) -> frozenset[Atom]:
        """The atoms among `candidates` that hold in `state`."""
        expressions = {atom: expression_of(atom, self._fluents, self._objects)
                       for atom in candidates
                       if atom[0] in self._fluents and all(a in self._objects for a in atom[1:])}
        return frozenset(atom for atom, e in expressions.items()
                         if state.get_value(e).bool_constant_value())

    def parameters(self, action: GroundAction) -> tuple[FNode, ...]:
        manager = self.expanded.environment.expression_manager
        return tuple(manager.ObjectExp(self._objects[arg]) for arg in action.args)

    def unmet(self, action: GroundAction, state: UPState) -> tuple[str, ...]:
        """The false conjuncts of `action`'s precondition in `state`, as PDDL."""
        unsatisfied, _ = self.simulator.get_unsatisfied_conditions(
            state, self.expanded.action(action.name), self.parameters(action))
        return tuple(pddl_text(part) for part in conjuncts(unsatisfied)
                     if not self.holds(part, state))


@functools.lru_cache(maxsize=32)
def _task_problem(domain: Domain, objects: tuple[tuple[str, str], ...], goal: str
                  ) -> TaskProblem:
    return TaskProblem(domain, dict(objects), goal)


def task_problem(domain: Domain, objects: Mapping[str, str], goal: str | None = None
                 ) -> TaskProblem:
    """The task of `objects` and `goal` (None: no goal), cached."""
    return _task_problem(domain, tuple(sorted(objects.items())), normal_goal(goal))


def progress(
    domain: Domain, facts: Iterable[Atom], plan: Sequence[GroundAction],
    goal: str | None = None, objects: Mapping[str, str] | None = None,
) -> Progression:
    """Applies `plan` from `facts` over `objects` (name -> type); checks each precondition
    and, at the end, `goal` (None: none)."""
    if objects is None:
        raise TypeError("progress needs the objects (name -> type) its quantifiers range over")
    return _progress(domain, frozenset(facts), tuple(plan), goal,
                     tuple(sorted(objects.items())))


@functools.lru_cache(maxsize=1024)
def _progress(domain: Domain, facts: frozenset[Atom], plan: tuple[GroundAction, ...],
              goal: str | None, object_types: tuple[tuple[str, str], ...]) -> Progression:
    """`progress`, cached: refinement checks the rest of the plan after each of hundreds
    of candidates, whose predicted scenes ground to a few distinct states (bench refine on
    default: 740 checks, 5 states)."""
    objects = dict(object_types)
    task = task_problem(domain, objects, goal)
    state = task.state(facts)
    touched: set[Atom] = set(facts)
    for index, action in enumerate(plan):
        known = action.name in domain.actions and all(
            arg in objects or arg in domain.constants for arg in action.args)
        if not known or not task.simulator.is_applicable(
                state, task.expanded.action(action.name), task.parameters(action)):
            unmet = task.unmet(action, state) if known else (f"{action} names no action or "
                                                             "object of the task",)
            return Progression(False, index, unmet, task.true_atoms(state, touched))
        operator = domain.operator(action, objects)
        touched |= operator.add | operator.delete
        state = task.simulator.apply(state, task.expanded.action(action.name),
                                     task.parameters(action))
    final = task.true_atoms(state, touched)
    if goal is not None and not task.simulator.is_goal(state):
        return Progression(False, None, (normal_goal(goal),), final)
    return Progression(True, None, (), final)


def goal_holds(domain: Domain, objects: Mapping[str, str], facts: Iterable[Atom], goal: str
               ) -> bool:
    """Whether `goal` holds where exactly `facts` hold."""
    task = task_problem(domain, objects, goal)
    return task.simulator.is_goal(task.state(facts))
