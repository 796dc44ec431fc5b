"""Which refinement and which skill realise each PDDL action, and the role of each argument.

    bound = bind(GroundAction("push-to-side", ("large_box", "small_box", "right")))
    bound.refinement is Refinement.INTO_REGION
    bound.moved, bound.reference, bound.side        # "large_box", "small_box", "right"

One entry per action schema of the shipped domains, its arguments named by the domain's
parameters (``?tgt``, ``?obj``, ``?s``), never by position; `tests/planner/
test_action_bindings.py` checks every entry against its domain. Adding an action means
adding one entry here, and a refinement or skill only when none of these fits.
"""

from collections.abc import Iterable
from dataclasses import dataclass
from enum import Enum

from perception.errors import InputError
from planner.pddl.symbolic import GroundAction

__all__ = ["ACTION_BINDINGS", "ActionBinding", "BoundAction", "Refinement", "Skill", "bind",
           "bound_or_none", "names_of"]


class Refinement(Enum):
    """How refinement samples and judges the pushes or grasps of an action."""

    INTO_REGION = "push the object into region(reference, side)"
    OUT_OF_REGION = "push the object out of region(reference, side)"
    OUT_OF_PATH = "push the object out of the path of another object's push to a side"
    FREE_PUSH = "push the object on its supporter, anywhere it stays up"
    LIFT = "lift the object (the arm is the robot's grasp planner's choice)"
    HAND_OVER = "hand the held object over"


class Skill(Enum):
    """The robot skill that executes an action."""

    PUSH = "push"
    LIFT = "lift"
    HAND_OVER = "hand-over"


@dataclass(frozen=True)
class ActionBinding:
    """An action schema bound to its refinement and skill; each role names a parameter."""

    action: str
    parameters: tuple[str, ...]
    """The schema's parameter names, in the domain's order (without ``?``)."""
    refinement: Refinement
    skill: Skill
    moved: str
    """The object the action pushes, lifts or hands over."""
    reference: str | None = None
    """The object whose side region the action is about, or the supporter."""
    side: str | None = None
    pushed: str | None = None
    """clear-path: the object whose push path is cleared."""
    secured: str | None = None
    """The object the second hand secures."""
    hand: str | None = None
    second_hand: str | None = None
    strokes: bool = False
    """May be realised by several straight strokes (`planner.refinement.push_strokes`)."""

    def __post_init__(self) -> None:
        for role in ROLES:
            name = getattr(self, role)
            if name is not None and name not in self.parameters:
                raise ValueError(f"{self.action}: role {role} names ?{name}, not a parameter")


ROLES = ("moved", "reference", "side", "pushed", "secured", "hand", "second_hand")

_PUSH_TO_SIDE = ("tgt", "obj", "s")
_CLEARING_SIDE = ("clr", "obj", "s")

ACTION_BINDINGS: dict[str, ActionBinding] = {b.action: b for b in (
    # push-planning.pddl
    ActionBinding("push-to-side", _PUSH_TO_SIDE, Refinement.INTO_REGION, Skill.PUSH,
                  moved="tgt", reference="obj", side="s", strokes=True),
    ActionBinding("make-side-free", _CLEARING_SIDE, Refinement.OUT_OF_REGION, Skill.PUSH,
                  moved="clr", reference="obj", side="s", strokes=True),
    ActionBinding("push-out-of-side", _CLEARING_SIDE, Refinement.OUT_OF_REGION, Skill.PUSH,
                  moved="clr", reference="obj", side="s", strokes=True),
    ActionBinding("clear-path", ("c", "tgt", "obj", "s"), Refinement.OUT_OF_PATH, Skill.PUSH,
                  moved="c", pushed="tgt", reference="obj", side="s"),
    # robot-actions.pddl
    ActionBinding("push", ("a", "b", "h"), Refinement.FREE_PUSH, Skill.PUSH,
                  moved="a", reference="b", hand="h"),
    ActionBinding("push-secured", ("a", "b", "h", "hs"), Refinement.FREE_PUSH, Skill.PUSH,
                  moved="a", secured="b", hand="h", second_hand="hs"),
    ActionBinding("lift", ("a", "b", "h"), Refinement.LIFT, Skill.LIFT,
                  moved="a", reference="b", hand="h"),
    ActionBinding("lift-secured", ("a", "b", "h", "hs"), Refinement.LIFT, Skill.LIFT,
                  moved="a", secured="b", hand="h", second_hand="hs"),
    ActionBinding("hand-over", ("a", "h"), Refinement.HAND_OVER, Skill.HAND_OVER,
                  moved="a", hand="h"),
)}


@dataclass(frozen=True)
class BoundAction:
    """A ground action with its binding: its arguments by role."""

    action: GroundAction
    binding: ActionBinding

    def role(self, role: str) -> str | None:
        """The argument that plays `role` (None when the action has no such role)."""
        parameter = getattr(self.binding, role)
        if parameter is None:
            return None
        return self.action.args[self.binding.parameters.index(parameter)]

    def with_roles(self, **values: str) -> GroundAction:
        """The action with each given role's argument replaced, e.g.
        ``with_roles(hand=b, second_hand=a)`` swaps the hands of a secured action."""
        args = list(self.action.args)
        for role, value in values.items():
            args[self.binding.parameters.index(getattr(self.binding, role))] = value
        return GroundAction(self.action.name, tuple(args))

    @property
    def refinement(self) -> Refinement:
        return self.binding.refinement

    @property
    def moved(self) -> str:
        return self.role("moved")

    @property
    def reference(self) -> str | None:
        return self.role("reference")

    @property
    def side(self) -> str | None:
        return self.role("side")

    @property
    def pushed(self) -> str | None:
        return self.role("pushed")

    @property
    def secured(self) -> str | None:
        return self.role("secured")

    @property
    def hand(self) -> str | None:
        return self.role("hand")

    @property
    def second_hand(self) -> str | None:
        return self.role("second_hand")


def bound_or_none(action: GroundAction) -> BoundAction | None:
    binding = ACTION_BINDINGS.get(action.name)
    if binding is None or len(action.args) != len(binding.parameters):
        return None
    return BoundAction(action, binding)


def bind(action: GroundAction) -> BoundAction:
    """`action` with its binding; an `InputError` for an action no entry binds."""
    bound = bound_or_none(action)
    if bound is None:
        raise InputError(f"{action}: the executive realizes {', '.join(ACTION_BINDINGS)}; "
                         f"{action.name} with {len(action.args)} arguments is not bound to a "
                         "refinement and skill (planner/action_bindings.py)")
    return bound


def names_of(refinements: Iterable[Refinement] = tuple(Refinement), *, skill: Skill | None = None,
             secured: bool | None = None, strokes: bool | None = None) -> tuple[str, ...]:
    """The names of the bound actions with one of `refinements` (and the skill, a secured
    object or not, strokes or not, when given)."""
    chosen = set(refinements)
    return tuple(b.action for b in ACTION_BINDINGS.values()
                 if b.refinement in chosen and (skill is None or b.skill is skill)
                 and (secured is None or (b.secured is not None) == secured)
                 and (strokes is None or b.strokes == strokes))
