"""One action's candidates: sampled, their effects predicted in one batch, judged, the
best checked by a second model, and a second round around the best failures; when none is
valid, pushes in several strokes (`planner.refinement.push_strokes`).
`planner.refinement.plan_refinement` uses it for every push of a plan; its docstring says when a
candidate is valid."""

import dataclasses
import time
from collections.abc import Sequence

import numpy as np

from perception.errors import InputError
from perception.scene import Scene
from planner.abstraction.grounding import NOTHING_HIDDEN, HiddenState
from planner.action_bindings import Refinement, bind
from planner.pddl.symbolic import GroundAction
from planner.refinement.candidate_judging import judge_candidate
from planner.refinement.effect_models import EffectModel
from planner.refinement.push_reach import reachable_mask
from planner.refinement.push_resampling import resample_around, resample_free_around
from planner.refinement.push_sampling import PushCandidate, sample_candidates
from planner.refinement.push_strokes import search_strokes
from planner.refinement.refinement_context import RefinementContext
from planner.refinement.refinement_types import ActionAttempt, CandidateEvaluation, Rejection

__all__ = ["evaluate_action"]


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
                                   context.config.grounding, context.config.sampling,
                                   context.region_to_clear(action))
    if first_index + index == 0 and context.first_planned is not None:
        candidates.append(dataclasses.replace(context.first_planned, index=len(candidates)))

    def judged(effects: EffectModel):
        evaluations, predict_s = _predict_and_judge(candidates, start, action, rest, context,
                                                    support, hidden, effects)
        if context.config.second_round and not any(e.valid for e in evaluations):
            more = _second_round(action, start, scene_names, rng, evaluations, context)
            if more:
                context.check_time()
                extra, extra_s = _predict_and_judge(more, start, action, rest, context,
                                                    support, hidden, effects)
                evaluations, predict_s = evaluations + extra, predict_s + extra_s
        return evaluations, predict_s

    evaluations, predict_s = judged(context.effects)
    ranked, checked = _ranked(evaluations), 0
    if context.checker is not None and context.config.check_top_k > 0:
        if ranked:
            evaluations, checked, check_s = _check_best(evaluations, ranked, start, action,
                                                        rest, context, support, hidden)
            ranked, predict_s = _ranked(evaluations), predict_s + check_s
        if not ranked:  # the model found nothing physics agrees with: physics decides
            context.check_time()
            evaluations, check_s = judged(context.checker)
            ranked, checked, predict_s = _ranked(evaluations), len(evaluations), \
                predict_s + check_s
    if first_index + index == 0 and context.first_straight_refused:
        evaluations = tuple(dataclasses.replace(
            e, rejection=Rejection.REFUSED, detail="the robot refused this action's best "
            "straight pushes; it is done in strokes") if e.valid else e for e in evaluations)
        ranked = ()
    attempt = ActionAttempt(first_index + index, action, candidates[0].moved, start,
                            evaluations, ranked, predict_s, time.perf_counter() - t0, checked)
    return search_strokes(attempt, rest, context, rng, support, hidden)


def _second_round(action: GroundAction, start: Scene, scene_names: dict[str, str],
                  rng: np.random.Generator, evaluations: Sequence[CandidateEvaluation],
                  context: RefinementContext) -> list[PushCandidate]:
    """Candidates around the first batch's best failures: for push-to-side and
    make-side-free the near misses (the effect not reached, nothing else wrong), aimed
    past where they fell short; for push / push-secured the least disturbing pushes,
    shorter."""
    config, n = context.config, context.config.samples_per_action
    if bind(action).refinement is Refinement.FREE_PUSH:
        harmful = sorted((e for e in evaluations if e.rejection is Rejection.DISTURBS),
                         key=lambda e: e.disturbance_m)[:config.second_round_seeds]
        return resample_free_around(start, evaluations[0].candidate.moved, rng, n,
                                    [e.candidate for e in harmful], len(evaluations),
                                    config.pushed_min_m + config.effect_margin_m,
                                    config.sampling)
    misses = sorted((e for e in evaluations if e.rejection is Rejection.EFFECTS),
                    key=lambda e: _miss_m(e))[:config.second_round_seeds]
    seeds = [(e.candidate, e.predicted.object(e.candidate.moved).pose.position_m[:2])
             for e in misses]
    return resample_around(action, start, scene_names, rng, n, seeds, len(evaluations),
                           config.sampling)


