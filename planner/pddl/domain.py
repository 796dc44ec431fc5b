"""A PDDL domain read by unified-planning, and its actions ground on a scene's objects.

    domain = Domain.from_file("domains/push-planning.pddl")
    operator = domain.operator(GroundAction("push-to-side", ("large_box", "small_box", "right")),
                               objects)
    operator.add, operator.delete, operator.preconditions

Grounding is unified-planning's: its quantifiers remover expands ``forall`` and ``exists``
over the objects, and its grounder substitutes the arguments and decides equalities.
Effects must be conjunctions of literals, also under ``forall``; a domain with conditional
(``when``) or numeric effects is rejected with an `InputError` naming the action.
"""

import functools
import itertools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

from unified_planning.engines import CompilationKind
from unified_planning.engines.compilers.grounder import GrounderHelper
from unified_planning.model import FNode, InstantaneousAction, Object, Problem
from unified_planning.shortcuts import Compiler, get_environment

from perception.errors import InputError
from planner.pddl.atoms import Atom, atom_of
from planner.pddl.files import PddlText, domain_name, read_domain_text
from planner.pddl.symbolic import GroundAction

__all__ = ["ActionSchema", "Domain", "GroundOperator", "conjuncts"]


@dataclass(frozen=True)
class ActionSchema:
    """An action of the domain: its name and its (parameter, type) pairs, e.g.
    ``(("tgt", "movable"), ("obj", "item"), ("s", "side"))``."""

    name: str
    parameters: tuple[tuple[str, str], ...]

    @property
    def roles(self) -> tuple[str, ...]:
        """The parameters' names, in order."""
        return tuple(name for name, _ in self.parameters)


def conjuncts(expressions: Sequence[FNode]) -> list[FNode]:
    """The conjuncts of a conjunction of `expressions`, nested ones opened."""
    opened: list[FNode] = []
    for expression in expressions:
        if expression.is_and():
            opened += conjuncts(expression.args)
        elif not expression.is_true():
            opened.append(expression)
    return opened


@dataclass(frozen=True)
class GroundOperator:
    """An action with its arguments substituted and its quantifiers expanded."""

    action: GroundAction
    preconditions: tuple[FNode, ...]
    """Ground conjuncts (unified-planning expressions)."""
    add: frozenset[Atom]
    delete: frozenset[Atom]
    """Every atom the action deletes; one also added ends up true (PDDL's delete before
    add)."""
    ground: InstantaneousAction = field(repr=False, compare=False)
    """The ground unified-planning action."""


@dataclass(frozen=True, eq=False)
class Domain:
    """A PDDL domain as unified-planning reads it, with the names the executive uses."""

    name: str
    origin: str
    text: str
    lifted: Problem = field(repr=False)
    """The domain as a problem without objects, initial state or goal."""
    predicates: Mapping[str, int]
    """Predicate name -> arity."""
    predicate_types: Mapping[str, tuple[str, ...]]
    """Predicate name -> the type of each parameter."""
    types: Mapping[str, str]
    """Type -> its parent type (``object`` at the top)."""
    constants: Mapping[str, str]
    """Constant name -> type (e.g. the sides of push-planning)."""
    actions: Mapping[str, ActionSchema]

    @classmethod
    def from_file(cls, path: str | Path) -> "Domain":
        source = PddlText.from_file(path, "domain")
        return _domain(source.text, source.origin)

    @classmethod
    def from_text(cls, text: str, origin: str) -> "Domain":
        return _domain(text, origin)

    def is_subtype(self, type_name: str, ancestor: str) -> bool:
        """Whether `type_name` is `ancestor` or derives from it."""
        seen: set[str] = set()
        while type_name not in seen:
            if type_name == ancestor or ancestor == "object":
                return True
            seen.add(type_name)
            type_name = self.types.get(type_name, "object")
        return False

    def members(self, objects: Mapping[str, str]) -> Callable[[str], tuple[str, ...]]:
        """The names of a type among the constants and `objects` (name -> type)."""
        typed = dict(self.constants) | dict(objects)

        def of_type(type_name: str) -> tuple[str, ...]:
            return tuple(name for name, t in typed.items() if self.is_subtype(t, type_name))

        return of_type

    def schema(self, name: str) -> ActionSchema:
        try:
            return self.actions[name]
        except KeyError:
            raise InputError(f"{self.origin}: no action {name!r}; actions: "
                             f"{', '.join(self.actions)}") from None

    def operator(self, action: GroundAction,
                 objects: Mapping[str, str] | None = None) -> GroundOperator:
        """`action` ground over `objects` (name -> type) and the constants: its quantifiers
        range over them. Without `objects`, over its own arguments alone."""
        schema = self.schema(action.name)
        if len(action.args) != len(schema.parameters):
            raise InputError(f"action {schema.name} takes {len(schema.parameters)} arguments "
                             f"({' '.join('?' + r for r in schema.roles)}), got "
                             f"{list(action.args)}")
        if objects is None:
            objects = {arg: t for arg, (_, t) in zip(action.args, schema.parameters, strict=True)
                       if arg not in self.constants}
        return self.grounding(objects).operator(action)

    def grounding(self, objects: Mapping[str, str]) -> "Grounding":
        """The domain's actions ground over `objects` (name -> type), cached."""
        return _grounding(self, tuple(sorted(objects.items())))


