"""Refinement of a symbolic plan into pushes (thesis Algorithm 6, improved).

    context = RefinementContext.create(domain_path, goal, SimulatedEffects(), config)
    result = plan_and_refine(context, scene, rng, support)
    result.status                    # RefinementStatus.SOLVED
    result.refinement.actions[0].chosen.candidate.push    # PushAction(d, e)

For each action of the plan, `samples_per_action` push candidates are sampled
(`planner.push_sampling`) and their effects predicted in one batch by an `EffectModel`
(`planner.effect_models`). A candidate is valid when, in its predicted scene,

1. no object fell over or off the table (that was not down before),
2. no object the action does not name moved more than `max_other_motion_m` or turned
   more than `max_other_rotation_rad` (the reference object, e.g. obj of push-to-side,
   may move up to `max_reference_motion_m`: its relation to the pushed one is what
   counts, and the rest of the plan is checked below),
3. the action's add effects hold (with the safety margin `effect_margin_m`; delete
   effects are not required: a large box pushed to one side may still reach into the
   corner of a neighbouring region, which matters only if the rest of the plan says so),
4. the rest of the plan stays executable from the grounded predicted state and reaches
   the goal (symbolic progression, `planner.strips.progress`).

The valid candidate of least cost is chosen: the motion of the other objects (the
thesis's "least pose change of not involved objects", m + `rotation_weight_m_per_rad`
per rad) plus `travel_weight` per metre pushed, minus `robustness_weight` times how deep
the object ends in its target region (or how far clear of the region it leaves), since
execution never lands exactly where the prediction does, plus `corridor_weight` when
the pushed object ends in the path the next push-to-side will sweep (a lookahead for
geometry the symbolic state does not show). Candidates whose hand would
leave the robot's reach (`reach_x_m`) are rejected first. The chosen candidate's
predicted scene is the next action's start (Algorithm 6's O_next).

Improvements over Algorithm 6 (which keeps the last valid sample and goes on with an
empty parameter when none is valid):

- **A second round.** When no candidate of the first batch is valid, as many again are
  sampled around the best near misses (those that only missed the effect), each aimed
  past where its predicted push fell short (`push_sampling.resample_around`).
- **Backtracking.** When action k has no valid candidate and the failures involve the
  object action k-1 moved (it is hit or in the way), action k-1 takes its next-best
  candidate that leaves that object at least `diversity_m` from where the tried ones
  did, and action k is refined again; at most `max_backtracks` times per plan.
- **Replanning.** When that fails, the failing grounded action is forbidden in the
  situation it failed in (`planner.forbid`) and the symbolic planner is asked again from
  the predicted scene before it, keeping the actions refined so far (from the start
  when no plan continues them), up to `max_replans` times.
"""

import dataclasses
import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path

import numpy as np
import shapely
import shapely.affinity

from perception.errors import InputError
from perception.scene import Scene
from planner.effect_models import EffectModel
from planner.forbid import ForbiddenAction, action_context
from planner.grounded_problem import GroundedProblem
from planner.grounding import (
    DEFAULT_GROUNDING,
    NOTHING_HIDDEN,
    GroundingConfig,
    HiddenState,
    check_effects,
    ground_scene,
    side_region,
)
from planner.lift_refinement import LIFT_ACTIONS, LiftChoice, refine_lift
from planner.push_sampling import (
    FREE_PUSH_ACTIONS,
    SAMPLING,
    PushCandidate,
    SamplingConfig,
    UnsupportedAction,
    extent_behind_m,
    moved_object,
    resample_around,
    sample_candidates,
)
from planner.sexpr import SExpr, parse_sexpr
from planner.strips import Domain, evaluate, format_atom, progress
from planner.symbolic import DEFAULT_ENGINE, GroundAction, PlanResult, PlanStatus, solve
from robot.skills.push import PUSH

__all__ = [
    "ActionAttempt", "CandidateEvaluation", "PlanRefinement", "PlanningEpisode",
    "RefinedAction", "RefinementConfig", "RefinementContext", "RefinementStatus",
    "Rejection", "TaskRefinement", "evaluate_action", "goal_holds", "judge_candidate",
    "plan_and_refine", "refine_plan",
]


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
    DISTURBS = "disturbs"
    EFFECTS = "effects"
    PLAN = "plan"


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
    reach_x_m: tuple[float, float] | None = None
    """Where the hand may be along x (the robot's reach), at the push's start and end; None:
    anywhere."""
    diversity_m: float = 0.03
    second_round: bool = True
    """When no candidate is valid, sample as many again around the best near misses."""
    second_round_seeds: int = 8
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


