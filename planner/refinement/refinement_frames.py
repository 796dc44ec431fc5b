"""What backtracking keeps of each refined action
(`planner.refinement.plan_refinement.refine_plan`): the valid options of a push action and which one
is chosen, or a refined lift."""

from dataclasses import dataclass, field

import numpy as np

from perception.scene import Scene
from planner.refinement.lift_refinement import LiftChoice
from planner.refinement.refinement_types import ActionAttempt, CandidateEvaluation, RefinedAction

__all__ = ["ActionFrame", "LiftFrame", "describe_choice", "push_text"]


@dataclass
class ActionFrame:
    """Backtracking state of one refined action: its options are the valid single pushes,
    or, when there is none, the valid stroke sequences (`planner.refinement.push_strokes`)."""

    attempt: ActionAttempt
    rank: int = -1
    tried: list[np.ndarray] = field(default_factory=list)

    def _option(self, rank: int) -> tuple[CandidateEvaluation, tuple[CandidateEvaluation, ...]]:
        """The first (or only) push of option `rank`, and all its strokes when several."""
        if self.attempt.ranked:
            return self.attempt.evaluations[self.attempt.ranked[rank]], ()
        sequence = self.attempt.sequences[rank]
        return sequence.first, sequence.strokes

    @property
    def options(self) -> int:
        return len(self.attempt.ranked) or len(self.attempt.sequences)

    @property
    def chosen(self) -> CandidateEvaluation:
        return self._option(self.rank)[0]

    @property
    def strokes(self) -> tuple[CandidateEvaluation, ...]:
        return self._option(self.rank)[1]

    def advance(self, diversity_m: float) -> bool:
        """Moves to the next valid option that puts the pushed object somewhere new."""
        for rank in range(self.rank + 1, self.options):
            first, strokes = self._option(rank)
            end = strokes[-1] if strokes else first
            where = end.predicted.object(self.attempt.moved).pose.position_m[:2]
            if all(np.linalg.norm(where - seen) >= diversity_m for seen in self.tried):
                self.rank = rank
                self.tried.append(where)
                return True
        return False

    @property
    def predicted(self) -> Scene:
        return self.strokes[-1].predicted if self.strokes else self.chosen.predicted

    def refined(self) -> RefinedAction:
        return RefinedAction(self.attempt.index, self.attempt.action, self.attempt,
                             self.chosen, self.rank, strokes=self.strokes)


@dataclass
class LiftFrame:
    """A refined lift: nothing to backtrack to."""

    lift: LiftChoice

    @property
    def predicted(self) -> Scene:
        return self.lift.predicted

    def advance(self, _diversity_m: float) -> bool:
        return False

    def refined(self) -> RefinedAction:
        return RefinedAction(self.lift.index, self.lift.action, None, None, 0, self.lift)


def describe_choice(frame: ActionFrame) -> str:
    chosen, attempt = frame.chosen, frame.attempt
    which = "best" if frame.rank == 0 else f"valid candidate ranked {frame.rank + 1}"
    if frame.strokes:
        strokes = "; ".join(f"stroke {k + 1}: {push_text(e)}"
                            for k, e in enumerate(frame.strokes))
        return (f"action {attempt.index + 1} {attempt.action}: {attempt.summary()}; no single "
                f"straight push is valid, so chose the {which} sequence of "
                f"{len(frame.strokes)} strokes ({strokes}; others moved "
                f"{100 * frame.strokes[-1].disturbance_m:.1f} cm in all)")
    return (f"action {attempt.index + 1} {attempt.action}: {attempt.summary()}; chose the "
            f"{which}: {push_text(chosen)} (others moved {100 * chosen.disturbance_m:.1f} cm)")


def push_text(evaluation: CandidateEvaluation) -> str:
    c = evaluation.candidate
    return f"push {c.moved} {100 * c.travel_m:.0f} cm towards {np.degrees(c.yaw_rad):.0f}°"