class Grounding:
    """The actions of a domain ground over one set of objects, each once."""

    def __init__(self, domain: Domain, objects: Mapping[str, str]):
        self.domain = domain
        self.objects = dict(objects)
        problem = domain.lifted.clone()
        for name, type_name in objects.items():
            if name not in domain.constants:
                problem.add_object(Object(name, problem.user_type(type_name), problem.environment))
        self.problem = problem
        compiled = Compiler(name="up_quantifiers_remover").compile(
            problem, CompilationKind.QUANTIFIERS_REMOVING)
        # static fluents are not pruned: the facts are not known here
        self._helper = GrounderHelper(compiled.problem, prune_actions=False)
        self._actions = {a.name: a for a in compiled.problem.actions}
        self._operators: dict[GroundAction, GroundOperator | None] = {}

    def ground(self, action: GroundAction) -> GroundOperator | None:
        """`action` ground, or None when its precondition is false whatever holds (e.g.
        an object pushed to a side of itself)."""
        if action not in self._operators:
            self._operators[action] = self._ground(action)
        return self._operators[action]

    def _ground(self, action: GroundAction) -> GroundOperator | None:
        problem = self.problem
        manager = problem.environment.expression_manager
        params = tuple(manager.ObjectExp(problem.object(arg)) for arg in action.args)
        ground = self._helper.ground_action(self._actions[action.name], params)
        if ground is None:
            return None
        add, delete = set(), set()
        for effect in ground.effects:
            (add if effect.value.is_true() else delete).add(atom_of(effect.fluent))
        return GroundOperator(action, tuple(conjuncts(ground.preconditions)), frozenset(add),
                              frozenset(delete), ground)

    def operator(self, action: GroundAction) -> GroundOperator:
        """`action` ground; one whose precondition can never hold has none."""
        operator = self.ground(action)
        if operator is None:
            return GroundOperator(action, (get_environment().expression_manager.FALSE(),),
                                  frozenset(), frozenset(), InstantaneousAction(
                                      "never", _env=self.problem.environment))
        return operator

    def all_actions(self) -> list[GroundAction]:
        """Every type-correct grounding of every action, in the domain's order of actions
        and the objects' order (constants first)."""
        of_type = self.domain.members(self.objects)
        return [GroundAction(schema.name, tuple(args))
                for schema in self.domain.actions.values()
                for args in itertools.product(*(of_type(t) for _, t in schema.parameters))]


@functools.lru_cache(maxsize=32)
def _grounding(domain: Domain, objects: tuple[tuple[str, str], ...]) -> Grounding:
    return Grounding(domain, dict(objects))


@functools.lru_cache(maxsize=16)
def _domain(text: str, origin: str) -> Domain:
    lifted = read_domain_text(PddlText(text, origin))
    for action in lifted.actions:
        if not isinstance(action, InstantaneousAction):
            raise InputError(f"{origin}: {action.name}: only instantaneous actions are "
                             "supported")
        for effect in action.effects:
            if effect.is_conditional() or not effect.is_assignment():
                raise InputError(f"{origin}: {action.name}: effect {effect} is not STRIPS; "
                                 "the executive handles conjunctions of literals, also "
                                 "under forall, only")
    predicates = {f.name: f.arity for f in lifted.fluents}
    predicate_types = {f.name: tuple(p.type.name for p in f.signature) for f in lifted.fluents}
    types = {t.name: (t.father.name if t.father is not None else "object")
             for t in lifted.user_types}
    constants = {o.name: o.type.name for o in lifted.all_objects}
    actions = {a.name: ActionSchema(a.name, tuple((p.name, p.type.name) for p in a.parameters))
               for a in lifted.actions}
    return Domain(domain_name(lifted), origin, text, lifted, MappingProxyType(predicates),
                  MappingProxyType(predicate_types), MappingProxyType(types),
                  MappingProxyType(constants), MappingProxyType(actions))
