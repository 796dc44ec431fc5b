"""Pushes in several strokes (planner.refinement.push_strokes, planner.execution.stroke_following):
one symbolic push realised by straight strokes in a row when no single straight push can do it."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from perception.pose import Pose
from perception.rotations import quat_from_yaw
from perception.scene import Scene
from planner.abstraction.grounding import NOTHING_HIDDEN, ground_scene
from planner.execution.stroke_following import (
    MAX_STROKES_PER_ACTION,
    STROKE_TOLERANCE_M,
    after_stroke,
    next_stroke_context,
)
from planner.pddl.symbolic import GroundAction
from planner.refinement.plan_refinement import RefinementStatus, Rejection, refine_plan
from tests.planner.test_refinement import DOMAIN, TABLE, KinematicEffects, box, context

FIXTURE = Path(__file__).parent / "scenarios" / "l-shaped-push.yaml"
GOAL = "(on-side crate wide_box right)"
PUSH = GroundAction("push-to-side", ("crate", "wide_box", "right"))


def behind_the_wide_box() -> Scene:
    """The crate (12 cm) stands just behind the wide box (8 x 16 cm). region(wide_box,
    right) spans the wide box's depth and 5 cm more each way, so the crate, 6 cm half
    wide, ends there overlapping the wide box's depth by 2 cm or more: every straight way
    from behind sweeps the wide box's rear corner. Sideways first, then forward, is free."""
    return Scene(TABLE, (box("wide_box", 0.55, 0.0, (0.08, 0.16, 0.06)),
                         box("crate", 0.655, 0.0, (0.12, 0.12, 0.06))))


def _refined(max_strokes: int, samples: int = 64):
    ctx = context(KinematicEffects(), GOAL, samples_per_action=samples, max_strokes=max_strokes)
    return refine_plan([PUSH], behind_the_wide_box(), ctx, np.random.default_rng(0)), ctx


def test_no_single_straight_push_reaches_the_region_from_behind() -> None:
    result, _ = _refined(max_strokes=1, samples=256)
    assert result.status is RefinementStatus.REFINEMENT_FAILED
    attempt = result.failing_attempt
    assert attempt.valid_count == 0 and not attempt.sequences and attempt.stroke_search is None
    # the pushes that reach the region shove the wide box; the others fall short of it
    assert set(attempt.rejection_counts()) <= {Rejection.DISTURBS.value, Rejection.EFFECTS.value}
    assert attempt.blamed_counts().get("wide_box", 0) > 0


def test_an_l_shaped_pair_of_strokes_reaches_the_region() -> None:
    result, _ = _refined(max_strokes=2)
    assert result.status is RefinementStatus.SOLVED, result.events
    (refined,) = result.actions
    first, second = refined.strokes
    assert refined.chosen is first and refined.stroke_count == 2
    assert refined.predicted is second.predicted
    start = behind_the_wide_box()
    # the first stroke leads on: it misses the effect, moves and topples nothing else
    assert first.rejection is Rejection.EFFECTS
    assert ("on-side", "crate", "wide_box", "right") not in ground_scene(first.predicted,
                                                                          DOMAIN).facts
    wide = start.object("wide_box").pose.position_m
    assert np.allclose(first.predicted.object("wide_box").pose.position_m, wide)
    # the second stroke is predicted from where the first leaves the objects, and is valid
    (again,) = KinematicEffects().predict(first.predicted, [second.candidate.push])
    assert np.allclose(again.object("crate").pose.position_m,
                       second.predicted.object("crate").pose.position_m)
    assert second.valid
    assert ("on-side", "crate", "wide_box", "right") in ground_scene(second.predicted,
                                                                      DOMAIN).facts
    assert np.allclose(second.predicted.object("wide_box").pose.position_m, wide)
    # an L: the strokes turn by more than 45°
    d1, d2 = (np.asarray(s.candidate.push.direction[:2]) for s in (first, second))
    assert d1 @ d2 < np.cos(np.radians(45))
    # the chosen sequence is the cheapest valid one, and the evidence is kept
    attempt = refined.attempt
    assert attempt.sequences[0].strokes == refined.strokes
    assert [s.cost for s in attempt.sequences] == sorted(s.cost for s in attempt.sequences)
    assert attempt.stroke_search.seeds >= 1 and attempt.stroke_search.continuations >= 1
    assert "sequence of 2 strokes" in result.events[0]
    assert refined.next_best()[0] is first  # what the robot tries first
    assert len({id(e) for e in refined.next_best()}) == len(refined.next_best())


