"""Refinement of a symbolic plan into pushes (thesis Algorithm 6, improved).

    context = RefinementContext.create(domain_path, goal, SimulatedEffects(), config)
    result = plan_and_refine(context, scene, rng, support)
    result.status                    # RefinementStatus.SOLVED
    result.refinement.actions[0].chosen.candidate.push    # PushAction(d, e)

For each action of the plan, `samples_per_action` push candidates are sampled
(`planner.refinement.push_sampling`) and their effects predicted in one batch by an `EffectModel`
(`planner.refinement.effect_models`); lifts are refined by `planner.refinement.lift_refinement`. The
data types are in `planner.refinement.refinement_types`; one action's candidates are sampled,
predicted, checked and judged in `planner.refinement.action_attempts`, and the verdict on one
candidate is `planner.refinement.candidate_judging.judge_candidate`. A candidate is valid when, in
its predicted scene,

1. no object fell over or off the table (that was not down before),
2. no object the action does not name moved more than `max_other_motion_m` or turned
   more than `max_other_rotation_rad` (the reference object, e.g. obj of push-to-side,
   may move up to `max_reference_motion_m`: its relation to the pushed one is what
   counts, and the rest of the plan is checked below),
3. the action's add effects hold (with the safety margin `effect_margin_m`; delete
   effects are not required: a large box pushed to one side may still reach into the
   corner of a neighbouring region, which matters only if the rest of the plan says so),
4. the rest of the plan stays executable from the grounded predicted state and reaches
   the goal (symbolic progression, `planner.pddl.progression.progress`).

The valid candidate of least cost is chosen: the motion of the other objects (the
thesis's "least pose change of not involved objects", m + `rotation_weight_m_per_rad`
per rad) plus `travel_weight` per metre pushed, minus `robustness_weight` times how deep
the object ends in its target region (or how far clear of the region it leaves), since
execution never lands exactly where the prediction does, plus `corridor_weight` when
the pushed object ends in the path the next push-to-side will sweep (a lookahead for
geometry the symbolic state does not show). Candidates that no arm of the robot can
follow (its reach map, `RefinementConfig.reach`) are rejected first, without predicting
them. The chosen candidate's predicted scene is the next action's start (Algorithm 6's
O_next).

Improvements over Algorithm 6 (which keeps the last valid sample and goes on with an
empty parameter when none is valid):

- **A second round.** When no candidate of the first batch is valid, as many again are
  sampled around the best near misses (those that only missed the effect), each aimed
  past where its predicted push fell short (`push_resampling.resample_around`).
- **Several strokes.** When a push-to-side or make-side-free still has no valid push, it
  may be realised by 2-3 straight strokes (an L-shaped path, a re-approach from another
  side; `planner.refinement.push_strokes`): first strokes that lead on without disturbing anything,
  further strokes sampled and predicted from where they leave the objects. The chosen
  sequence's last predicted scene is the next action's start; the executive executes the
  first stroke, looks, and refines the action again from what it sees.
- **Backtracking.** When action k has no valid candidate and the failures involve the
  object action k-1 moved (hit, in the way, or pushed on from where k-1 left it), action
  k-1 takes its next-best candidate that leaves that object at least `diversity_m` from
  where the tried ones did, and action k is refined again; at most `max_backtracks` times.
- **Physics behind the learned model.** With a checker (`RefinementContext.checker`,
  MuJoCo when the effects are learned), the model's valid candidates are simulated
  `check_top_k` at a time, cheapest first, and only those that stay valid count; when
  none does, or the model finds none valid, MuJoCo judges all candidates.
- **Replanning.** When that fails, the failing grounded action is forbidden in the
  situation it failed in (`planner.refinement.forbid`) and the symbolic planner is asked again from
  the predicted scene before it, keeping the actions refined so far (from the start
  when no plan continues them), up to `max_replans` times.
- **Obstructions.** When the failing push-to-side's candidates mostly hit one other
  object (`planner.refinement.obstruction`), it is not forbidden: the fact ``(obstructs c tgt obj
  s)`` is added to the state the planner starts from (with what the camera cannot show),
  so the new plan pushes c out of the way first (``clear-path``). An obstruction learned
  again after it was cleared is forbidden as above.
"""

import dataclasses
import time
from collections.abc import Sequence

import numpy as np

