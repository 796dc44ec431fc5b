"""The data of plan refinement (`planner.refinement.plan_refinement`): verdicts, attempts,
outcomes (its settings and context: `planner.refinement.refinement_context`)."""

from collections import Counter
from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING

from perception.scene import Scene
from planner.pddl.symbolic import GroundAction, PlanResult
from planner.refinement.forbid import ForbiddenAction
from planner.refinement.lift_refinement import LiftChoice
from planner.refinement.push_sampling import PushCandidate

if TYPE_CHECKING:
    from planner.refinement.obstruction import Obstruction

__all__ = ["ActionAttempt", "CandidateEvaluation", "PlanRefinement", "PlanningEpisode",
           "RefinedAction", "RefinementStatus", "Rejection", "StrokeSearch", "StrokeSequence",
           "TaskRefinement"]


class RefinementStatus(Enum):
    """How planning and refinement ended (STYLE.md: outcomes as status enums)."""

    SOLVED = "solved"
    """Every action has a valid push (or the goal already holds: empty plan)."""
    REFINEMENT_FAILED = "refinement failed"
    """Action `failed_at` had no valid candidate, after backtracking and replanning."""
    PLANNING_FAILED = "planning failed"
    """The symbolic planner found no plan (unsolvable, timeout, error)."""
    UNSUPPORTED_ACTION = "unsupported action"
    """The plan holds an action no push realizes (lift, secure, ...)."""
    TIME_LIMIT = "time limit"
    """The wall-clock limit passed."""


class Rejection(Enum):
    """Why a candidate is not valid."""

    REACH = "reach"
    FELL = "fell"
    OUT_OF_VIEW = "out of view"
    """An object would end where the robot's camera does not see it whole
    (`RefinementConfig.view`): the robot could not check the push, nor find the object."""
    DISTURBS = "disturbs"
    EFFECTS = "effects"
    PLAN = "plan"
    REFUSED = "refused by the robot"
    """A straight push of an action the robot refused every straight push of it tried
    (`RefinementContext.first_straight_refused`): it is refined in strokes."""
    UNCHECKED = "unchecked"
    """Valid by the learned model but not simulated: the checked better ones sufficed."""


@dataclass(frozen=True)
class CandidateEvaluation:
    """A candidate, its predicted outcome and the verdict."""

    candidate: PushCandidate
    predicted: Scene = field(repr=False)
    rejection: Rejection | None
    """None when valid."""
    detail: str
    disturbance_m: float
    """Motion of the other objects, m (+ rotation_weight_m_per_rad per rad)."""
    cost: float
    blamed: tuple[str, ...] = ()
    """Objects that moved too much (DISTURBS) or fell (FELL)."""
    in_drawn_scene: bool = False
    """Valid from the start scene; rejected in a scene drawn from the perception's
    uncertainty (`RefinementContext.drawn_scenes`)."""
    tried_in_drawn_scenes: bool = False
    """Judged in the drawn scenes too (only the best valid ones are, `check_enough`)."""

    @property
    def valid(self) -> bool:
        return self.rejection is None

    def to_json(self) -> dict:
        entry = self.candidate.to_json() | {
            "valid": self.valid, "disturbance_m": round(self.disturbance_m, 4),
            "cost": round(self.cost, 4),
        }
        if self.rejection is not None:
            entry |= {"rejection": self.rejection.value, "detail": self.detail}
        return entry


@dataclass(frozen=True)
class StrokeSequence:
    """Straight strokes that together realise one push action (`planner.refinement.push_strokes`):
    each but the last leads on (it disturbs and topples nothing, the effect not reached
    yet); the last is judged as a single push would be, from the scene the earlier ones
    are predicted to leave, the other objects' motion counted from the action's start."""

    strokes: tuple[CandidateEvaluation, ...]
    cost: float
    """The last stroke's cost (with the motion since the action's start) plus
    `travel_weight` per metre of the earlier strokes."""

    @property
    def first(self) -> CandidateEvaluation:
        return self.strokes[0]

    @property
    def predicted(self) -> Scene:
        return self.strokes[-1].predicted

    def to_json(self) -> dict:
        return {"cost": round(self.cost, 4), "strokes": [e.to_json() for e in self.strokes]}


@dataclass(frozen=True)
class StrokeSearch:
    """What the search for several strokes did (the evidence for a multi-stroke push)."""

    first_strokes: int
    """Candidate first strokes judged: the single pushes that only missed the effect and
    the detours sampled in every direction."""
    seeds: int
    """First strokes (or first pairs) further strokes were sampled from."""
    continuations: int
    """Further strokes predicted and judged."""
    checked: int
    """Strokes simulated by the context's checker."""
    time_s: float

    def to_json(self) -> dict:
        return {"first_strokes": self.first_strokes, "seeds": self.seeds,
                "continuations": self.continuations, "checked": self.checked,
                "time_s": round(self.time_s, 3)}


