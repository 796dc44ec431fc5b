"""A small STRIPS reading of a PDDL domain: ground an action, test and apply it, progress a
plan, evaluate a goal. The refinement and the executive use it to check, without a planner
call, whether a (predicted or observed) state still lets the rest of a plan reach the goal.

    domain = Domain.from_file("domains/push-planning.pddl")
    operator = domain.operator(GroundAction("push-to-side", ("large_box", "small_box", "right")))
    operator.applicable(facts), operator.apply(facts)

Facts are atoms, tuples of lower-case names: ``("on-side", "large_box", "small_box", "right")``.
Preconditions and goals may use ``and``, ``or``, ``not``, ``imply`` and ``=``; preconditions
also ``forall`` and ``exists`` over typed variables, which grounding expands over the
problem's objects (`Domain.operator` with `objects`). Effects are conjunctions of literals
(PDDL's delete-before-add), also under ``forall`` (a universal effect, expanded the same
way; an operator ground without the objects leaves it out). That covers every shipped
domain; a domain with conditional (``when``) or numeric effects is rejected with an
`InputError` naming it.
"""

import itertools
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from types import MappingProxyType

from perception.errors import InputError
from planner.sexpr import SExpr, SExprError, parse_sexpr, render
from planner.symbolic import GroundAction

__all__ = ["Atom", "ActionSchema", "Domain", "GroundOperator", "Progression", "UniversalEffect",
           "evaluate", "expand_quantifiers", "format_atom", "parse_atom", "progress"]

Atom = tuple[str, ...]
"""A ground atom: predicate name, then its arguments, all lower case."""


def format_atom(atom: Atom) -> str:
    return "(" + " ".join(atom) + ")"


def parse_atom(text: str) -> Atom:
    """``"(free small_box right)"`` -> ``("free", "small_box", "right")``."""
    expr = parse_sexpr(text)
    if not isinstance(expr, list) or not expr or any(not isinstance(e, str) for e in expr):
        raise InputError(f"expected a ground atom such as (free a right), found {text!r}")
    return tuple(expr)


def _substitute(expr: SExpr, binding: Mapping[str, str]) -> SExpr:
    if isinstance(expr, str):
        return binding.get(expr, expr)
    return [_substitute(part, binding) for part in expr]


def evaluate(formula: SExpr, facts: frozenset[Atom] | set[Atom]) -> bool:
    """Truth of a ground formula (and, or, not, imply, =, atoms) under the closed world."""
    if isinstance(formula, str) or not formula:
        raise InputError(f"expected a formula, found {render(formula) if formula else '()'}")
    head = formula[0]
    if head == "and":
        return all(evaluate(part, facts) for part in formula[1:])
    if head == "or":
        return any(evaluate(part, facts) for part in formula[1:])
    if head == "not":
        return not evaluate(formula[1], facts)
    if head == "imply":
        return (not evaluate(formula[1], facts)) or evaluate(formula[2], facts)
    if head == "=":
        return formula[1] == formula[2]
    if head in ("exists", "forall"):
        raise InputError(f"{render(formula)}: a quantifier is evaluated only in an action's "
                         "precondition grounded with the problem's objects")
    if head == "when":
        raise InputError(f"when is not supported in the executive's formulas: {render(formula)}")
    if any(not isinstance(part, str) for part in formula):
        raise InputError(f"expected (predicate argument ...), found {render(formula)}")
    return tuple(formula) in facts


def _quantified(formula: SExpr) -> bool:
    if isinstance(formula, str) or not formula:
        return False
    return formula[0] in ("forall", "exists") or any(_quantified(p) for p in formula[1:])


def _conjuncts(formula: SExpr) -> list[SExpr]:
    if isinstance(formula, list) and formula and formula[0] == "and":
        return [part for conjunct in formula[1:] for part in _conjuncts(conjunct)]
    return [formula]


def expand_quantifiers(formula: SExpr, members: Callable[[str], Sequence[str]]) -> SExpr:
    """`formula` with each ``(forall (?v - t ...) F)`` a conjunction and each ``(exists ...)``
    a disjunction of F over the objects `members(t)` of the variables' types."""
    if isinstance(formula, str) or not formula:
        return formula
    head = formula[0]
    if head in ("forall", "exists"):
        variables = _parameters(formula[1]) if isinstance(formula[1], list) else ()
        names = [name for name, _ in variables]
        parts = [expand_quantifiers(_substitute(formula[2], dict(zip(names, choice, strict=True))),
                                    members)
                 for choice in itertools.product(*(members(t) for _, t in variables))]
        return ["and" if head == "forall" else "or", *parts]
    return [head, *(expand_quantifiers(part, members) for part in formula[1:])]