class _TimeLimit(Exception):
    pass


@dataclass(frozen=True)
class RefinementContext:
    """What refinement needs besides the scene: the task, the effect model, the settings."""

    domain: Domain
    domain_path: Path
    goal_text: str
    goal: SExpr
    effects: EffectModel
    config: RefinementConfig = RefinementConfig()
    deadline_s: float | None = None
    """`time.monotonic()` after which refinement stops with TIME_LIMIT."""

    @classmethod
    def create(cls, domain_path: Path, goal: str, effects: EffectModel,
               config: RefinementConfig = RefinementConfig(),
               deadline_s: float | None = None) -> "RefinementContext":
        return cls(Domain.from_file(domain_path), Path(domain_path), goal,
                   parse_sexpr(goal), effects, config, deadline_s)

    def check_time(self) -> None:
        if self.deadline_s is not None and time.monotonic() > self.deadline_s:
            raise _TimeLimit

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

    @property
    def valid_count(self) -> int:
        return len(self.ranked)

    def rejection_counts(self) -> dict[str, int]:
        counts = Counter(e.rejection.value for e in self.evaluations if e.rejection is not None)
        return dict(sorted(counts.items()))

    def blamed_counts(self) -> dict[str, int]:
        return dict(Counter(name for e in self.evaluations if not e.valid for name in e.blamed))

    def summary(self) -> str:
        rejected = ", ".join(f"{count} {reason}" for reason, count in
                             self.rejection_counts().items()) or "none rejected"
        return (f"{self.valid_count} of {len(self.evaluations)} candidates valid "
                f"(rejected: {rejected})")


@dataclass(frozen=True)
class RefinedAction:
    """A plan action with its chosen push, or its lift."""

    index: int
    action: GroundAction
    attempt: ActionAttempt | None
    """None for a lift."""
    chosen: CandidateEvaluation | None
    rank: int
    """Position of the chosen candidate among the valid ones (0: the best)."""
    lift: LiftChoice | None = None

    @property
    def start(self) -> Scene:
        return self.lift.start if self.lift is not None else self.attempt.start

    @property
    def predicted(self) -> Scene:
        return self.lift.predicted if self.lift is not None else self.chosen.predicted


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

    @property
    def replans(self) -> int:
        return max(0, len(self.episodes) - 1)

    @property
    def solved(self) -> bool:
        return self.status is RefinementStatus.SOLVED


def _tilt_rad(rotation: np.ndarray) -> float:
    return float(np.arccos(np.clip(abs(rotation[2, 2]), 0.0, 1.0)))


def _yaw_change_rad(before, after) -> float:
    relative = before.rotation.T @ after.rotation
    return float(np.arccos(np.clip((np.trace(relative) - 1.0) / 2.0, -1.0, 1.0)))


def _effect_margin_m(action: GroundAction, candidate: PushCandidate, predicted: Scene,
                     config: RefinementConfig) -> float:
    """How deep the pushed object ends inside region(obj, s) (push-to-side: its centre) or
    how far clear of it (make-side-free: its footprint), capped; 0 when not."""
    if action.name in FREE_PUSH_ACTIONS:
        return 0.0
    names = {obj.name.lower(): obj.name for obj in predicted.objects}
    try:
        reference = predicted.object(names.get(action.args[1], action.args[1]))
        moved = predicted.object(candidate.moved)
    except KeyError:
        return 0.0
    region = side_region(reference, action.args[2], config.grounding)
    footprint = moved.footprint()
    if action.name == "push-to-side":
        centre = footprint.centroid
        margin = region.exterior.distance(centre) if region.covers(centre) else 0.0
    else:
        margin = footprint.distance(region)
    return float(min(margin, config.robustness_cap_m))