def _ranked(evaluations: Sequence[CandidateEvaluation]) -> tuple[int, ...]:
    return tuple(sorted((i for i, e in enumerate(evaluations) if e.valid),
                        key=lambda i: (evaluations[i].cost, i)))


def _check_best(
    evaluations: tuple[CandidateEvaluation, ...], ranked: tuple[int, ...], start: Scene,
    action: GroundAction, rest: tuple[GroundAction, ...], context: RefinementContext,
    support, hidden: HiddenState,
) -> tuple[tuple[CandidateEvaluation, ...], int, float]:
    """The valid candidates simulated by the checker, `check_top_k` at a time and cheapest
    first, until `check_enough` stay valid (in the drawn scenes too, when they apply); the
    rest of the model's valid ones become UNCHECKED. Also how many were simulated and the
    time [s]."""
    config = context.config
    out = list(evaluations)
    k, survived, done, time_s = config.check_top_k, 0, 0, 0.0
    for round_index in range(config.check_rounds):
        chunk = ranked[round_index * k:(round_index + 1) * k]
        if not chunk or survived >= config.check_enough:
            break
        context.check_time()
        again, seconds = _predict_and_judge([evaluations[i].candidate for i in chunk], start,
                                            action, rest, context, support, hidden,
                                            context.checker, in_drawn_scenes=False)
        for i, evaluation in zip(chunk, again, strict=True):
            out[i] = evaluation
        done, time_s = done + len(chunk), time_s + seconds
        checked = ranked[:done]
        if _drawn_scenes_apply(start, context):
            judged, seconds = _judged_in_drawn_scenes(tuple(out[i] for i in checked), action,
                                                      rest, context, support, hidden,
                                                      context.checker)
            for i, evaluation in zip(checked, judged, strict=True):
                out[i] = evaluation
            time_s += seconds
        survived = sum(out[i].valid for i in checked)
    for i in ranked[done:]:
        out[i] = dataclasses.replace(out[i], rejection=Rejection.UNCHECKED,
                                     detail="valid by the effect model, not simulated")
    return tuple(out), done, time_s


def _miss_m(evaluation: CandidateEvaluation) -> float:
    """How far the pushed object ended from where the candidate aimed it."""
    where = evaluation.predicted.object(evaluation.candidate.moved).pose.position_m[:2]
    return float(np.linalg.norm(where - np.asarray(evaluation.candidate.goal_xy_m)))


def _predict_and_judge(
    candidates: list[PushCandidate], start: Scene, action: GroundAction,
    rest: tuple[GroundAction, ...], context: RefinementContext, support,
    hidden: HiddenState = NOTHING_HIDDEN, effects: EffectModel | None = None,
    in_drawn_scenes: bool = True,
) -> tuple[tuple[CandidateEvaluation, ...], float]:
    """Predicts the candidates' effects in one batch (with `effects`, default the
    context's) and judges each; with `in_drawn_scenes`, the best valid ones again in the
    context's drawn scenes when they apply (`_judged_in_drawn_scenes`, by the checker when
    there is one); also the prediction time [s]."""
    t0 = time.perf_counter()
    effects = effects or context.effects
    reachable = reachable_mask(context.config, candidates, start)
    predicted = _predict_reachable(effects, start, candidates, action, reachable)
    predict_s = time.perf_counter() - t0
    evaluations = tuple(
        judge_candidate(c, p, start, action, rest, context, support, hidden, reachable=ok)
        for c, p, ok in zip(candidates, predicted, reachable, strict=True)
    )
    # with a checker behind the model, the checker's physics judges the drawn scenes: the
    # learned model was trained on pushes on the table, not on what topples
    physics = context.checker is None or effects is context.checker
    if in_drawn_scenes and physics and _drawn_scenes_apply(start, context):
        evaluations, drawn_s = _judged_in_drawn_scenes(evaluations, action, rest, context,
                                                       support, hidden, effects)
        predict_s += drawn_s
    return evaluations, predict_s


