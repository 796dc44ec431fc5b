"""Learning from a failed push that an object is in the way (push-planning's `obstructs`).

When no candidate of ``(push-to-side ?tgt ?obj ?s)`` is valid, the rejections say why. If
most of the candidates that hit another object (rejected because it moved too much or
fell, `Rejection.DISTURBS` / `FELL`) hit the same third object c, c is in the way: the
fact ``(obstructs c tgt obj s)`` is added to the symbolic state, push-to-side then needs
it false, and the planner pushes c out of the path first (``clear-path``). The counts
are the evidence, kept with the fact for the report.
"""

from dataclasses import dataclass

from planner.grounding import OBSTRUCTS
from planner.refinement_types import ActionAttempt, Rejection
from planner.strips import Atom, Domain, format_atom
from planner.symbolic import GroundAction

__all__ = ["MAJORITY_SHARE", "MIN_HIT_SHARE", "OBSTRUCTS", "Obstruction", "find_obstruction",
           "learns_obstructions"]

OBSTRUCTED_ACTION = "push-to-side"
HITS = (Rejection.DISTURBS, Rejection.FELL)
MAJORITY_SHARE = 0.5
"""The obstacle is blamed in more than this share of the candidates that hit something: one
object mostly in the way, not pushes that scatter over several neighbours (moving one of
those would not free the push)."""
MIN_HIT_SHARE = 0.1
"""Hits must be at least this share of all candidates: when nearly every candidate failed
for another reason (the region out of reach, the effect missed), moving the obstacle would
not make the push possible."""


@dataclass(frozen=True)
class Obstruction:
    """`obstacle` is in the way of `action` (a push-to-side); the evidence with it."""

    obstacle: str
    """PDDL name (lower case)."""
    action: GroundAction
    blamed: int
    """Candidates that hit the obstacle."""
    hits: int
    """Candidates that hit any other object."""
    candidates: int

    @property
    def atom(self) -> Atom:
        return (OBSTRUCTS, self.obstacle, *self.action.args)

    def describe(self) -> str:
        return (f"{format_atom(self.atom)}: {self.obstacle} was hit by {self.blamed} of the "
                f"{self.hits} candidates of {self.action} that hit another object "
                f"({self.candidates} sampled, none valid)")

    def to_json(self) -> dict:
        return {"fact": format_atom(self.atom), "obstacle": self.obstacle,
                "action": str(self.action), "blamed": self.blamed, "hits": self.hits,
                "candidates": self.candidates}


def learns_obstructions(domain: Domain) -> bool:
    """Whether the domain has the `obstructs` predicate over a push-to-side's arguments."""
    arity = len(domain.actions[OBSTRUCTED_ACTION].parameters) \
        if OBSTRUCTED_ACTION in domain.actions else -1
    return domain.predicates.get(OBSTRUCTS) == arity + 1


def find_obstruction(attempt: ActionAttempt, domain: Domain) -> Obstruction | None:
    """The object the failed `attempt` shows in the way (see the module docstring), or None:
    another action, too few hits, no majority, or the domain cannot say so."""
    action = attempt.action
    if action.name != OBSTRUCTED_ACTION or attempt.ranked or not learns_obstructions(domain):
        return None
    hits = [e for e in attempt.evaluations if e.rejection in HITS]
    if not hits or len(hits) < MIN_HIT_SHARE * len(attempt.evaluations):
        return None
    named = set(action.args)
    counts: dict[str, int] = {}
    for evaluation in hits:
        for name in {b.lower() for b in evaluation.blamed} - named:
            counts[name] = counts.get(name, 0) + 1
    if not counts:
        return None
    obstacle = min(counts, key=lambda name: (-counts[name], name))
    if counts[obstacle] <= MAJORITY_SHARE * len(hits):
        return None
    return Obstruction(obstacle, action, counts[obstacle], len(hits), len(attempt.evaluations))