def _in_next_corridor(candidate: PushCandidate, predicted: Scene,
                      rest: Sequence[GroundAction], config: RefinementConfig) -> bool:
    """Whether the pushed object ends where the next push-to-side would sweep its target,
    or, when it is that target, where the robot's hand could not start the straight push
    into the next region."""
    if not rest or rest[0].name != "push-to-side":
        return False
    names = {obj.name.lower(): obj.name for obj in predicted.objects}
    target_name, reference_name = (names.get(a, a) for a in rest[0].args[:2])
    if candidate.moved == reference_name:
        return False
    try:
        target, reference = predicted.object(target_name), predicted.object(reference_name)
    except KeyError:
        return False
    goal = side_region(reference, rest[0].args[2], config.grounding).centroid
    if candidate.moved == target_name:
        # the same object next: could the hand start the straight push to the region?
        if config.reach_x_m is None:
            return False
        centre = target.pose.position_m[:2]
        offset = np.array([goal.x, goal.y]) - centre
        if np.linalg.norm(offset) < 1e-6:
            return False
        d = offset / np.linalg.norm(offset)
        begin_x = centre[0] - d[0] * (extent_behind_m(target, d) + PUSH.approach_offset_m)
        low, high = config.reach_x_m
        return not low <= begin_x <= high
    footprint = target.footprint()
    there = shapely.affinity.translate(footprint, goal.x - footprint.centroid.x,
                                       goal.y - footprint.centroid.y)
    corridor = shapely.convex_hull(shapely.union(footprint, there))
    return bool(corridor.intersects(predicted.object(candidate.moved).footprint()))


def judge_candidate(
    candidate: PushCandidate, predicted: Scene, start: Scene, action: GroundAction,
    rest: Sequence[GroundAction], context: RefinementContext, support=None,
    hidden: HiddenState = NOTHING_HIDDEN,
) -> CandidateEvaluation:
    """The verdict on one candidate whose outcome, from `start`, is `predicted` (checks 1-4
    of the module docstring, reach first), with its cost. `hidden`: what the camera cannot
    show before the action (pushed, lifted, busy hands)."""
    config = context.config
    scene_names = {obj.name.lower(): obj.name for obj in start.objects}
    top = predicted.table.top_polygon()
    disturbance, blamed_motion = 0.0, []
    named = {scene_names.get(arg, arg) for arg in action.args}
    # push-secured: the second hand holds its second argument, whatever the push does to it
    secured = scene_names.get(action.args[1]) if action.name == "push-secured" else None
    if action.name in FREE_PUSH_ACTIONS:
        named = {candidate.moved}
    for before, after in zip(start.objects, predicted.objects, strict=True):
        if before.name in (candidate.moved, secured):
            continue
        moved_m = float(np.linalg.norm(after.pose.position_m[:2] - before.pose.position_m[:2]))
        turned = _yaw_change_rad(before.pose, after.pose)
        disturbance += moved_m + config.rotation_weight_m_per_rad * turned
        if before.name in named:
            too_much = moved_m > config.max_reference_motion_m
        else:
            too_much = moved_m > config.max_other_motion_m or \
                turned > config.max_other_rotation_rad
        if too_much:
            blamed_motion.append((before.name, moved_m, turned))
    cost = disturbance + config.travel_weight * candidate.travel_m \
        - config.robustness_weight * _effect_margin_m(action, candidate, predicted, config) \
        + config.corridor_weight * _in_next_corridor(candidate, predicted, rest, config)

    def verdict(rejection, detail, blamed=()):
        return CandidateEvaluation(candidate, predicted, rejection, detail, disturbance, cost,
                                   tuple(blamed))

    if config.reach_x_m is not None:
        low, high = config.reach_x_m
        end = np.asarray(candidate.push.end_m)
        back_m = candidate.travel_m + PUSH.approach_offset_m
        begin = end - np.asarray(candidate.push.direction) * back_m
        if not (low <= end[0] <= high and low <= begin[0] <= high):
            return verdict(Rejection.REACH, f"the hand would be at x = {begin[0]:.2f} .. "
                           f"{end[0]:.2f} m, outside the robot's reach {low:g} .. {high:g} m")

    def down(obj) -> bool:
        return (_tilt_rad(obj.pose.rotation) > config.max_tilt_rad
                or obj.bottom_z_m < predicted.table.top_z_m - 0.02
                or not top.covers(shapely.Point(*obj.pose.position_m[:2])))

    already = {obj.name for obj in start.objects if down(obj)}  # not the push's doing
    already.add(secured)
    fallen = [obj.name for obj in predicted.objects if obj.name not in already and down(obj)]
    if fallen:
        return verdict(Rejection.FELL, f"{', '.join(fallen)} toppled or left the table", fallen)
    if blamed_motion:
        detail = "; ".join(f"{name} moved {100 * m:.1f} cm, turned {np.degrees(t):.0f}°"
                           for name, m, t in blamed_motion)
        return verdict(Rejection.DISTURBS, detail, [name for name, _, _ in blamed_motion])
    if action.name in FREE_PUSH_ACTIONS:
        moved_m = float(np.linalg.norm(predicted.object(candidate.moved).pose.position_m[:2]
                                       - start.object(candidate.moved).pose.position_m[:2]))
        if moved_m < config.pushed_min_m:
            return verdict(Rejection.EFFECTS, f"(pushed {action.args[0]}) not achieved: it "
                           f"moved {100 * moved_m:.1f} cm")
    strict = config.grounding.with_margin(config.effect_margin_m)
    check = check_effects(action, context.domain, predicted, None, strict)
    if not check.adds_hold:
        missing = ", ".join(format_atom(a) for a in check.missing_adds)
        return verdict(Rejection.EFFECTS, f"{missing} not achieved")
    state = ground_scene(predicted, context.domain, support, config.grounding,
                         hidden=hidden.after(context.domain, action, config.grounding))
    outcome = progress(context.domain, state.facts, rest, context.goal)
    if not outcome.valid:
        where = ("the goal" if outcome.failed_at is None
                 else f"{rest[outcome.failed_at]} (next action +{outcome.failed_at + 1})")
        return verdict(Rejection.PLAN, f"{where} would not hold: {', '.join(outcome.unmet)}")
    return verdict(None, "valid")