def _predict_reachable(effects: EffectModel, start: Scene, candidates: Sequence[PushCandidate],
                       action: GroundAction, reachable: np.ndarray) -> list[Scene]:
    """The predicted scene of each candidate an arm can follow (`reachable`); `start`
    itself for the others, which the judge rejects for reach without looking."""
    chosen = [c for c, ok in zip(candidates, reachable, strict=True) if ok]
    predicted = iter(_predict(effects, start, chosen, action) if chosen else ())
    return [next(predicted) if ok else start for ok in reachable]


def _predict(effects: EffectModel, start: Scene, candidates: Sequence[PushCandidate],
             action: GroundAction) -> list[Scene]:
    pushes = [c.push for c in candidates]
    secured = bind(action).secured
    if secured is not None:  # the second hand holds the secured object in place
        names = {obj.name.lower(): obj.name for obj in start.objects}
        predicted = effects.predict(start, pushes, held=(names[secured],))
    else:
        predicted = effects.predict(start, pushes)
    if len(predicted) != len(candidates):
        raise InputError(f"effect model {effects.name} returned {len(predicted)} "
                         f"scenes for {len(candidates)} pushes")
    return predicted


def _drawn_scenes_apply(start: Scene, context: RefinementContext) -> bool:
    """Whether candidates pushed from `start` are judged in the context's drawn scenes too:
    when there are some, and `start` is the scene they were drawn around."""
    return bool(context.drawn_scenes) and start is context.drawn_from


def _judged_in_drawn_scenes(
    evaluations: tuple[CandidateEvaluation, ...], action: GroundAction,
    rest: tuple[GroundAction, ...], context: RefinementContext, support,
    hidden: HiddenState, effects: EffectModel,
) -> tuple[tuple[CandidateEvaluation, ...], float]:
    """The valid evaluations judged again in each drawn scene, cheapest first, until
    `check_enough` of them topple nothing there; those that topple something are rejected
    (FELL). The costlier valid ones stay valid untried there: the best `check_enough` are
    what judging them all would rank first, and the robot dry-runs every push it does in
    these scenes anyway (`planner.refinement.drawn_scenes.sampled_dry_runs`). Also the
    prediction time [s]."""
    out, predict_s = list(evaluations), 0.0
    while tried := _untried_among_best(out, context.config.check_enough):
        context.check_time()
        batch = tried
        for k, drawn in enumerate(context.drawn_scenes):
            batch = [i for i in batch if out[i].valid]
            if not batch:
                break
            t0 = time.perf_counter()
            predicted = _predict(effects, drawn, [out[i].candidate for i in batch], action)
            predict_s += time.perf_counter() - t0
            for i, scene in zip(batch, predicted, strict=True):
                verdict = judge_candidate(out[i].candidate, scene, drawn, action, rest,
                                          context, support, hidden, reachable=True)
                if verdict.rejection is Rejection.FELL:
                    out[i] = dataclasses.replace(
                        out[i], rejection=Rejection.FELL, blamed=verdict.blamed,
                        in_drawn_scene=True,
                        detail=f"in scene {k + 1} of {len(context.drawn_scenes)} drawn from "
                               f"the perception's uncertainty, {verdict.detail}")
        for i in tried:
            out[i] = dataclasses.replace(out[i], tried_in_drawn_scenes=True)
    return tuple(out), predict_s


def _untried_among_best(evaluations: Sequence[CandidateEvaluation], enough: int) -> list[int]:
    """The valid evaluations not yet tried in the drawn scenes among the cheapest `enough`
    valid ones (those tried there and still valid count toward `enough`)."""
    standing, untried = 0, []
    for i in _ranked(evaluations):
        if standing + len(untried) >= enough:
            break
        if evaluations[i].tried_in_drawn_scenes:
            standing += 1
        else:
            untried.append(i)
    return untried
