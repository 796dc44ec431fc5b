"""What the executive does after one stroke of a push planned in several
(`planner.refinement.push_strokes`): go on with the same action, or replan.

After a stroke that was not the action's last the effects do not hold yet, by plan. The
action is neither done nor diverged when the stroke went as predicted: every other object
is within `max_other_motion_m` of where the stroke's prediction put it, and the pushed
object within `STROKE_TOLERANCE_M` (execution never lands exactly where a prediction
does; the next stroke is refined from what is seen, so only a stroke that went elsewhere
counts). Then the same action (and the rest of the plan) is refined again from the
perceived scene, without counting a replan: that may be one stroke now, or again several,
up to `MAX_STROKES_PER_ACTION` strokes for the action in all; the stroke planned next is
among the candidates, moved with its object (`next_stroke_context`). Otherwise the executive's
usual rules apply (it replans from what was seen).
"""

import dataclasses
from dataclasses import dataclass

import numpy as np

from perception.scene import Scene
from planner.refinement.refinement_context import RefinementContext
from planner.refinement.refinement_types import RefinedAction

__all__ = ["MAX_STROKES_PER_ACTION", "STROKE_TOLERANCE_M", "StrokeVerdict", "after_stroke",
           "horizontal_offsets_m", "next_stroke_context"]

MAX_STROKES_PER_ACTION = 3
"""Strokes the robot makes for one symbolic push at most, over every refinement of it."""
STROKE_TOLERANCE_M = 0.06
"""An intermediate stroke went as predicted when its object ends within this of the
prediction (the robot's pushes land a median 4.5 cm from the model's, PADDLE_HAND)."""


@dataclass(frozen=True)
class StrokeVerdict:
    """The executive's decision after a stroke that was not the action's last."""

    go_on: bool
    """Refine the same action again from what was seen (no replan)."""
    text: str


def after_stroke(refined: RefinedAction, success: bool, expected: Scene, perceived: Scene,
                 effects_hold: bool, stroke: int, planned: int,
                 context: RefinementContext) -> StrokeVerdict | None:
    """The verdict after stroke `stroke` (1-based, of `planned` so far) of `refined`, whose
    outcome should be `expected`; None when it was the action's last stroke or the
    action's effects already hold (the usual rules decide)."""
    if refined.stroke_count < 2 or effects_hold:
        return None
    where = f"stroke {stroke} of {planned}"
    if not success:
        return StrokeVerdict(False, f"{where} did not run as planned: replanning from what "
                             "was seen")
    moved = refined.chosen.candidate.moved
    off = horizontal_offsets_m(expected, perceived)
    if moved not in off:
        return StrokeVerdict(False, f"{where}: {moved} is not seen: replanning from what was "
                             "seen")
    others = {name: d for name, d in off.items() if name != moved}
    strays = [f"{name} {100 * d:.1f} cm" for name, d in others.items()
              if d > context.config.max_other_motion_m]
    if off[moved] > STROKE_TOLERANCE_M:
        strays.insert(0, f"{moved} {100 * off[moved]:.1f} cm")
    if strays:
        away = ", ".join(strays)
        return StrokeVerdict(False, f"{where} left the scene away from its prediction "
                             f"({away} from it): replanning from what was seen")
    if stroke >= MAX_STROKES_PER_ACTION:
        return StrokeVerdict(False, f"after {stroke} strokes, the most for one action, the "
                             "effects do not hold: replanning from what was seen")
    return StrokeVerdict(True, f"{where}: the effects do not hold yet, as planned, and the "
                         f"scene is where the stroke's prediction put it ({moved} "
                         f"{100 * off[moved]:.1f} cm from it): the action's next stroke is "
                         "refined from what was seen")


def next_stroke_context(context: RefinementContext, strokes_done: int,
                        refined: RefinedAction | None = None,
                        perceived: Scene | None = None) -> RefinementContext:
    """`context` for refining an action again after `strokes_done` of its strokes: its
    first action takes at most the strokes left to it, and with `refined` (the action as
    planned, its stroke just made) and `perceived`, its planned next stroke is among the
    candidates, moved as far as its object lies from the prediction."""
    planned = None
    if refined is not None and perceived is not None and len(refined.strokes) > 1:
        planned = refined.strokes[1].candidate
        moved = planned.moved
        offset = np.zeros(3)
        offset[:2] = (perceived.object(moved).pose.position_m[:2]
                      - refined.chosen.predicted.object(moved).pose.position_m[:2])
        push = dataclasses.replace(planned.push, end_m=planned.push.end_m + offset)
        planned = dataclasses.replace(planned, push=push)
    return dataclasses.replace(context,
                               first_max_strokes=MAX_STROKES_PER_ACTION - strokes_done,
                               first_planned=planned)


def horizontal_offsets_m(expected: Scene, perceived: Scene) -> dict[str, float]:
    """Each perceived object's horizontal distance from where `expected` has it."""
    out = {}
    for obj in perceived.objects:
        try:
            wanted = expected.object(obj.name)
        except KeyError:
            continue
        out[obj.name] = float(np.linalg.norm(obj.pose.position_m[:2]
                                             - wanted.pose.position_m[:2]))
    return out
