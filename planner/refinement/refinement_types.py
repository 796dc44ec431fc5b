"""The data of plan refinement (`planner.refinement.plan_refinement`): settings, context,
outcomes."""

import time
from collections import Counter
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from perception.errors import InputError
from perception.scene import Scene
from planner.abstraction.grounding import DEFAULT_GROUNDING, OBSTRUCTS, GroundingConfig
from planner.pddl.domain import Domain
from planner.pddl.symbolic import DEFAULT_ENGINE, GroundAction, PlanResult
from planner.refinement.effect_models import EffectModel
from planner.refinement.forbid import ForbiddenAction
from planner.refinement.lift_refinement import LiftChoice
from planner.refinement.push_sampling import SAMPLING, PushCandidate, SamplingConfig

if TYPE_CHECKING:
    from planner.refinement.obstruction import Obstruction
    from robot.gaze import FollowingGaze
    from robot.reach_map import ReachMap

__all__ = ["ActionAttempt", "CandidateEvaluation", "PlanRefinement", "PlanningEpisode",
           "RefinedAction", "RefinementConfig", "RefinementContext", "RefinementStatus",
           "Rejection", "StrokeSearch", "StrokeSequence", "TaskRefinement", "TimeLimitReached"]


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
class RefinementConfig:
    samples_per_action: int = 256
    max_backtracks: int = 3
    max_replans: int = 3
    max_other_motion_m: float = 0.03
    max_other_rotation_rad: float = 0.35
    max_reference_motion_m: float = 0.10
    effect_margin_m: float = 0.01
    rotation_weight_m_per_rad: float = 0.05
    travel_weight: float = 0.02
    robustness_weight: float = 0.5
    """Cost taken off per metre the pushed object ends inside the target region (or clear
    of the region it should leave), up to `robustness_cap_m`: execution is not exact."""
    robustness_cap_m: float = 0.05
    corridor_weight: float = 0.2
    """Cost added when the pushed object ends in the corridor the next push-to-side sweeps
    (the next target's footprint moved straight to its region): a lookahead that keeps the
    rest of the plan's pushes free, which the symbolic check cannot see."""
    check_top_k: int = 8
    """With a checking model (`RefinementContext.checker`, MuJoCo behind the learned
    model): the valid candidates are simulated this many at a time, cheapest first, and
    only those that stay valid count; when none does (or the model found none valid), all
    candidates are judged by the checker. 0: the effect model's verdict alone (Algorithm 6)."""
    check_rounds: int = 4
    check_enough: int = 2
    """Checking stops once this many candidates stayed valid (or after `check_rounds`);
    likewise, only the cheapest valid candidates are judged in the drawn scenes, until this
    many topple nothing there (the robot dry-runs each push it tries in them anyway)."""
    reach: "ReachMap | None" = None
    """Where the executing robot's hands reach (`robot.reach_map`): a candidate no arm can
    follow is rejected before its effects are predicted; None: anywhere (the floating
    hand of `--executor hand`)."""
    view: "FollowingGaze | None" = None
    """Where the robot's camera looks (`robot.gaze.FollowingGaze`): a candidate after which
    the next look (the head turned to follow the objects, where the neck can) would see
    less than `view_share` of an object's footprint, at its bottom or at its top, inside
    the central `view_margin` of its image, where the look at the start saw at least that
    much, is rejected; None: no such check."""
    view_margin: float = 0.95
    view_share: float = 0.95
    """Measured on the robot's own perception (docs/DESIGN.md §6), moving one box toward
    the near edge: fitted within 0.4 cm, its base on the table, while 0.96 of the footprint
    at its bottom (and all at its top) was seen; with 0.82 and 0.77 seen at the bottom the
    fit lost the box's lower part (its bottom 8-9 cm above the table)."""
    diversity_m: float = 0.03
    second_round: bool = True
    """When no candidate is valid, sample as many again around the best near misses."""
    second_round_seeds: int = 8
    max_strokes: int = 2
    """push-to-side and make-side-free: when no single straight push is valid, refinement
    looks for this many straight strokes in a row (`planner.refinement.push_strokes`); 1: one push
    per action (Algorithm 6)."""
    stroke_seeds: int = 6
    """First strokes (and, for a third stroke, first pairs) that further strokes are
    sampled from; `samples_per_action` further strokes are shared among them."""
    max_tilt_rad: float = 0.35
    """An object tilted more than this (20°) has toppled."""
    pushed_min_m: float = 0.02
    """push / push-secured (robot-actions): `(pushed a)` needs a to move this far."""
    planner_timeout_s: float = 30.0
    engine: str = DEFAULT_ENGINE
    grounding: GroundingConfig = DEFAULT_GROUNDING
    sampling: SamplingConfig = SAMPLING

    def __post_init__(self) -> None:
        if self.samples_per_action < 1:
            raise InputError(f"samples per action: found {self.samples_per_action}, expected "
                             "an integer >= 1")
        for name in ("max_backtracks", "max_replans"):
            if getattr(self, name) < 0:
                raise InputError(f"{name}: found {getattr(self, name)}, expected >= 0")
        for name in ("max_strokes", "stroke_seeds", "check_enough"):
            if getattr(self, name) < 1:
                raise InputError(f"{name}: found {getattr(self, name)}, expected >= 1")


