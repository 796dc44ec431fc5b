"""One symbolic push in several straight strokes (an L-shaped path, a re-approach from
another side), when no single straight push is valid.

    attempt = search_strokes(attempt, rest, context, rng)   # from
    planner.refinement.action_attempts attempt.sequences[0].strokes      # the cheapest valid
    sequence, first stroke first

For push-to-side and make-side-free whose candidates (`planner.refinement.action_attempts`) hold no
valid one, up to `RefinementConfig.max_strokes` strokes are planned over the predicted
effects of each:

1. **First strokes**: the action's own candidates that only missed the effect (they
   disturbed and toppled nothing), and `samples_per_action / 4` detours in every
   direction (`push_sampling.sample_detours`: sideways, back, around), predicted in one
   batch and judged likewise.
2. **Seeds**: up to `stroke_seeds` of them that leave the pushed object at least
   `diversity_m` apart, first those from which the straight way of the object to the
   region is clear of every other object (`push_sampling.push_path`), then the cheapest.
   With a checker (MuJoCo behind the learned model) each seed is simulated again and kept
   only if it still only misses the effect; for the plan's first action it must also
   topple nothing in the scenes drawn from the perception's uncertainty.
3. **Further strokes**: `samples_per_action` candidates of the same action shared among
   the seeds, each sampled and predicted from its seed's predicted scene (one batch) and
   judged as a single push is, the other objects' motion counted from the action's start
   (`judge_candidate` with that start). The checker simulates the model's valid ones
   `check_top_k` at a time, cheapest first, until `check_enough` stay valid; when none
   does, it judges `check_top_k * check_rounds` of the further strokes itself.
4. With `max_strokes` 3 and no valid pair, the further strokes that only missed the
   effect seed a third stroke the same way, with half as many seeds and samples.

A sequence is valid when its last stroke is valid from where the earlier ones leave the
objects; sequences are ranked by the last stroke's cost plus `travel_weight` per metre of
the earlier strokes. The first stroke is what the robot does next; the executive looks
again after it and refines the action anew from what it sees (`planner.execution.stroke_following`).
"""

import dataclasses
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from perception.scene import Scene
from planner.abstraction.grounding import NOTHING_HIDDEN, HiddenState
from planner.action_bindings import Refinement, bind, names_of
from planner.pddl.symbolic import GroundAction
from planner.refinement.candidate_judging import judge_candidate
from planner.refinement.effect_models import EffectModel, predict_each
from planner.refinement.push_reach import reachable
from planner.refinement.push_sampling import (
    PushCandidate,
    push_path,
    sample_candidates,
    sample_detours,
)
from planner.refinement.refinement_context import RefinementContext
from planner.refinement.refinement_types import (
    ActionAttempt,
    CandidateEvaluation,
    Rejection,
    StrokeSearch,
    StrokeSequence,
)

__all__ = ["DETOUR_SHARE", "STROKE_ACTIONS", "search_strokes"]

STROKE_ACTIONS = names_of(strokes=True)
"""Actions refinement may realise in several strokes."""
DETOUR_SHARE = 4
"""Detours sampled: `samples_per_action` / this."""


@dataclass(frozen=True)
class _Prefix:
    """Strokes so far, each leading on (the effect not reached yet)."""

    strokes: tuple[CandidateEvaluation, ...]

    @property
    def scene(self) -> Scene:
        return self.strokes[-1].predicted

    @property
    def travel_m(self) -> float:
        return sum(e.candidate.travel_m for e in self.strokes)

    def before_last(self, start: Scene) -> Scene:
        return self.strokes[-2].predicted if len(self.strokes) > 1 else start


@dataclass
class _Search:
    """One search's fixed inputs and its counts."""

    attempt: ActionAttempt
    rest: tuple[GroundAction, ...]
    context: RefinementContext
    rng: np.random.Generator
    support: object
    hidden: HiddenState
    next_index: int
    trusted: frozenset[int] = frozenset()
    """ids of the evaluations the checker already judged (no need to simulate again)."""
    continuations: int = 0
    checked: int = 0
    seeds: int = 0

    @property
    def start(self) -> Scene:
        return self.attempt.start

    @property
    def action(self) -> GroundAction:
        return self.attempt.action

    def judge(self, candidate: PushCandidate, predicted: Scene) -> CandidateEvaluation:
        """Judged from the action's start, whatever scene the stroke starts from."""
        return judge_candidate(candidate, predicted, self.start, self.action, self.rest,
                               self.context, self.support, self.hidden)

    def indexed(self, candidates: list[PushCandidate]) -> list[PushCandidate]:
        """The candidates numbered after every candidate of the attempt so far."""
        out = [dataclasses.replace(c, index=self.next_index + k) for k, c in
               enumerate(candidates)]
        self.next_index += len(out)
        return out


