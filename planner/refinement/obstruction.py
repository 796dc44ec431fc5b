"""Learning from a failed push that an object is in the way (push-planning's `obstructs`).

When no candidate of ``(push-to-side ?tgt ?obj ?s)`` is valid, the rejections say why. If
most of the candidates that hit another object (rejected because it moved too much or
fell, `Rejection.DISTURBS` / `FELL`) hit the same third object c, c is in the way: the
fact ``(obstructs c tgt obj s)`` is added to the symbolic state, push-to-side then needs
it false, and the planner pushes c out of the path first (``clear-path``). The counts
are the evidence, kept with the fact for the report.

The robot's arm is evidence too (`sweep_obstruction`): when refinement found valid pushes
but the robot refused them all because its arm's motion would sweep the same third object
in most of those it tried, that object is in the way of the push as the robot must do it.
Such an obstruction keeps where the arm passed low enough to touch the obstacle
(`Obstruction.arm_region`): clearing the path means leaving that region too, not only the
corridor the pushed object and the hand sweep (`planner.refinement.push_sampling.cleared_path`).
"""

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import shapely
from shapely.geometry.base import BaseGeometry

from planner.abstraction.grounding import OBSTRUCTS
from planner.action_bindings import Refinement, bind, bound_or_none, names_of
from planner.pddl.atoms import Atom, format_atom
from planner.pddl.domain import Domain
from planner.pddl.symbolic import GroundAction
from planner.refinement.refinement_types import ActionAttempt, Rejection

__all__ = ["MAJORITY_SHARE", "MIN_HIT_SHARE", "OBSTRUCTS", "Obstruction", "find_obstruction",
           "learns_obstructions", "sweep_obstruction"]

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
    by_arm: bool = False
    """The evidence: the robot's arm would sweep the obstacle (`blamed` of the `hits`
    valid pushes it tried, `candidates` of them), not refinement's candidates hitting it."""
    arm_region: BaseGeometry | None = field(default=None, compare=False, repr=False)
    """By the arm: where on the table its motions in those pushes passed low enough to
    touch the obstacle (m); the clear-path pushes the obstacle out of it too."""

    @property
    def atom(self) -> Atom:
        bound = bind(self.action)
        return (OBSTRUCTS, self.obstacle, bound.moved, bound.reference, bound.side)

    def evidence(self) -> str:
        """Why the fact was learned: the counts."""
        if self.by_arm:
            return (f"the robot's arm would sweep {self.obstacle} in {self.blamed} of the "
                    f"{self.candidates} valid pushes of {self.action} it tried (it refused "
                    "them all)")
        return (f"{self.obstacle} was hit by {self.blamed} of the {self.hits} candidates of "
                f"{self.action} that hit another object ({self.candidates} sampled, none "
                "valid)")

    def describe(self) -> str:
        return f"{format_atom(self.atom)}: {self.evidence()}"

    def to_json(self) -> dict:
        entry = {"fact": format_atom(self.atom), "obstacle": self.obstacle,
                 "action": str(self.action), "blamed": self.blamed, "hits": self.hits,
                 "candidates": self.candidates, "by_arm": self.by_arm,
                 "evidence": self.evidence()}
        if self.arm_region is not None:
            minx, miny, maxx, maxy = self.arm_region.bounds
            entry["arm_region"] = {"area_m2": round(self.arm_region.area, 4),
                                   "bounds_m": [round(v, 3) for v in (minx, miny, maxx, maxy)]}
        return entry


def learns_obstructions(domain: Domain) -> bool:
    """Whether the domain can say so: `obstructs` over the obstacle and the pushed object,
    reference and side of a push into a region, and an action that clears the path."""
    return (domain.predicates.get(OBSTRUCTS) == 4
            and any(name in domain.actions for name in names_of([Refinement.OUT_OF_PATH]))
            and any(name in domain.actions for name in names_of([Refinement.INTO_REGION])))


def find_obstruction(attempt: ActionAttempt, domain: Domain) -> Obstruction | None:
    """The object the failed `attempt` shows in the way (see the module docstring), or None:
    another action, too few hits, no majority, or the domain cannot say so."""
    action = attempt.action
    if not _obstructable(action) or attempt.ranked or not learns_obstructions(domain):
        return None
    hits = [e for e in attempt.evaluations if e.rejection in HITS]
    if not hits or len(hits) < MIN_HIT_SHARE * len(attempt.evaluations):
        return None
    majority = _majority([{b.lower() for b in e.blamed} for e in hits], set(action.args))
    if majority is None:
        return None
    return Obstruction(majority[0], action, majority[1], len(hits), len(attempt.evaluations))


def sweep_obstruction(action: GroundAction, swept: Sequence[frozenset[str]],
                      domain: Domain, regions: Sequence[Mapping[str, BaseGeometry]] = ()
                      ) -> Obstruction | None:
    """The object the robot's arm would sweep in most of the valid pushes of `action` it
    tried and refused (`swept`: per push, the objects its arms' motions would touch, PDDL
    names; empty where something else stopped it), or None: another action, no majority,
    or the domain cannot say so. `regions`: per push, where the arm passed low enough to
    touch each swept object; their union for the obstacle is its `arm_region`."""
    if not _obstructable(action) or not swept or not learns_obstructions(domain):
        return None
    majority = _majority([set(objects) for objects in swept], set(action.args))
    if majority is None:
        return None
    obstacle = majority[0]
    where = [r[obstacle] for r in regions if obstacle in r]
    return Obstruction(obstacle, action, majority[1], sum(bool(o) for o in swept),
                       len(swept), by_arm=True,
                       arm_region=shapely.union_all(where) if where else None)


def _obstructable(action: GroundAction) -> bool:
    """Whether an object can be learned to be in the way of `action`: a push into a side
    region."""
    bound = bound_or_none(action)
    return bound is not None and bound.refinement is Refinement.INTO_REGION


def _majority(groups: Sequence[set[str]], excluded: set[str]) -> tuple[str, int] | None:
    """The name in more than `MAJORITY_SHARE` of `groups` (first by count, then by name),
    `excluded` left out, with its count; None when there is none."""
    counts: dict[str, int] = {}
    for names in groups:
        for name in names - excluded:
            counts[name] = counts.get(name, 0) + 1
    if not counts:
        return None
    name = min(counts, key=lambda n: (-counts[n], n))
    return (name, counts[name]) if counts[name] > MAJORITY_SHARE * len(groups) else None