def evaluate_action(
    index: int, plan: Sequence[GroundAction], start: Scene, context: RefinementContext,
    rng: np.random.Generator, support=None, first_index: int = 0,
    hidden: HiddenState = NOTHING_HIDDEN,
) -> ActionAttempt:
    """Samples, predicts in one batch and judges the candidates of `plan[index]` (whose
    position in the whole plan is `first_index + index`)."""
    context.check_time()
    t0 = time.perf_counter()
    action = plan[index]
    rest = tuple(plan[index + 1:])
    scene_names = {obj.name.lower(): obj.name for obj in start.objects}
    n = context.config.samples_per_action
    candidates = sample_candidates(action, start, scene_names, rng, n,
                                   context.config.grounding, context.config.sampling)
    evaluations, predict_s = _predict_and_judge(candidates, start, action, rest, context,
                                                support, hidden)
    if context.config.second_round and not any(e.valid for e in evaluations):
        # near misses: the action's effect was not reached, nothing else went wrong
        misses = sorted((e for e in evaluations if e.rejection is Rejection.EFFECTS),
                        key=lambda e: _miss_m(e))[:context.config.second_round_seeds]
        seeds = [(e.candidate, e.predicted.object(e.candidate.moved).pose.position_m[:2])
                 for e in misses]
        more = resample_around(action, start, scene_names, rng, n, seeds, len(candidates),
                               context.config.sampling)
        if more:
            context.check_time()
            extra, extra_s = _predict_and_judge(more, start, action, rest, context, support,
                                                hidden)
            evaluations, predict_s = evaluations + extra, predict_s + extra_s
    ranked = tuple(sorted((i for i, e in enumerate(evaluations) if e.valid),
                          key=lambda i: (evaluations[i].cost, i)))
    return ActionAttempt(first_index + index, action, candidates[0].moved, start, evaluations,
                         ranked, predict_s, time.perf_counter() - t0)


def _miss_m(evaluation: CandidateEvaluation) -> float:
    """How far the pushed object ended from where the candidate aimed it."""
    where = evaluation.predicted.object(evaluation.candidate.moved).pose.position_m[:2]
    return float(np.linalg.norm(where - np.asarray(evaluation.candidate.goal_xy_m)))


