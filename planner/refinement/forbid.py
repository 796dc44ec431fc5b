"""Telling the symbolic planner that a grounded action failed where it was tried.

When no push realizes an action (refinement found no valid candidate), the action is
forbidden *in the situation it was tried in*, not everywhere: pushing the large box to the
right of the small box may be impossible from where it stands (the small box is in the
way) but possible once it has been pushed behind the small box first (thesis §5.2.4).

The situation is the action's *context*: the truth value of every atom relating the
action's objects to each other, e.g. for ``(push-to-side large_box small_box right)`` the
``on-side`` and ``occupies`` atoms between large_box and small_box (where the box stands
relative to the other). Facts about third objects do not count, so the planner cannot
lift a ban by changing something unrelated; nor do learned ``obstructs`` facts
(`planner.refinement.obstruction`), which say what is in the way, not where the objects are.

The planner gets the problem ground (`planner.pddl.planning_task`), and a banned ground
action is replaced by copies whose preconditions allow exactly the situations that match
none of its failing contexts (`escape_conditions`): the disjunction "some context atom
differs from each failing context", written out along the trie of the contexts (at most
one copy per context and atom). The domain files are not changed.
"""

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from planner.abstraction.grounding import OBSTRUCTS, SymbolicState
from planner.pddl.atoms import Atom, format_atom
from planner.pddl.domain import Domain
from planner.pddl.symbolic import GroundAction

__all__ = ["ForbiddenAction", "Literal", "action_context", "escape_conditions"]

Literal = tuple[Atom, bool]
"""An atom and the truth value it must have."""


@dataclass(frozen=True)
class ForbiddenAction:
    """A grounded action banned in one context."""

    action: GroundAction
    context_true: frozenset[Atom]
    """Context atoms that held when it failed."""
    context_false: frozenset[Atom]
    """Context atoms that did not hold."""
    reason: str

    def describe(self) -> str:
        shown = ", ".join(format_atom(a) for a in sorted(self.context_true)) or "none"
        return f"{self.action} forbidden where it failed (context facts: {shown}): {self.reason}"

    def to_json(self) -> dict:
        return {"action": str(self.action), "reason": self.reason,
                "context": sorted(format_atom(a) for a in self.context_true)}


def _context_atoms(domain: Domain, state: SymbolicState, action: GroundAction) -> list[Atom]:
    """The atoms relating the action's objects to each other: every type-correct atom with
    two or more of them (and constants in the other places; no object twice). Where there
    are none, the atoms over any one of them."""
    objects = {arg: state.objects[arg] for arg in action.args if arg in state.objects}
    if not objects:
        return []
    of_type = domain.members(objects)
    atoms: list[Atom] = []
    for predicate, parameter_types in domain.predicate_types.items():
        if predicate == OBSTRUCTS:  # what refinement learned, not where the objects are
            continue
        choices = [of_type(wanted) for wanted in parameter_types]
        for args in itertools.product(*choices):
            named = [a for a in args if a in objects]
            if named and len(set(named)) == len(named):
                atoms.append((predicate, *args))
    relational = [atom for atom in atoms if sum(arg in objects for arg in atom[1:]) >= 2]
    return sorted(relational or atoms)


def action_context(
    domain: Domain, state: SymbolicState, action: GroundAction, reason: str
) -> ForbiddenAction:
    """The ban of `action` in the situation `state`."""
    atoms = _context_atoms(domain, state, action)
    true = frozenset(a for a in atoms if a in state.facts)
    return ForbiddenAction(action, true, frozenset(atoms) - true, reason)


def _escapes(contexts: list[dict[Atom, bool]], atoms: list[Atom], depth: int,
             prefix: tuple[Literal, ...], fixed: dict[Atom, bool]) -> list[tuple[Literal, ...]]:
    """Walks the trie of `contexts` over `atoms` and leaves it at each missing branch."""
    if depth == len(atoms):
        return []  # the assignment equals a failing context: banned
    atom = atoms[depth]
    values = (fixed[atom],) if atom in fixed else (True, False)
    paths: list[tuple[Literal, ...]] = []
    for value in values:
        matching = [c for c in contexts if c[atom] == value]
        literal = () if atom in fixed else ((atom, value),)
        if not matching:
            paths.append(prefix + literal)
        else:
            paths += _escapes(matching, atoms, depth + 1, prefix + literal, fixed)
    return paths


def escape_conditions(action: GroundAction, fixed: Mapping[Atom, bool],
                      bans: Sequence[ForbiddenAction]) -> list[tuple[Literal, ...]]:
    """Conjunctions of literals under which `action` stays allowed despite those of `bans`
    that name it: together they cover exactly the situations whose context matches none
    of the failing contexts (``[()]``, no condition, when none names it). Context atoms
    whose value the action's ground precondition fixes (`fixed`) are not repeated."""
    group = [ban for ban in bans if ban.action == action]
    if not group:
        return [()]
    atoms = sorted(set().union(*(ban.context_true | ban.context_false for ban in group)))
    contexts = [{atom: atom in ban.context_true for atom in atoms} for ban in group]
    fixed = {atom: value for atom, value in fixed.items() if atom in set(atoms)}
    return _escapes(contexts, atoms, 0, (), fixed)