class TimeLimitReached(Exception):
    """The refinement's wall-clock deadline passed."""


@dataclass(frozen=True)
class RefinementContext:
    """What refinement needs besides the scene: the task, the effect model, the settings."""

    domain: Domain
    domain_path: Path
    goal_text: str
    """The goal formula, PDDL."""
    effects: EffectModel
    config: RefinementConfig = RefinementConfig()
    deadline_s: float | None = None
    """`time.monotonic()` after which refinement stops with TIME_LIMIT."""
    checker: EffectModel | None = None
    """Simulates the best candidates the effect model judged valid (`check_top_k`)."""
    drawn_from: Scene | None = field(default=None, repr=False)
    """The scene `drawn_scenes` were drawn around (the perceived one)."""
    drawn_scenes: tuple[Scene, ...] = field(default=(), repr=False)
    """Scenes drawn from the perception's uncertainty that rest on their own
    (`planner.refinement.drawn_scenes`): an action refined from `drawn_from` keeps only the
    candidates that topple nothing in any of them."""
    first_straight_refused: bool = False
    """The robot refused the plan's first action as a straight push (no arm could do the
    best candidates, or its dry runs broke them): that action is refined in strokes only,
    its straight candidates rejected (`Rejection.REFUSED`)."""
    first_max_strokes: int | None = None
    """The plan's first action takes at most this many strokes (the executive's limit per
    action, after strokes it already made; `planner.execution.stroke_following`); None: as
    `config.max_strokes`."""
    first_planned: "PushCandidate | None" = None
    """The stroke planned next for the plan's first action, moved with its object to
    where the camera saw it (`planner.execution.stroke_following`): judged with the
    freshly sampled candidates, so that the plan it belongs to stays open."""
    arm_regions: dict[tuple[str, ...], object] = field(default_factory=dict, repr=False)
    """Per `obstructs` fact the robot's arm showed, where the arm passed low enough to
    touch the obstacle (`Obstruction.arm_region`): its clear-path leaves that region too."""

    def region_to_clear(self, action: GroundAction):
        """The arm's region the clear-path `action` must also leave, or None (any other
        action: its arguments are no obstruction's)."""
        if not self.arm_regions or action.name != "clear-path":
            return None
        return self.arm_regions.get((OBSTRUCTS, *action.args))

    @classmethod
    def create(cls, domain_path: Path, goal: str, effects: EffectModel,
               config: RefinementConfig = RefinementConfig(),
               deadline_s: float | None = None,
               checker: EffectModel | None = None) -> "RefinementContext":
        return cls(Domain.from_file(domain_path), Path(domain_path), goal, effects, config,
                   deadline_s, checker)

    def check_time(self) -> None:
        if self.deadline_s is not None and time.monotonic() > self.deadline_s:
            raise TimeLimitReached

    def remaining_s(self) -> float:
        return np.inf if self.deadline_s is None else self.deadline_s - time.monotonic()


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