def _predict_and_judge(
    candidates: list[PushCandidate], start: Scene, action: GroundAction,
    rest: tuple[GroundAction, ...], context: RefinementContext, support,
    hidden: HiddenState = NOTHING_HIDDEN,
) -> tuple[tuple[CandidateEvaluation, ...], float]:
    """Predicts the candidates' effects in one batch and judges each; also the prediction
    time [s]."""
    t0 = time.perf_counter()
    pushes = [c.push for c in candidates]
    if action.name == "push-secured":  # the second hand holds the secured object in place
        names = {obj.name.lower(): obj.name for obj in start.objects}
        predicted = context.effects.predict(start, pushes, held=(names[action.args[1]],))
    else:
        predicted = context.effects.predict(start, pushes)
    predict_s = time.perf_counter() - t0
    if len(predicted) != len(candidates):
        raise InputError(f"effect model {context.effects.name} returned {len(predicted)} "
                         f"scenes for {len(candidates)} pushes")
    evaluations = tuple(
        judge_candidate(c, p, start, action, rest, context, support, hidden)
        for c, p in zip(candidates, predicted, strict=True)
    )
    return evaluations, predict_s


@dataclass
class _Frame:
    """Backtracking state of one refined action."""

    attempt: ActionAttempt
    rank: int = -1
    tried: list[np.ndarray] = field(default_factory=list)

    @property
    def chosen(self) -> CandidateEvaluation:
        return self.attempt.evaluations[self.attempt.ranked[self.rank]]

    def advance(self, diversity_m: float) -> bool:
        """Moves to the next valid candidate that puts the pushed object somewhere new."""
        for rank in range(self.rank + 1, len(self.attempt.ranked)):
            evaluation = self.attempt.evaluations[self.attempt.ranked[rank]]
            where = evaluation.predicted.object(self.attempt.moved).pose.position_m[:2]
            if all(np.linalg.norm(where - seen) >= diversity_m for seen in self.tried):
                self.rank = rank
                self.tried.append(where)
                return True
        return False

    @property
    def predicted(self) -> Scene:
        return self.chosen.predicted

    def refined(self) -> RefinedAction:
        return RefinedAction(self.attempt.index, self.attempt.action, self.attempt,
                             self.chosen, self.rank)


@dataclass
class _LiftFrame:
    """A refined lift: nothing to backtrack to."""

    lift: LiftChoice

    @property
    def predicted(self) -> Scene:
        return self.lift.predicted

    def advance(self, _diversity_m: float) -> bool:
        return False

    def refined(self) -> RefinedAction:
        return RefinedAction(self.lift.index, self.lift.action, None, None, 0, self.lift)


def _describe_choice(frame: _Frame) -> str:
    chosen, attempt = frame.chosen, frame.attempt
    c = chosen.candidate
    which = "best" if frame.rank == 0 else f"valid candidate ranked {frame.rank + 1}"
    return (f"action {attempt.index + 1} {attempt.action}: {attempt.summary()}; chose the "
            f"{which}: push {c.moved} {100 * c.travel_m:.0f} cm towards "
            f"{np.degrees(c.yaw_rad):.0f}° (others moved {100 * chosen.disturbance_m:.1f} cm)")


