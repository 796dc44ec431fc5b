"""The robot's dry run of a first stroke of several (planner.execution.action_execution):
it leads on where its prediction put the object, is refused where it strays, and does the
whole action when it went on into the region."""

import numpy as np
import pytest

from perception.scene import Scene
from planner.execution.action_execution import _dry_run_verdict
from planner.pddl.symbolic import GroundAction
from planner.refinement.push_sampling import sample_candidates
from planner.refinement.refinement_types import CandidateEvaluation, RefinedAction, Rejection
from tests.planner.test_refinement import TABLE, KinematicEffects, box, context

PUSH = GroundAction("push-to-side", ("red_box", "blue_box", "left"))


def scene(red_x: float, red_y: float) -> Scene:
    """The red box at (red_x, red_y) m, the blue box at (0.72, -0.15) m: the red box is in
    the blue box's left region for y below about 0.15 m."""
    return Scene(TABLE, (box("red_box", red_x, red_y, (0.08, 0.08, 0.06)),
                         box("blue_box", 0.72, -0.15, (0.08, 0.08, 0.06))))


class _DryRunBody:
    """A robot body whose dry run leaves the objects as `scene`."""

    def __init__(self, scene: Scene) -> None:
        self.scene = scene

    def dry_run(self, plan, imagined: Scene):
        return imagined, None, self.scene


@pytest.mark.parametrize(("dry_xy", "valid", "in_one"), [
    ((0.72, 0.29), True, False),   # 1 cm from the stroke's prediction: it leads on
    ((0.72, 0.05), True, True),    # 25 cm on, into the region: the whole action in one
    ((0.55, 0.36), False, False),  # 17 cm off to the side, not in the region: refused
])
def test_a_first_strokes_dry_run_leads_on_strays_or_does_the_whole_action(
        dry_xy, valid, in_one) -> None:
    start = scene(0.72, 0.40)
    candidate = sample_candidates(PUSH, start, {o.name: o.name for o in start.objects},
                                  np.random.default_rng(0), 1)[0]
    first = CandidateEvaluation(candidate, scene(0.72, 0.30), None, "leads on", 0.0, 0.0)
    last = CandidateEvaluation(candidate, scene(0.72, 0.05), None, "valid", 0.0, 0.0)
    refined = RefinedAction(0, PUSH, None, first, 0, strokes=(first, last))
    ctx = context(KinematicEffects(), "(on-side red_box blue_box left)")
    dry, whole = _dry_run_verdict(_DryRunBody(scene(*dry_xy)), None, first, start, refined,
                                  (), ctx, None)
    assert (dry.valid, whole) == (valid, in_one)
    if not valid:
        assert dry.rejection is Rejection.EFFECTS and "from where the stroke" in dry.detail