def test_strokes_are_searched_only_when_no_single_push_is_valid() -> None:
    beside = Scene(TABLE, (box("wide_box", 0.55, 0.0, (0.08, 0.16, 0.06)),
                           box("crate", 0.55, 0.45, (0.12, 0.12, 0.06))))
    ctx = context(KinematicEffects(), "(on-side crate wide_box left)", samples_per_action=32,
                  max_strokes=3)
    result = refine_plan([GroundAction("push-to-side", ("crate", "wide_box", "left"))], beside,
                         ctx, np.random.default_rng(0))
    assert result.status is RefinementStatus.SOLVED
    (refined,) = result.actions
    assert refined.strokes == () and refined.attempt.stroke_search is None
    assert refined.stroke_count == 1 and refined.predicted is refined.chosen.predicted


def test_an_action_the_robot_refused_straight_is_refined_in_strokes() -> None:
    """Where single straight pushes are valid but the robot refused the best of them, the
    action is refined again in strokes only: its straight candidates are REFUSED, and a
    sequence of strokes realises it."""
    beside = Scene(TABLE, (box("wide_box", 0.55, 0.0, (0.08, 0.16, 0.06)),
                           box("crate", 0.55, 0.45, (0.12, 0.12, 0.06))))
    action = GroundAction("push-to-side", ("crate", "wide_box", "left"))
    ctx = context(KinematicEffects(), "(on-side crate wide_box left)", samples_per_action=64,
                  max_strokes=2)
    straight = refine_plan([action], beside, ctx, np.random.default_rng(0))
    assert straight.status is RefinementStatus.SOLVED and straight.actions[0].stroke_count == 1
    refused = dataclasses.replace(ctx, first_straight_refused=True)
    result = refine_plan([action], beside, refused, np.random.default_rng(0))
    assert result.status is RefinementStatus.SOLVED, result.events
    (refined,) = result.actions
    assert refined.stroke_count == 2
    singles = [e for e in refined.attempt.evaluations if e.rejection is Rejection.REFUSED]
    assert len(singles) == straight.actions[0].attempt.valid_count


def test_the_executive_does_a_refused_straight_push_in_strokes_instead() -> None:
    """`ActionOutcomes.in_strokes_instead`: a refused single-stroke push is refined again in
    strokes (a round "strokes after refusal", the refusal noted); a refused stroke is
    not."""
    from types import SimpleNamespace

    from planner.execution.action_outcomes import ActionOutcomes
    from planner.execution.run_records import STROKES_INSTEAD, ActionRefused
    from planner.refinement.plan_refinement import plan_and_refine

    beside = Scene(TABLE, (box("wide_box", 0.55, 0.0, (0.08, 0.16, 0.06)),
                           box("crate", 0.55, 0.45, (0.12, 0.12, 0.06))))
    ctx = context(KinematicEffects(), "(on-side crate wide_box left)", samples_per_action=64,
                  max_strokes=2)
    task = plan_and_refine(ctx, beside, np.random.default_rng(0))
    (straight,) = task.refinement.actions
    assert straight.stroke_count == 1
    perception = SimpleNamespace(scene=beside, support=None)
    run = SimpleNamespace(context=ctx, refining_from=lambda _: ctx, hidden=NOTHING_HIDDEN,
                          planning_rng=np.random.default_rng(1), rounds=[], refusals=[],
                          executions=[])
    refused = ActionRefused("no arm can do it", (frozenset(), frozenset()))
    again = ActionOutcomes.in_strokes_instead(run, task, straight, refused, perception,
                                              list(task.plan), 0)
    assert again is not None and again.refinement.actions[0].stroke_count == 2
    assert [r.kind for r in run.rounds] == ["strokes after refusal"]
    assert run.refusals == [(0, f"no arm can do it; {STROKES_INSTEAD}")]
    # once strokes are planned, a refusal of the stroke is not turned into strokes again
    (first,) = again.refinement.actions[:1]
    assert ActionOutcomes.in_strokes_instead(run, again, first, refused, perception,
                                             list(again.plan), 0) is None