def refine_plan(
    plan: Sequence[GroundAction], scene: Scene, context: RefinementContext,
    rng: np.random.Generator, support=None, first_index: int = 0,
    hidden: HiddenState = NOTHING_HIDDEN,
) -> PlanRefinement:
    """Algorithm 6 with backtracking (see the module docstring) for one plan. Actions are
    numbered from `first_index` (when `plan` continues a refined prefix); `hidden` is what
    the camera cannot show at the start. Lifts are refined by `planner.lift_refinement`."""
    t0 = time.perf_counter()
    plan = tuple(plan)
    events: list[str] = []
    frames: list[_Frame | _LiftFrame] = []
    backtracks = 0

    def finish(status, failed_at=None, attempt=None, reason="") -> PlanRefinement:
        return PlanRefinement(status, plan, tuple(f.refined() for f in frames),
                              None if failed_at is None else first_index + failed_at,
                              attempt, reason, backtracks, tuple(events),
                              time.perf_counter() - t0)

    try:
        for action in plan:
            if action.name not in LIFT_ACTIONS:
                moved_object(action, {})  # raises UnsupportedAction before any sampling
        hiddens = [hidden]
        for action in plan:
            hiddens.append(hiddens[-1].after(context.domain, action, context.config.grounding))
        while len(frames) < len(plan):
            local = len(frames)
            number = first_index + local + 1
            start = scene if local == 0 else frames[-1].predicted
            if plan[local].name in LIFT_ACTIONS:
                lift = _LiftFrame(refine_lift(first_index + local, plan[local], start))
                frames.append(lift)
                events.append(lift.lift.describe())
                continue
            attempt = evaluate_action(local, plan, start, context, rng, support, first_index,
                                      hiddens[local])
            frame = _Frame(attempt)
            if frame.advance(context.config.diversity_m):
                frames.append(frame)
                events.append(_describe_choice(frame))
                continue
            events.append(f"action {number} {attempt.action}: {attempt.summary()}")
            failure = (f"no valid push for action {number} {attempt.action}: "
                       f"{attempt.summary()}")
            previous = frames[-1] if frames else None
            if previous is None or isinstance(previous, _LiftFrame):
                return finish(RefinementStatus.REFINEMENT_FAILED, local, attempt, failure)
            involved = attempt.blamed_counts().get(previous.attempt.moved, 0)
            if not involved:
                events.append(f"no backtracking: no rejected candidate of action {number} "
                              f"involves {previous.attempt.moved}, which action {number - 1} "
                              "moved")
            elif backtracks >= context.config.max_backtracks:
                events.append(f"no backtracking: the limit of {context.config.max_backtracks} "
                              "backtracks is reached")
            elif not previous.advance(context.config.diversity_m):
                events.append(f"no backtracking: action {number - 1} has no other valid "
                              f"candidate that leaves {previous.attempt.moved} elsewhere")
            else:
                backtracks += 1
                events.append(
                    f"backtracking: {involved} candidates of action {number} hit or were "
                    f"blocked by {previous.attempt.moved}; action {number - 1} takes its "
                    "next-best candidate")
                events.append(_describe_choice(previous))
                continue
            return finish(RefinementStatus.REFINEMENT_FAILED, local, attempt, failure)
    except UnsupportedAction as error:
        return finish(RefinementStatus.UNSUPPORTED_ACTION, reason=str(error))
    except _TimeLimit:
        return finish(RefinementStatus.TIME_LIMIT, reason="the wall-clock limit passed during "
                      "refinement")
    return finish(RefinementStatus.SOLVED, reason=f"all {len(plan)} actions refined")


def _plan(context: RefinementContext, scene: Scene, support, bans: Sequence[ForbiddenAction],
          hidden: HiddenState = NOTHING_HIDDEN) -> tuple[PlanResult, tuple[GroundAction, ...]]:
    state = ground_scene(scene, context.domain, support, context.config.grounding,
                         hidden=hidden)
    grounded = GroundedProblem.build(context.domain, state.objects, state.facts, context.goal,
                                     bans)
    timeout_s = max(1.0, min(context.config.planner_timeout_s, context.remaining_s()))
    result = solve(grounded.problem, engine=context.config.engine, timeout_s=timeout_s)
    return result, tuple(grounded.action_of(a) for a in result.plan)


def _joined(prefix: tuple[RefinedAction, ...], prefix_events: list[str],
            suffix: PlanRefinement) -> PlanRefinement:
    """A refined prefix followed by the refinement of the plan from where it ends."""
    plan = tuple(a.action for a in prefix) + suffix.plan
    reason = (f"all {len(plan)} actions refined" if suffix.status is RefinementStatus.SOLVED
              else suffix.reason)
    return dataclasses.replace(suffix, plan=plan, actions=prefix + suffix.actions,
                               events=tuple(prefix_events) + suffix.events, reason=reason)