@dataclass(frozen=True)
class ActionAttempt:
    """One round of sampling and batched prediction for plan action `index`."""

    index: int
    action: GroundAction
    moved: str
    start: Scene = field(repr=False)
    evaluations: tuple[CandidateEvaluation, ...] = field(repr=False)
    ranked: tuple[int, ...]
    """Indices into `evaluations` of the valid candidates, cheapest first."""
    predict_time_s: float
    time_s: float
    checked: int = 0
    """Candidates simulated by the context's checker (their verdicts replace the model's)."""
    sequences: tuple[StrokeSequence, ...] = field(default=(), repr=False)
    """When no single push is valid: the valid stroke sequences, cheapest first."""
    stroke_search: StrokeSearch | None = None
    """How the sequences were searched for (None: no search, a single push was valid)."""

    @property
    def valid_count(self) -> int:
        """Valid single pushes."""
        return len(self.ranked)

    @property
    def realised(self) -> bool:
        """Whether a single push or a stroke sequence is valid."""
        return bool(self.ranked or self.sequences)

    def rejection_counts(self) -> dict[str, int]:
        counts = Counter(e.rejection.value for e in self.evaluations if e.rejection is not None)
        return dict(sorted(counts.items()))

    def blamed_counts(self) -> dict[str, int]:
        return dict(Counter(name for e in self.evaluations if not e.valid for name in e.blamed))

    def summary(self) -> str:
        rejected = ", ".join(f"{count} {reason}" for reason, count in
                             self.rejection_counts().items()) or "none rejected"
        checked = f"; {self.checked} checked in simulation" if self.checked else ""
        drawn = sum(e.in_drawn_scene for e in self.evaluations)
        if drawn:
            tried = sum(e.tried_in_drawn_scenes for e in self.evaluations)
            checked += (f"; {drawn} of them valid in the perceived scene but not in one drawn "
                        f"from the perception's uncertainty ({tried} tried there, the "
                        "cheapest valid ones first)")
        text = (f"{self.valid_count} of {len(self.evaluations)} candidates valid "
                f"(rejected: {rejected}{checked})")
        if self.stroke_search is not None:
            search = self.stroke_search
            text += (f"; of several strokes, {len(self.sequences)} sequences valid "
                     f"({search.continuations} further strokes from {search.seeds} of "
                     f"{search.first_strokes} first strokes)")
        return text


@dataclass(frozen=True)
class RefinedAction:
    """A plan action with its chosen push, or its lift."""

    index: int
    action: GroundAction
    attempt: ActionAttempt | None
    """None for a lift."""
    chosen: CandidateEvaluation | None
    rank: int
    """Position of the chosen candidate among the valid ones (0: the best); with several
    strokes, of the chosen sequence among `attempt.sequences`."""
    lift: LiftChoice | None = None
    strokes: tuple[CandidateEvaluation, ...] = ()
    """A push realised by several straight strokes: all of them, `chosen` the first (what
    is executed now); () for a single push."""

    @property
    def start(self) -> Scene:
        return self.lift.start if self.lift is not None else self.attempt.start

    @property
    def predicted(self) -> Scene:
        """Where the action leaves the objects (after its last stroke)."""
        if self.lift is not None:
            return self.lift.predicted
        return self.strokes[-1].predicted if self.strokes else self.chosen.predicted

    @property
    def stroke_count(self) -> int:
        return max(1, len(self.strokes))

    def unchecked(self) -> list[CandidateEvaluation]:
        """A single push's candidates the effect model found valid and the checker left
        unsimulated (`RefinementConfig.check_enough` of the best stayed valid), cheapest
        first; none for several strokes."""
        if self.strokes or self.attempt is None:
            return []
        return sorted((e for e in self.attempt.evaluations
                       if e.rejection is Rejection.UNCHECKED), key=lambda e: e.cost)

    def next_best(self) -> list[CandidateEvaluation]:
        """The chosen push and the valid ones ranked after it (for several strokes: the
        first strokes of the sequences ranked after it, each once)."""
        attempt = self.attempt
        if not self.strokes:
            ranked = [attempt.evaluations[i] for i in attempt.ranked]
            return ranked[ranked.index(self.chosen):]
        firsts: list[CandidateEvaluation] = []
        for sequence in attempt.sequences[self.rank:]:
            if all(sequence.first is not seen for seen in firsts):
                firsts.append(sequence.first)
        return firsts


@dataclass(frozen=True)
class PlanRefinement:
    """Outcome of refining one symbolic plan."""

    status: RefinementStatus
    plan: tuple[GroundAction, ...]
    actions: tuple[RefinedAction, ...]
    """The refined actions (all of them when SOLVED, the prefix before `failed_at` else)."""
    failed_at: int | None
    """Index of the action without a valid candidate."""
    failing_attempt: ActionAttempt | None
    reason: str
    backtracks: int
    events: tuple[str, ...]
    """What happened, in plain language, in order."""
    time_s: float


@dataclass(frozen=True)
class PlanningEpisode:
    """One call of the symbolic planner and the refinement of its plan."""

    plan_result: PlanResult
    plan: tuple[GroundAction, ...]
    bans: tuple[ForbiddenAction, ...]
    refinement: PlanRefinement | None


@dataclass(frozen=True)
class TaskRefinement:
    """Outcome of planning and refining, with the replans it took."""

    status: RefinementStatus
    plan: tuple[GroundAction, ...]
    refinement: PlanRefinement | None
    episodes: tuple[PlanningEpisode, ...]
    bans: tuple[ForbiddenAction, ...]
    reason: str
    failed_at: int | None
    time_s: float
    obstructions: tuple["Obstruction", ...] = ()
    """What failed pushes showed in the way (`planner.refinement.obstruction`), in the order
    learned: each replan after one planned with its fact instead of forbidding the push."""

    @property
    def replans(self) -> int:
        return max(0, len(self.episodes) - 1)

    @property
    def solved(self) -> bool:
        return self.status is RefinementStatus.SOLVED


