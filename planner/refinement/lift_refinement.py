"""Refinement of the robot-actions lifts (thesis §5.1.2) and hand-overs: which object,
what it leaves.

    choice = refine_lift(2, GroundAction("lift-secured", ("chips_can", "sugar_box",
                                                          "right_hand", "left_hand")), scene)
    choice.predicted      # the scene without the chips can, which the hand holds

A lift has no continuous parameter the effect model could score: the grasp (top or side,
which arm, which yaw) is chosen by the robot's grasp planner (`robot.skills.grasp`, or
`robot.skills.bimanual` with a securing hand) over its candidates by reachability and
clearance, in the world the robot perceives, when the action is executed. Refinement
predicts the scene the rest of the plan starts from: the lifted object is off the table
(held), everything else stays; objects that could fall are the symbolic planner's concern
(the support preconditions, and the secured variant when top-down support is likely). A
hand-over gives a held object away; the scene stays as it is.
"""

from collections.abc import Collection, Mapping
from dataclasses import dataclass, field

from perception.scene import Scene
from planner.action_bindings import Refinement, bind, names_of
from planner.pddl.atoms import Atom
from planner.pddl.symbolic import GroundAction

__all__ = ["LIFT_ACTIONS", "SECURED_ACTIONS", "UNSAMPLED_ACTIONS", "LiftChoice",
           "refine_lift", "same_attempt"]

LIFT_ACTIONS = names_of([Refinement.LIFT])
UNSAMPLED_ACTIONS = names_of([Refinement.LIFT, Refinement.HAND_OVER])
"""Actions without a continuous parameter to sample: refined by `refine_lift`."""
SECURED_ACTIONS = names_of(secured=True)
"""Actions with an object the second hand secures (Algorithm 5)."""


@dataclass(frozen=True)
class LiftChoice:
    """A lift of `lifted` (securing `secured` when the action says so)."""

    index: int
    action: GroundAction
    lifted: str
    secured: str | None
    start: Scene = field(repr=False)
    predicted: Scene = field(repr=False)
    time_s: float = 0.0

    @property
    def handed_over(self) -> bool:
        return bind(self.action).refinement is Refinement.HAND_OVER

    def describe(self) -> str:
        if self.handed_over:
            return f"action {self.index + 1} {self.action}: hand {self.lifted} over"
        secured = f" while the second hand secures {self.secured}" if self.secured else ""
        return (f"action {self.index + 1} {self.action}: lift {self.lifted}{secured}; the "
                "grasp is chosen by the robot's grasp planner when it is executed")

    def to_json(self) -> dict:
        return {"action": str(self.action), "index": self.index, "lifted": self.lifted,
                "secured": self.secured}


def refine_lift(index: int, action: GroundAction, start: Scene) -> LiftChoice:
    """The lift or hand-over `action` (plan position `index`) from `start`."""
    names = {obj.name.lower(): obj.name for obj in start.objects}
    bound = bind(action)
    lifted = names.get(bound.moved, bound.moved)
    secured = names.get(bound.secured, bound.secured) if bound.secured is not None else None
    predicted = Scene(start.table, tuple(o for o in start.objects if o.name != lifted))
    return LiftChoice(index, action, lifted, secured, start, predicted)


def same_attempt(action: GroundAction, objects: Mapping[str, str],
                 facts: Collection[Atom]) -> tuple[GroundAction, ...]:
    """The ground actions the robot's failed attempt at `action` rules out where it failed
    (`objects` and `facts` of that state): a lift's grasp planner tries every free arm, and
    the supporter named does not change the grasp, so every lift of the object from a
    supporter with a free hand; a secured lift, with the hands either way round."""
    bound = bind(action)
    if bound.refinement is not Refinement.LIFT:
        return (action,)
    if bound.secured is None:
        supporters = sorted(atom[1] for atom in facts if atom[0] == "supp"
                            and atom[2] == bound.moved and objects.get(atom[1]) != "hand")
        hands = sorted(atom[1] for atom in facts if atom[0] == "hand-free")
        tried = [bound.with_roles(reference=b, hand=h) for b in supporters for h in hands]
        return tuple(dict.fromkeys([action, *tried]))
    return (action, bound.with_roles(hand=bound.second_hand, second_hand=bound.hand))