def _new_bans(context: RefinementContext, refinement: PlanRefinement, start: Scene,
              support, bans: Sequence[ForbiddenAction], hidden: HiddenState = NOTHING_HIDDEN
              ) -> list[ForbiddenAction]:
    """Bans of the failing action: in the situation grounded from the predicted scene it
    failed in (where the next planner call starts), and in the situation the planner's own
    model expects there (progression from `start`), so that the planner recognises it
    when it plans from `start` again."""
    k = len(refinement.actions)  # the failing action follows the refined ones
    failing = refinement.plan[k]
    reason = refinement.reason
    before = hidden
    for action in refinement.plan[:k]:
        before = before.after(context.domain, action, context.config.grounding)
    grounded = ground_scene(refinement.failing_attempt.start, context.domain, support,
                            context.config.grounding, hidden=before)
    initial = ground_scene(start, context.domain, support, context.config.grounding,
                           hidden=hidden)
    expected = dataclasses.replace(
        initial, facts=progress(context.domain, initial.facts, refinement.plan[:k]).final)
    new = []
    for state in (grounded, expected):
        ban = action_context(context.domain, state, failing, reason)
        if all((b.action, b.context_true, b.context_false) !=
               (ban.action, ban.context_true, ban.context_false) for b in [*bans, *new]):
            new.append(ban)
    return new


def plan_and_refine(
    context: RefinementContext, scene: Scene, rng: np.random.Generator, support=None,
    bans: Sequence[ForbiddenAction] = (), hidden: HiddenState = NOTHING_HIDDEN,
) -> TaskRefinement:
    """Plans for the goal from the grounded `scene` and refines the plan. When action k has
    no valid push, it is forbidden where it failed and the planner is asked again from the
    predicted scene before action k, keeping the refined actions before it (or, when no
    plan continues from there, from `scene`), up to `max_replans` times."""
    t0 = time.perf_counter()
    bans = list(bans)
    episodes: list[PlanningEpisode] = []
    prefix: tuple[RefinedAction, ...] = ()
    prefix_events: list[str] = []
    start = scene
    start_hidden = hidden

    def finish(status, plan=(), refinement=None, reason="", failed_at=None) -> TaskRefinement:
        return TaskRefinement(status, tuple(plan), refinement, tuple(episodes), tuple(bans),
                              reason, failed_at, time.perf_counter() - t0)

    last: PlanRefinement | None = None
    for _ in range(context.config.max_replans + 1):
        if context.remaining_s() <= 0:
            return finish(RefinementStatus.TIME_LIMIT, reason="the wall-clock limit passed "
                          "before planning")
        result, plan = _plan(context, start, support, bans, start_hidden)
        if result.status is not PlanStatus.SOLVED:
            episodes.append(PlanningEpisode(result, (), tuple(bans), None))
            if prefix:  # nothing continues the kept prefix: plan from the beginning
                prefix_events = [f"no plan continues after action {len(prefix)} "
                                 f"({result.reason}); planning from the start again"]
                prefix, start, start_hidden = (), scene, hidden
                continue
            forbidden = f" with {len(bans)} forbidden action(s)" if bans else ""
            return finish(RefinementStatus.PLANNING_FAILED,
                          reason=f"symbolic planning {result.status.value}{forbidden}: "
                          f"{result.reason}")
        suffix = refine_plan(plan, start, context, rng, support, first_index=len(prefix),
                             hidden=start_hidden)
        last = _joined(prefix, prefix_events, suffix)
        episodes.append(PlanningEpisode(result, last.plan, tuple(bans), last))
        if suffix.status is not RefinementStatus.REFINEMENT_FAILED:
            return finish(last.status, last.plan, last, last.reason)
        new = _new_bans(context, suffix, start, support, bans, start_hidden)
        bans += new
        prefix = prefix + suffix.actions
        prefix_events = list(last.events) + [
            f"{suffix.plan[len(suffix.actions)]} is forbidden where it failed; replanning "
            f"from the predicted scene after action {len(prefix)}" if prefix else
            f"{suffix.plan[0]} is forbidden where it failed; replanning"]
        start = suffix.failing_attempt.start
        for action in suffix.plan[:len(suffix.actions)]:
            start_hidden = start_hidden.after(context.domain, action, context.config.grounding)
    return finish(RefinementStatus.REFINEMENT_FAILED, last.plan, last,
                  f"{last.reason} (after {context.config.max_replans} replans)", last.failed_at)


def goal_holds(context: RefinementContext, scene: Scene, support=None,
               hidden: HiddenState = NOTHING_HIDDEN) -> bool:
    """Whether the goal holds in the grounded scene (with what the camera cannot show)."""
    state = ground_scene(scene, context.domain, support, context.config.grounding,
                         hidden=hidden)
    return evaluate(context.goal, state.facts)