from perception.scene import Scene
from planner.abstraction.grounding import NOTHING_HIDDEN, HiddenState, ground_scene
from planner.pddl import progression
from planner.pddl.planning_task import PlanningTask
from planner.pddl.symbolic import GroundAction, PlanResult, PlanStatus, solve
from planner.refinement.action_attempts import evaluate_action
from planner.refinement.candidate_judging import judge_candidate
from planner.refinement.forbid import ForbiddenAction, action_context
from planner.refinement.lift_refinement import UNSAMPLED_ACTIONS, refine_lift
from planner.refinement.obstruction import Obstruction, find_obstruction
from planner.refinement.push_sampling import UnsupportedAction, moved_object
from planner.refinement.refinement_context import (
    RefinementConfig,
    RefinementContext,
    TimeLimitReached,
)
from planner.refinement.refinement_frames import ActionFrame, LiftFrame, describe_choice
from planner.refinement.refinement_types import (
    ActionAttempt,
    CandidateEvaluation,
    PlanningEpisode,
    PlanRefinement,
    RefinedAction,
    RefinementStatus,
    Rejection,
    TaskRefinement,
)

__all__ = [
    "ActionAttempt", "CandidateEvaluation", "PlanRefinement", "PlanningEpisode",
    "RefinedAction", "RefinementConfig", "RefinementContext", "RefinementStatus",
    "Rejection", "TaskRefinement", "evaluate_action", "goal_holds", "judge_candidate",
    "plan_and_refine", "refine_plan",
]


def refine_plan(
    plan: Sequence[GroundAction], scene: Scene, context: RefinementContext,
    rng: np.random.Generator, support=None, first_index: int = 0,
    hidden: HiddenState = NOTHING_HIDDEN,
) -> PlanRefinement:
    """Algorithm 6 with backtracking (see the module docstring) for one plan. Actions are
    numbered from `first_index` (when `plan` continues a refined prefix); `hidden` is what
    the camera cannot show at the start. Lifts are refined by
    `planner.refinement.lift_refinement`."""
    # Long by design: Algorithm 6's loop with backtracking; the frames, verdicts and
    # events it keeps are its state, shared by every branch.
    t0 = time.perf_counter()
    plan = tuple(plan)
    events: list[str] = []
    frames: list[ActionFrame | LiftFrame] = []
    backtracks = 0

    def finish(status, failed_at=None, attempt=None, reason="") -> PlanRefinement:
        return PlanRefinement(status, plan, tuple(f.refined() for f in frames),
                              None if failed_at is None else first_index + failed_at,
                              attempt, reason, backtracks, tuple(events),
                              time.perf_counter() - t0)

    try:
        for action in plan:
            if action.name not in UNSAMPLED_ACTIONS:
                moved_object(action, {})  # raises UnsupportedAction before any sampling
        hiddens = [hidden]
        for action in plan:
            hiddens.append(hiddens[-1].after(context.domain, action, context.config.grounding))
        while len(frames) < len(plan):
            local = len(frames)
            number = first_index + local + 1
            start = scene if local == 0 else frames[-1].predicted
            if plan[local].name in UNSAMPLED_ACTIONS:
                lift = LiftFrame(refine_lift(first_index + local, plan[local], start))
                frames.append(lift)
                events.append(lift.lift.describe())
                continue
            attempt = evaluate_action(local, plan, start, context, rng, support, first_index,
                                      hiddens[local])
            frame = ActionFrame(attempt)
            if frame.advance(context.config.diversity_m):
                frames.append(frame)
                events.append(describe_choice(frame))
                continue
            events.append(f"action {number} {attempt.action}: {attempt.summary()}")
            failure = (f"no valid push for action {number} {attempt.action}: "
                       f"{attempt.summary()}")
            previous = frames[-1] if frames else None
            if previous is None or isinstance(previous, LiftFrame):
                return finish(RefinementStatus.REFINEMENT_FAILED, local, attempt, failure)
            involved = attempt.blamed_counts().get(previous.attempt.moved, 0)
            if attempt.moved == previous.attempt.moved:
                # action k pushes the object from where action k-1 left it: every failure
                # of k may be k-1's choice
                involved = len(attempt.evaluations)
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
                why = (f"pushes {attempt.moved} from where action {number - 1} left it"
                       if attempt.moved == previous.attempt.moved else
                       f"had {involved} candidates that hit or were blocked by "
                       f"{previous.attempt.moved}")
                events.append(f"backtracking: action {number} {why}; action {number - 1} "
                              "takes its next-best candidate")
                events.append(describe_choice(previous))
                continue
            return finish(RefinementStatus.REFINEMENT_FAILED, local, attempt, failure)
    except UnsupportedAction as error:
        return finish(RefinementStatus.UNSUPPORTED_ACTION, reason=str(error))
    except TimeLimitReached:
        return finish(RefinementStatus.TIME_LIMIT, reason="the wall-clock limit passed during "
                      "refinement")
    return finish(RefinementStatus.SOLVED, reason=f"all {len(plan)} actions refined")