@dataclass(frozen=True)
class UniversalEffect:
    """``(forall (variables) literal)`` in an action's effect."""

    variables: tuple[tuple[str, str], ...]
    atom: SExpr
    positive: bool

    @property
    def formula(self) -> SExpr:
        """``(forall (variables) atom)``, for `expand_quantifiers`."""
        return ["forall", [part for name, t in self.variables for part in (name, "-", t)],
                self.atom]


def _effect_literals(effect: SExpr, origin: str, variables: tuple[tuple[str, str], ...] = ()
                     ) -> tuple[list[SExpr], list[SExpr], list[UniversalEffect]]:
    """(add atoms, delete atoms, universal effects) of a conjunctive effect, still with
    variables; literals under `variables` (an enclosing forall) are universal."""
    if isinstance(effect, str) or not effect:
        raise InputError(f"{origin}: expected an effect formula, found {effect!r}")
    adds: list[SExpr] = []
    deletes: list[SExpr] = []
    universal: list[UniversalEffect] = []
    if effect[0] == "and":
        for part in effect[1:]:
            a, d, u = _effect_literals(part, origin, variables)
            adds += a
            deletes += d
            universal += u
    elif effect[0] == "forall" and len(effect) == 3 and isinstance(effect[1], list):
        return _effect_literals(effect[2], origin, variables + _parameters(effect[1]))
    elif effect[0] in ("forall", "when", "increase", "decrease", "assign"):
        raise InputError(f"{origin}: effect {render(effect)} is not STRIPS; the executive "
                         "handles conjunctions of literals, also under forall, only")
    else:
        positive = effect[0] != "not"
        atom = effect if positive else effect[1]
        if variables:
            universal.append(UniversalEffect(variables, atom, positive))
        else:
            (adds if positive else deletes).append(atom)
    return adds, deletes, universal


def _parameters(declaration: list[SExpr]) -> tuple[tuple[str, str], ...]:
    """``[?a, -, movable, ?b, ?c, -, item]`` -> ((?a, movable), (?b, item), (?c, item))."""
    result: list[tuple[str, str]] = []
    pending: list[str] = []
    index = 0
    while index < len(declaration):
        token = declaration[index]
        if token == "-":
            type_name = str(declaration[index + 1])
            result += [(name, type_name) for name in pending]
            pending = []
            index += 2
            continue
        pending.append(str(token))
        index += 1
    return tuple(result + [(name, "object") for name in pending])


@dataclass(frozen=True)
class GroundOperator:
    """An action with its arguments substituted."""

    action: GroundAction
    precondition: SExpr
    add: frozenset[Atom]
    delete: frozenset[Atom]

    def applicable(self, facts: frozenset[Atom]) -> bool:
        return evaluate(self.precondition, facts)

    def apply(self, facts: frozenset[Atom]) -> frozenset[Atom]:
        """Successor state: deletes first, then adds (PDDL semantics)."""
        return (facts - self.delete) | self.add

    def unmet_preconditions(self, facts: frozenset[Atom]) -> tuple[str, ...]:
        """The conjuncts of the precondition that are false, as PDDL text (nested
        conjunctions, such as an expanded forall, are opened)."""
        return tuple(render(part) for part in _conjuncts(self.precondition)
                     if not evaluate(part, facts))


@dataclass(frozen=True)
class ActionSchema:
    name: str
    parameters: tuple[tuple[str, str], ...]
    """(variable, type) pairs, e.g. (("?tgt", "movable"), ...)."""
    precondition: SExpr
    add: tuple[SExpr, ...]
    delete: tuple[SExpr, ...]
    universal: tuple[UniversalEffect, ...] = ()

    @cached_property
    def quantified(self) -> bool:
        """Whether the precondition has forall or exists, or the effect forall (grounding
        then needs the objects)."""
        return bool(self.universal) or _quantified(self.precondition)

    def ground(self, args: Sequence[str],
               members: Callable[[str], Sequence[str]] | None = None) -> GroundOperator:
        """The action on `args`; quantifiers are expanded over `members(type)` when given."""
        if len(args) != len(self.parameters):
            raise InputError(f"action {self.name} takes {len(self.parameters)} arguments "
                             f"({' '.join(v for v, _ in self.parameters)}), got {list(args)}")
        binding = {var: arg.lower() for (var, _), arg in zip(self.parameters, args, strict=True)}
        precondition = _substitute(self.precondition, binding)
        add = {tuple(_substitute(atom, binding)) for atom in self.add}
        delete = {tuple(_substitute(atom, binding)) for atom in self.delete}
        if members is not None and self.quantified:
            precondition = expand_quantifiers(precondition, members)
            for effect in self.universal:
                conjunction = expand_quantifiers(_substitute(effect.formula, binding), members)
                (add if effect.positive else delete).update(map(tuple, conjunction[1:]))
        return GroundOperator(
            action=GroundAction(self.name, tuple(a.lower() for a in args)),
            precondition=precondition, add=frozenset(add), delete=frozenset(delete))