def test_the_executive_refines_the_next_stroke_only_after_a_stroke_that_went_as_predicted() -> None:
    result, ctx = _refined(max_strokes=2)
    (refined,) = result.actions
    expected = refined.chosen.predicted
    crate = expected.object("crate").pose

    def seen(dx: float = 0.0, wide_dx: float = 0.0) -> Scene:
        wide = expected.object("wide_box").pose
        return expected.with_poses({
            "crate": Pose(crate.position_m + [dx, 0, 0], crate.quat_wxyz),
            "wide_box": Pose(wide.position_m + [wide_dx, 0, 0], wide.quat_wxyz)})

    verdict = after_stroke(refined, True, expected, seen(0.03), False, 1, 2, ctx)
    assert verdict.go_on and verdict.text.startswith("stroke 1 of 2: the effects do not hold")
    for why in (after_stroke(refined, True, expected, seen(0.10), False, 1, 2, ctx),
                after_stroke(refined, True, expected, seen(wide_dx=0.05), False, 1, 2, ctx),
                after_stroke(refined, False, expected, seen(), False, 1, 2, ctx),
                after_stroke(refined, True, expected, seen(), False,
                             MAX_STROKES_PER_ACTION, MAX_STROKES_PER_ACTION + 1, ctx)):
        assert not why.go_on and why.text.endswith("replanning from what was seen")
    # the effects already hold, or the action was one push: the usual rules decide
    assert after_stroke(refined, True, expected, seen(), True, 1, 2, ctx) is None
    single = dataclasses.replace(refined, strokes=())
    assert after_stroke(single, True, expected, seen(0.10), False, 1, 1, ctx) is None
    # after two strokes of three, the action may take one more at most
    limited = next_stroke_context(ctx, 2)
    again = refine_plan([PUSH], behind_the_wide_box(), limited, np.random.default_rng(0))
    assert again.status is RefinementStatus.REFINEMENT_FAILED
    assert again.failing_attempt.stroke_search is None


def test_the_planned_next_stroke_is_judged_from_where_the_first_left_its_object() -> None:
    """After stroke 1 the planned stroke 2, moved with the crate to where it was seen, is
    among the candidates of the action's next refinement: with one fresh sample each, 20
    refinements all find a push that reaches the region; without the plan's own
    continuation some find none."""
    result, ctx = _refined(max_strokes=2)
    (refined,) = result.actions
    first, second = refined.strokes
    crate = first.predicted.object("crate").pose
    shift = np.array([0.01, -0.01, 0.0])
    seen = first.predicted.with_poses({"crate": Pose(crate.position_m + shift, crate.quat_wxyz)})
    one = dataclasses.replace(ctx, config=dataclasses.replace(
        ctx.config, samples_per_action=1, second_round=False, max_strokes=1))
    following = next_stroke_context(one, 1, refined, seen)
    planned = following.first_planned
    assert np.allclose(planned.push.end_m, second.candidate.push.end_m + shift)
    assert np.allclose(planned.push.direction, second.candidate.push.direction)
    assert next_stroke_context(one, 1).first_planned is None

    def solved(context) -> int:
        return sum(refine_plan([PUSH], seen, context, np.random.default_rng(seed)).status
                   is RefinementStatus.SOLVED for seed in range(20))

    assert solved(following) == 20 > solved(next_stroke_context(one, 1))
    again = refine_plan([PUSH], seen, following, np.random.default_rng(0))
    (evaluation,) = [e for e in again.actions[0].attempt.evaluations
                     if np.array_equal(e.candidate.push.end_m, planned.push.end_m)]
    assert evaluation.valid and ("on-side", "crate", "wide_box", "right") in ground_scene(
        evaluation.predicted, DOMAIN).facts