def _plan(context: RefinementContext, scene: Scene, support, bans: Sequence[ForbiddenAction],
          hidden: HiddenState = NOTHING_HIDDEN) -> tuple[PlanResult, tuple[GroundAction, ...]]:
    state = ground_scene(scene, context.domain, support, context.config.grounding,
                         hidden=hidden)
    grounded = PlanningTask.build(context.domain, state.objects, state.facts,
                                  context.goal_text, bans)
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
        initial, facts=progression.progress(context.domain, initial.facts, refinement.plan[:k],
                                objects=initial.objects).final)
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
    learned: Sequence[Obstruction] = (),
) -> TaskRefinement:
    """Plans for the goal from the grounded `scene` and refines the plan. When action k has
    no valid push, it is forbidden where it failed and the planner is asked again from the
    predicted scene before action k, keeping the refined actions before it (or, when no
    plan continues from there, from `scene`), up to `max_replans` times. `learned`:
    obstructions known before planning (the robot's refusals showed them)."""
    t0 = time.perf_counter()
    bans = list(bans)
    episodes: list[PlanningEpisode] = []
    prefix: tuple[RefinedAction, ...] = ()
    prefix_events: list[str] = []
    obstructions: list[Obstruction] = list(learned)
    hidden = dataclasses.replace(hidden, facts=hidden.facts | {o.atom for o in learned})
    start = scene
    start_hidden = hidden

    def finish(status, plan=(), refinement=None, reason="", failed_at=None) -> TaskRefinement:
        return TaskRefinement(status, tuple(plan), refinement, tuple(episodes), tuple(bans),
                              reason, failed_at, time.perf_counter() - t0,
                              tuple(obstructions))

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
            why = f"; forbidden last because {bans[-1].reason}" if bans else ""
            return finish(RefinementStatus.PLANNING_FAILED,
                          reason=f"symbolic planning {result.status.value}{forbidden}: "
                          f"{result.reason}{why}")
        suffix = refine_plan(plan, start, context, rng, support, first_index=len(prefix),
                             hidden=start_hidden)
        last = _joined(prefix, prefix_events, suffix)
        episodes.append(PlanningEpisode(result, last.plan, tuple(bans), last))
        if suffix.status is not RefinementStatus.REFINEMENT_FAILED:
            return finish(last.status, last.plan, last, last.reason)
        obstruction = find_obstruction(suffix.failing_attempt, context.domain)
        if obstruction is not None and any(o.atom == obstruction.atom for o in obstructions):
            obstruction = None  # cleared once and still in the way: forbid the push instead
        if obstruction is None:
            bans += _new_bans(context, suffix, start, support, bans, start_hidden)
        prefix = prefix + suffix.actions
        failing = suffix.plan[len(suffix.actions)]
        where = f"from the predicted scene after action {len(prefix)}" if prefix else ""
        prefix_events = list(last.events) + [
            f"{obstruction.describe()}: learned that {obstruction.obstacle} is in the way; "
            f"replanning {where or 'from the start'}" if obstruction is not None else
            f"{failing} is forbidden where it failed; replanning {where}".rstrip()]
        start = suffix.failing_attempt.start
        for action in suffix.plan[:len(suffix.actions)]:
            start_hidden = start_hidden.after(context.domain, action, context.config.grounding)
        if obstruction is not None:
            obstructions.append(obstruction)
            start_hidden = dataclasses.replace(start_hidden,
                                               facts=start_hidden.facts | {obstruction.atom})
    return finish(RefinementStatus.REFINEMENT_FAILED, last.plan, last,
                  f"{last.reason} (after {context.config.max_replans} replans)", last.failed_at)


def goal_holds(context: RefinementContext, scene: Scene, support=None,
               hidden: HiddenState = NOTHING_HIDDEN) -> bool:
    """Whether the goal holds in the grounded scene (with what the camera cannot show)."""
    state = ground_scene(scene, context.domain, support, context.config.grounding,
                         hidden=hidden)
    return progression.goal_holds(context.domain, state.objects, state.facts,
                                  context.goal_text)