@dataclass(frozen=True)
class Domain:
    """The parts of a PDDL domain the executive needs, and its text."""

    name: str
    text: str
    origin: str
    predicates: Mapping[str, int]
    """Predicate name -> arity."""
    predicate_types: Mapping[str, tuple[str, ...]]
    """Predicate name -> the type of each parameter."""
    types: Mapping[str, str]
    """Type -> its parent type (``object`` at the top)."""
    constants: Mapping[str, str]
    """Constant name -> type (e.g. the sides of push-planning)."""
    actions: Mapping[str, ActionSchema]
    parsed: SExpr = field(repr=False, default=())

    @classmethod
    def from_file(cls, path: str | Path) -> "Domain":
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8-sig")
        except OSError as error:
            raise InputError(f"{path}: cannot read the PDDL domain ({error})") from None
        return cls.from_text(text, str(path))

    @classmethod
    def from_text(cls, text: str, origin: str) -> "Domain":
        try:
            parsed = parse_sexpr(text)
        except SExprError as error:
            raise InputError(f"{origin}: not a PDDL domain ({error})") from None
        if not isinstance(parsed, list) or len(parsed) < 2 or parsed[0] != "define":
            raise InputError(f"{origin}: expected (define (domain NAME) ...)")
        name = str(parsed[1][1]) if isinstance(parsed[1], list) and len(parsed[1]) > 1 else "?"
        predicates: dict[str, int] = {}
        predicate_types: dict[str, tuple[str, ...]] = {}
        types: dict[str, str] = {}
        constants: dict[str, str] = {}
        actions: dict[str, ActionSchema] = {}
        for section in parsed[2:]:
            if not isinstance(section, list) or not section:
                continue
            head = section[0]
            if head == ":predicates":
                for declaration in section[1:]:
                    if isinstance(declaration, list) and declaration:
                        parameters = _parameters(declaration[1:])
                        predicates[str(declaration[0])] = len(parameters)
                        predicate_types[str(declaration[0])] = tuple(t for _, t in parameters)
            elif head == ":types":
                types.update(dict(_parameters(section[1:])))
            elif head in (":constants", ":objects"):
                constants.update(dict(_parameters(section[1:])))
            elif head == ":action":
                schema = _action(section, origin)
                actions[schema.name] = schema
        return cls(name, text, origin, MappingProxyType(predicates),
                   MappingProxyType(predicate_types), MappingProxyType(types),
                   MappingProxyType(constants), MappingProxyType(actions), parsed)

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

    def operator(self, action: GroundAction,
                 objects: Mapping[str, str] | None = None) -> GroundOperator:
        """`action` ground. Quantifiers (a precondition's, a universal effect's) are expanded
        over `objects` (name -> type) and the constants; without them the operator gives the
        other effects but cannot be tested."""
        try:
            schema = self.actions[action.name]
        except KeyError:
            raise InputError(f"{self.origin}: no action {action.name!r}; actions: "
                             f"{', '.join(self.actions)}") from None
        expand = objects is not None and schema.quantified
        return schema.ground(action.args, self.members(objects) if expand else None)


def _action(section: list[SExpr], origin: str) -> ActionSchema:
    name = str(section[1])
    keys = {str(section[i]): section[i + 1] for i in range(2, len(section) - 1, 2)}
    parameters = _parameters(keys.get(":parameters", []) or [])
    precondition = keys.get(":precondition", ["and"]) or ["and"]
    adds, deletes, universal = _effect_literals(keys.get(":effect", ["and"]) or ["and"],
                                                f"{origin}: {name}")
    return ActionSchema(name, parameters, precondition, tuple(adds), tuple(deletes),
                        tuple(universal))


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


def progress(
    domain: Domain, facts: Iterable[Atom], plan: Sequence[GroundAction], goal: SExpr | None = None,
    objects: Mapping[str, str] | None = None,
) -> Progression:
    """Applies `plan` from `facts`; checks each precondition and, at the end, `goal`.
    `objects` (name -> type) are needed when a precondition has quantifiers."""
    state = frozenset(facts)
    for index, action in enumerate(plan):
        operator = domain.operator(action, objects)
        if not operator.applicable(state):
            return Progression(False, index, operator.unmet_preconditions(state), state)
        state = operator.apply(state)
    if goal is not None and not evaluate(goal, state):
        return Progression(False, None, (render(goal),), state)
    return Progression(True, None, (), state)