def test_a_dry_run_of_a_first_stroke_must_leave_its_object_where_the_stroke_leads() -> None:
    """A stroke that leads on is judged by nothing falling or being disturbed; its dry run
    must also leave the pushed object within `STROKE_TOLERANCE_M` of the stroke's
    prediction (random task 009: an arm that stopped 35 cm short left the box where it
    was, and the stroke was made)."""
    from planner.execution.action_execution import _stroke_strayed

    result, _ = _refined(max_strokes=2)
    first = result.actions[0].strokes[0]
    crate = first.predicted.object("crate").pose

    def dry(dx: float) -> Scene:
        return first.predicted.with_poses({"crate": Pose(crate.position_m + [dx, 0, 0],
                                                         crate.quat_wxyz)})

    assert _stroke_strayed(first, dry(0.03)) is None
    assert _stroke_strayed(first, dry(-0.9 * STROKE_TOLERANCE_M)) is None
    strayed = _stroke_strayed(first, dry(0.10))
    assert not strayed.valid and strayed.rejection is Rejection.EFFECTS
    assert strayed.detail == "crate ends 10.0 cm from where the stroke should leave it"
    assert strayed.candidate is first.candidate
    still = behind_the_wide_box()  # the arm did nothing: the crate stands where it stood
    assert _stroke_strayed(first, still) is not None


def test_the_learned_model_predicts_pushes_from_several_scenes_in_one_batch() -> None:
    from planner.refinement.effect_models import LearnedEffects, predict_each
    from planner.refinement.push_sampling import sample_candidates

    model = LearnedEffects()
    start = behind_the_wide_box()
    names = {o.name: o.name for o in start.objects}
    moved = start.with_poses({"crate": Pose([0.66, -0.20, 0.88], quat_from_yaw(0.2))})
    pushes = [c.push for c in sample_candidates(PUSH, start, names, np.random.default_rng(0), 3)]
    pushes += [c.push for c in sample_candidates(PUSH, moved, names, np.random.default_rng(1), 3)]
    scenes = [start] * 3 + [moved] * 3
    batched = predict_each(model, scenes, pushes)
    one_by_one = model.predict(start, pushes[:3]) + model.predict(moved, pushes[3:])
    for a, b in zip(batched, one_by_one, strict=True):
        for name in names:
            assert a.object(name).pose.position_m == pytest.approx(
                b.object(name).pose.position_m, abs=1e-5)


@pytest.mark.slow
def test_a_run_pushes_the_large_box_around_the_small_box_in_two_strokes(tmp_path: Path) -> None:
    """The robot's own arms, the learned model with MuJoCo checking, the oracle's geometry
    (the fixture's perception.mode): the first stroke, a look, the action refined again
    from what was seen, the second stroke; the scorer judges (~40 s on 2 cores)."""
    from planner.commands.run import _summary
    from planner.execution.executive import RunOptions, run_scenario
    from planner.reporting.report import write_report
    from planner.scenario.loading import load_scenario

    result = run_scenario(load_scenario(FIXTURE), RunOptions(seed=0))
    assert result.succeeded and result.score.goal_holds, result.reason
    action = GroundAction("push-to-side", ("large_box", "small_box", "right"))
    assert [x.action for x in result.executions] == [action, action]
    assert {x.execution.executor for x in result.executions} == {"robot"}
    assert [(x.stroke, x.strokes_planned) for x in result.executions] == [(1, 2), (2, 2)]
    assert result.replans == 0 and [r.kind for r in result.rounds] == ["plan", "next stroke"]
    first = result.executions[0]
    assert len(first.refined.strokes) == 2 and first.refined.attempt.valid_count == 0
    assert not first.effects.adds_hold  # by plan: the first stroke leads on
    assert any("(stroke 1 of 2)" in line and "no single straight push was valid" in line
               for line in _summary(result))
    files = write_report(result, tmp_path)
    data = json.loads(files.json_path.read_text())
    entry = data["executions"][0]
    assert (entry["stroke"], entry["strokes_planned"]) == (1, 2)
    assert len(entry["planned_strokes"]) == 2
    assert entry["why_strokes"]["single_push_valid"] == 0
    assert sum(entry["why_strokes"]["single_push_rejections"].values()) == \
        entry["why_strokes"]["single_push_candidates"]
    assert entry["refinement"]["stroke_sequences"]
    html = files.html_path.read_text()
    assert "(stroke 1 of 2)" in html and "(stroke 2 of 2)" in html
    assert "no single straight push was valid" in html
