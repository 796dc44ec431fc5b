"""Refinement of the robot-actions lifts (thesis §5.1.2): which object, what it leaves.

    choice = refine_lift(2, GroundAction("lift-secured", ("chips_can", "sugar_box",
                                                          "right_hand", "left_hand")), scene)
    choice.predicted      # the scene without the chips can, which the hand holds

A lift has no continuous parameter the effect model could score: the grasp (top or side,
which arm, which yaw) is chosen by the robot's grasp planner (`robot.skills.grasp`, or
`robot.skills.bimanual` with a securing hand) over its candidates by reachability and
clearance, in the world the robot perceives, when the action is executed. Refinement
predicts the scene the rest of the plan starts from: the lifted object is off the table
(held), everything else stays; objects that could fall are the symbolic planner's concern
(the support preconditions, and the secured variant when top-down support is likely).
"""

from dataclasses import dataclass, field

from perception.scene import Scene
from planner.symbolic import GroundAction

__all__ = ["LIFT_ACTIONS", "SECURED_ACTIONS", "LiftChoice", "refine_lift"]

LIFT_ACTIONS = ("lift", "lift-secured")
SECURED_ACTIONS = ("push-secured", "lift-secured")
"""Actions whose second argument the second hand secures (Algorithm 5)."""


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

    def describe(self) -> str:
        secured = f" while the second hand secures {self.secured}" if self.secured else ""
        return (f"action {self.index + 1} {self.action}: lift {self.lifted}{secured}; the "
                "grasp is chosen by the robot's grasp planner when it is executed")

    def to_json(self) -> dict:
        return {"action": str(self.action), "index": self.index, "lifted": self.lifted,
                "secured": self.secured}


def refine_lift(index: int, action: GroundAction, start: Scene) -> LiftChoice:
    """The lift `action` (plan position `index`) from `start`."""
    names = {obj.name.lower(): obj.name for obj in start.objects}
    lifted = names.get(action.args[0], action.args[0])
    secured = names.get(action.args[1], action.args[1]) if action.name == "lift-secured" \
        else None
    predicted = Scene(start.table, tuple(o for o in start.objects if o.name != lifted))
    return LiftChoice(index, action, lifted, secured, start, predicted)