def search_strokes(
    attempt: ActionAttempt, rest: Sequence[GroundAction], context: RefinementContext,
    rng: np.random.Generator, support=None, hidden: HiddenState = NOTHING_HIDDEN,
) -> ActionAttempt:
    """`attempt` with the valid stroke sequences (see the module docstring) when it has no
    valid single push and its action may take several strokes; else `attempt` itself."""
    config = context.config
    most = config.max_strokes
    if attempt.index == 0 and context.first_max_strokes is not None:
        most = min(most, context.first_max_strokes)
    if attempt.ranked or attempt.action.name not in STROKE_ACTIONS or most < 2:
        return attempt
    context.check_time()
    t0 = time.perf_counter()
    physics = context.checker is None or attempt.checked >= len(attempt.evaluations)
    search = _Search(attempt, tuple(rest), context, rng, support, hidden,
                     next_index=len(attempt.evaluations),
                     trusted=frozenset(map(id, attempt.evaluations)) if physics else frozenset())
    firsts = _first_strokes(search)
    prefixes = _seeds(search, [_Prefix((e,)) for e in firsts], config.stroke_seeds)
    prefixes = _checked_seeds(search, prefixes)
    prefixes = _standing_in_drawn_scenes(search, prefixes)
    sequences, misses = _continue(search, prefixes, config.samples_per_action)
    if not sequences and most >= 3 and misses:
        seeds = _checked_seeds(search, _seeds(search, misses, max(1, config.stroke_seeds // 2)))
        sequences, _ = _continue(search, seeds, max(1, config.samples_per_action // 2))
    sequences.sort(key=lambda s: (s.cost, s.first.candidate.index))
    elapsed = time.perf_counter() - t0
    evidence = StrokeSearch(len(firsts), search.seeds, search.continuations, search.checked,
                            elapsed)
    return dataclasses.replace(attempt, sequences=tuple(sequences), stroke_search=evidence,
                               time_s=attempt.time_s + elapsed)


def _first_strokes(search: _Search) -> list[CandidateEvaluation]:
    """The attempt's near misses and the detours that lead on."""
    config = search.context.config
    near = [e for e in search.attempt.evaluations
            if e.rejection is Rejection.EFFECTS and not e.in_drawn_scene]
    detours = search.indexed(sample_detours(search.start, search.attempt.moved, search.rng,
                                            max(1, config.samples_per_action // DETOUR_SHARE),
                                            0, config.sampling))
    detours = reachable(config, detours, search.start)  # no arm could: not worth predicting
    predicted = search.context.effects.predict(search.start, [c.push for c in detours]) \
        if detours else []
    judged = [search.judge(c, p) for c, p in zip(detours, predicted, strict=True)]
    return near + [e for e in judged if e.rejection is Rejection.EFFECTS]


def _blocked(search: _Search, scene: Scene) -> bool:
    """Whether the straight way of the pushed object to the region (push-to-side) meets
    another object in `scene`."""
    bound = bind(search.action)
    if bound.refinement is not Refinement.INTO_REGION:
        return False
    names = {obj.name.lower(): obj.name for obj in scene.objects}
    target = scene.object(search.attempt.moved)
    reference = scene.object(names.get(bound.reference, bound.reference))
    path = push_path(target, reference, bound.side, search.context.config.grounding)
    return any(path.intersects(obj.footprint().buffer(-0.002)) for obj in scene.objects
               if obj.name != target.name)


def _seeds(search: _Search, prefixes: list[_Prefix], count: int) -> list[_Prefix]:
    """Up to `count` prefixes, diverse in where they leave the pushed object: a clear way
    to the region first, then the cheapest."""
    moved, diversity = search.attempt.moved, search.context.config.diversity_m
    ranked = sorted(prefixes, key=lambda p: (_blocked(search, p.scene), p.strokes[-1].cost,
                                             p.strokes[-1].candidate.index))
    chosen: list[_Prefix] = []
    for prefix in ranked:
        where = prefix.scene.object(moved).pose.position_m[:2]
        if all(np.linalg.norm(where - c.scene.object(moved).pose.position_m[:2]) >= diversity
               for c in chosen):
            chosen.append(prefix)
        if len(chosen) == count:
            break
    return chosen


def _checked_seeds(search: _Search, prefixes: list[_Prefix]) -> list[_Prefix]:
    """With a checker: each prefix's last stroke simulated again, kept if it still only
    misses the effect (the simulated outcome replaces the model's)."""
    checker = search.context.checker
    todo = [p for p in prefixes if id(p.strokes[-1]) not in search.trusted]
    if checker is None or not todo:
        return prefixes
    search.context.check_time()
    starts = [p.before_last(search.start) for p in todo]
    pushes = [p.strokes[-1].candidate.push for p in todo]
    search.checked += len(pushes)
    again = {id(p): search.judge(p.strokes[-1].candidate, scene)
             for p, scene in zip(todo, predict_each(checker, starts, pushes), strict=True)}
    kept = []
    for prefix in prefixes:
        last = again.get(id(prefix), prefix.strokes[-1])
        if last.rejection is Rejection.EFFECTS:
            kept.append(_Prefix(prefix.strokes[:-1] + (last,)))
    return kept


def _standing_in_drawn_scenes(search: _Search, prefixes: list[_Prefix]) -> list[_Prefix]:
    """The first strokes that topple nothing in the scenes drawn from the perception's
    uncertainty, when the action starts from the scene they were drawn around (judged by
    physics: the checker, else the effect model)."""
    context = search.context
    if not context.drawn_scenes or search.start is not context.drawn_from or not prefixes:
        return prefixes
    physics: EffectModel = context.checker or context.effects
    kept = list(prefixes)
    for drawn in context.drawn_scenes:
        if not kept:
            break
        context.check_time()
        outcomes = physics.predict(drawn, [p.strokes[0].candidate.push for p in kept])
        search.checked += len(kept)
        kept = [p for p, scene in zip(kept, outcomes, strict=True)
                if judge_candidate(p.strokes[0].candidate, scene, drawn, search.action,
                                   search.rest, context, search.support, search.hidden,
                                   final=False).valid]
    return kept


def _continue(search: _Search, prefixes: list[_Prefix], budget: int
              ) -> tuple[list[StrokeSequence], list[_Prefix]]:
    """One more stroke after each prefix: the valid sequences, and the longer prefixes
    whose new stroke only missed the effect."""
    if not prefixes:
        return [], []
    context, config = search.context, search.context.config
    context.check_time()
    search.seeds += len(prefixes)
    per = max(1, budget // len(prefixes))
    owners: list[_Prefix] = []
    candidates: list[PushCandidate] = []
    for prefix in prefixes:
        names = {obj.name.lower(): obj.name for obj in prefix.scene.objects}
        sampled = reachable(config, sample_candidates(
            search.action, prefix.scene, names, search.rng, per, config.grounding,
            config.sampling), prefix.scene)
        candidates += search.indexed(sampled)
        owners += [prefix] * len(sampled)
    search.continuations += len(candidates)
    predicted = predict_each(context.effects, [o.scene for o in owners],
                             [c.push for c in candidates])
    judged = [search.judge(c, p) for c, p in zip(candidates, predicted, strict=True)]
    if context.checker is not None and config.check_top_k > 0:
        judged = _checked(search, owners, judged)
    sequences = [StrokeSequence(o.strokes + (e,), e.cost + config.travel_weight * o.travel_m)
                 for o, e in zip(owners, judged, strict=True) if e.valid]
    misses = [_Prefix(o.strokes + (e,)) for o, e in zip(owners, judged, strict=True)
              if e.rejection is Rejection.EFFECTS]
    return sequences, misses


def _checked(search: _Search, owners: list[_Prefix], judged: list[CandidateEvaluation]
             ) -> list[CandidateEvaluation]:
    """The checker's verdicts on the model's valid further strokes, cheapest first,
    `check_top_k` at a time until `check_enough` stay valid (the others become UNCHECKED);
    when none does, on `check_top_k * check_rounds` of all of them."""
    config, checker = search.context.config, search.context.checker
    out = list(judged)
    valid = sorted((k for k, e in enumerate(judged) if e.valid),
                   key=lambda k: (judged[k].cost + config.travel_weight * owners[k].travel_m, k))
    survived, done = 0, 0
    for round_index in range(config.check_rounds):
        chunk = valid[round_index * config.check_top_k:(round_index + 1) * config.check_top_k]
        if not chunk or survived >= config.check_enough:
            break
        survived += sum(e.valid for e in _simulate(search, owners, out, chunk, checker))
        done += len(chunk)
    for k in valid[done:]:
        out[k] = dataclasses.replace(out[k], rejection=Rejection.UNCHECKED,
                                     detail="valid by the effect model, not simulated")
    if not survived:  # the model found nothing physics agrees with: physics decides a few
        seen = set(valid[:done])
        spread = [k for k in _round_robin(owners) if k not in seen]
        _simulate(search, owners, out, spread[:config.check_top_k * config.check_rounds],
                  checker)
    return out


def _simulate(search: _Search, owners: list[_Prefix], out: list[CandidateEvaluation],
              chosen: list[int], checker: EffectModel) -> list[CandidateEvaluation]:
    """Re-judges `out[k]` for k in `chosen` by the checker's outcomes, in place."""
    if not chosen:
        return []
    search.context.check_time()
    scenes = predict_each(checker, [owners[k].scene for k in chosen],
                          [out[k].candidate.push for k in chosen])
    search.checked += len(chosen)
    again = [search.judge(out[k].candidate, scene) for k, scene in
             zip(chosen, scenes, strict=True)]
    for k, evaluation in zip(chosen, again, strict=True):
        out[k] = evaluation
    return again


def _round_robin(owners: list[_Prefix]) -> list[int]:
    """Indices of the further strokes, taking one of each prefix in turn."""
    groups: dict[int, list[int]] = {}
    for k, owner in enumerate(owners):
        groups.setdefault(id(owner), []).append(k)
    columns = list(groups.values())
    return [column[i] for i in range(max(map(len, columns), default=0)) for column in columns
            if i < len(column)]
