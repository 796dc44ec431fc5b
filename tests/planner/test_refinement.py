"""Refinement of symbolic plans into pushes (planner.refinement.plan_refinement, thesis Algorithm
6), the effect models, bans and the ground planning problem."""

import dataclasses

import numpy as np
import pytest
import shapely

from perception.errors import InputError
from perception.pose import Pose
from perception.primitives import Box
from perception.rotations import quat_from_yaw
from perception.scene import Scene, SceneObject, Table
from planner.abstraction.grounding import check_effects, ground_scene
from planner.pddl.domain import Domain
from planner.pddl.files import DOMAINS_DIR
from planner.pddl.symbolic import GroundAction
from planner.refinement.effect_models import EffectModel, LearnedEffects, SimulatedEffects
from planner.refinement.plan_refinement import (
    RefinementConfig,
    RefinementContext,
    RefinementStatus,
    Rejection,
    plan_and_refine,
    refine_plan,
)
from planner.refinement.push_sampling import UnsupportedAction, extent_behind_m, sample_candidates
from prediction.push import PushAction

DOMAIN_PATH = DOMAINS_DIR / "push-planning.pddl"
DOMAIN = Domain.from_file(DOMAIN_PATH)
TABLE = Table((1.2, 1.6, 0.04), 0.85, (0.75, 0.0))
MSF = GroundAction("make-side-free", ("sponge", "small_box", "right"))
PTS_RIGHT = GroundAction("push-to-side", ("large_box", "small_box", "right"))


def box(name, x, y, size=(0.08, 0.06, 0.06), yaw=0.0, mass=0.2) -> SceneObject:
    return SceneObject(name, Box(tuple(size)),
                       Pose([x, y, TABLE.top_z_m + size[2] / 2], quat_from_yaw(yaw)), mass)


class KinematicEffects:
    """A test effect model: the pushed object (the one nearest the push line behind e)
    slides along d until its rear face is at e; every object its swept footprint meets is
    carried along by the same displacement. No physics, fully predictable."""

    name = "kinematic"

    def predict(self, scene: Scene, pushes) -> list[Scene]:
        return [self._one(scene, push) for push in pushes]

    def _one(self, scene: Scene, push: PushAction) -> Scene:
        d, e = np.asarray(push.direction[:2]), np.asarray(push.end_m[:2])
        lateral = np.array([-d[1], d[0]])

        def offset(obj):
            c = obj.pose.position_m[:2]
            return abs((c - e) @ lateral), (c - e) @ d

        behind = [o for o in scene.objects if offset(o)[1] < 0.05 and offset(o)[0] < 0.08]
        if not behind:
            return scene
        target = min(behind, key=lambda o: offset(o)[0])
        c = target.pose.position_m[:2]
        travel = max(0.0, (e - c) @ d + extent_behind_m(target, d))
        shift = np.array([*(d * travel), 0.0])
        footprint = target.footprint()
        swept = shapely.convex_hull(shapely.union(
            footprint, shapely.affinity.translate(footprint, *shift[:2])))
        moved = {target.name}
        for other in scene.objects:
            if other.name != target.name and swept.intersects(other.footprint().buffer(-0.002)):
                moved.add(other.name)
        return scene.with_poses({
            o.name: Pose(o.pose.position_m + shift, o.pose.quat_wxyz)
            for o in scene.objects if o.name in moved})


def context(effects, goal="(on-side large_box small_box right)", **config) -> RefinementContext:
    defaults = {"samples_per_action": 48, "second_round": False}
    return RefinementContext.create(DOMAIN_PATH, goal, effects,
                                    RefinementConfig(**(defaults | config)))


# --- sampling ------------------------------------------------------------------------------


def test_candidates_are_seeded_and_aimed_at_the_side():
    start = Scene(TABLE, (box("large_box", 0.45, -0.12, (0.20, 0.12, 0.10)),
                          box("small_box", 0.70, 0.0)))
    names = {o.name: o.name for o in start.objects}
    first = sample_candidates(PTS_RIGHT, start, names, np.random.default_rng(3), 32)
    again = sample_candidates(PTS_RIGHT, start, names, np.random.default_rng(3), 32)
    assert [c.push.end_m.tolist() for c in first] == [c.push.end_m.tolist() for c in again]
    goals = np.array([c.goal_xy_m for c in first])
    assert np.all((goals[:, 0] >= 0.61 - 1e-9) & (goals[:, 0] <= 0.79 + 1e-9))
    assert np.all((goals[:, 1] <= -0.03 + 1e-9) & (goals[:, 1] >= -0.28 - 1e-9))
    assert all(c.moved == "large_box" for c in first)


def test_actions_without_a_push_are_unsupported():
    start = Scene(TABLE, (box("a", 0.6, 0.0),))
    with pytest.raises(UnsupportedAction, match="lift"):
        sample_candidates(GroundAction("lift", ("a", "table", "left_hand")), start,
                          {"a": "a"}, np.random.default_rng(0), 4)


# --- refinement on a fixed scene with a fixed seed (MuJoCo physics) ------------------------


SPONGE_SCENE = Scene(TABLE, (
    box("small_box", 0.68, 0.02, (0.08, 0.06, 0.06), mass=0.15),
    box("sponge", 0.68, -0.13, (0.09, 0.06, 0.03), yaw=-0.2, mass=0.02),
))


def test_refinement_chooses_a_valid_push_with_physics():
    goal = "(free small_box right)"
    result = refine_plan([MSF], SPONGE_SCENE, context(SimulatedEffects(), goal,
                                                      samples_per_action=16),
                         np.random.default_rng(0))
    assert result.status is RefinementStatus.SOLVED, result.events
    (refined,) = result.actions
    assert refined.chosen.valid and refined.rank == 0
    attempt = refined.attempt
    assert len(attempt.evaluations) == 16 and attempt.valid_count >= 1
    # the chosen push is the cheapest valid one and its predicted scene shows the effect
    valid = [e for e in attempt.evaluations if e.valid]
    assert refined.chosen.cost == min(e.cost for e in valid)
    assert check_effects(MSF, DOMAIN, refined.predicted).holds
    assert refined.predicted.object("small_box").pose.position_m[:2] == pytest.approx(
        SPONGE_SCENE.object("small_box").pose.position_m[:2], abs=0.03)
    # same seed, same choice
    again = refine_plan([MSF], SPONGE_SCENE, context(SimulatedEffects(), goal,
                                                     samples_per_action=16),
                        np.random.default_rng(0))
    assert again.actions[0].chosen.candidate.index == refined.chosen.candidate.index


class _StuckBehind(KinematicEffects):
    """Kinematic, except that pushes towards -y (away from small_box, the cheapest) leave the
    sponge where it is: a checker that disagrees with the model on the best candidates."""

    name = "stuck"

    def predict(self, scene, pushes, held=()):
        return [scene if push.direction[1] < -0.5 else self._one(scene, push)
                for push in pushes]


def test_checker_verdicts_replace_the_models_on_the_best_candidates():
    goal = "(free small_box right)"
    plain = context(KinematicEffects(), goal, samples_per_action=32)
    checked = dataclasses.replace(plain, checker=_StuckBehind(),
                                  config=dataclasses.replace(plain.config, check_top_k=4))
    from planner.refinement.plan_refinement import evaluate_action

    model_only = evaluate_action(0, [MSF], SPONGE_SCENE, plain, np.random.default_rng(0))
    attempt = evaluate_action(0, [MSF], SPONGE_SCENE, checked, np.random.default_rng(0))
    assert model_only.checked == 0 and model_only.valid_count > 4
    assert 4 <= attempt.checked <= 16 and attempt.checked % 4 == 0
    valid = [attempt.evaluations[i] for i in attempt.ranked]
    assert valid and len(valid) <= attempt.checked
    assert all(e.candidate.push.direction[1] >= -0.5 for e in valid)  # the checker's verdict
    unchecked = [e for e in attempt.evaluations if e.rejection is Rejection.UNCHECKED]
    assert len(unchecked) == model_only.valid_count - attempt.checked
    assert "checked in simulation" in attempt.summary()


def test_when_the_model_finds_nothing_the_checker_judges_every_candidate():
    class NoMotion:
        name = "no-motion"

        def predict(self, scene, pushes, held=()):
            return [scene for _ in pushes]

    plain = context(NoMotion(), "(free small_box right)", samples_per_action=16)
    checked = dataclasses.replace(plain, checker=KinematicEffects())
    from planner.refinement.plan_refinement import evaluate_action

    assert evaluate_action(0, [MSF], SPONGE_SCENE, plain, np.random.default_rng(0)).ranked == ()
    attempt = evaluate_action(0, [MSF], SPONGE_SCENE, checked, np.random.default_rng(0))
    assert attempt.ranked and attempt.checked == len(attempt.evaluations) == 16


def test_effect_models_follow_the_protocol():
    assert isinstance(SimulatedEffects(), EffectModel)
    assert isinstance(KinematicEffects(), EffectModel)

    class Predictor:
        """Predicts no motion."""

        def predict_poses_from(self, positions, quats, sizes, directions, ends):
            assert positions.shape[:2] == (len(directions), len(sizes))
            return positions, quats

    learned = LearnedEffects(Predictor())
    assert isinstance(learned, EffectModel)
    push = PushAction([1, 0, 0], [0.6, -0.13, 0.9])
    predicted = learned.predict(SPONGE_SCENE, [push, push])
    assert [scene.names for scene in predicted] == [SPONGE_SCENE.names] * 2


def test_learned_effects_without_weights_is_bad_input(tmp_path):
    with pytest.raises(InputError, match="learned"):
        LearnedEffects(model_path=tmp_path / "missing.pt")


# --- backtracking --------------------------------------------------------------------------


# large_box stands in front of small_box's right side; the sponge occupies that side. The
# cheapest way to clear it (shortest push) is towards the robot, into large_box's way.
BLOCKING_SCENE = Scene(TABLE, (
    box("large_box", 0.30, -0.12, (0.20, 0.12, 0.10)),
    box("small_box", 0.70, 0.0),
    box("sponge", 0.66, -0.08, (0.09, 0.06, 0.03)),
))


def test_backtracking_when_the_first_push_blocks_the_second():
    # without the corridor lookahead, which would avoid the block in the first place, and
    # with one stroke per action (an L-shaped push of large_box around the sponge would
    # need no backtracking, planner.refinement.push_strokes)
    ctx = context(KinematicEffects(), travel_weight=1.0, robustness_weight=0.0,
                  diversity_m=0.15, max_backtracks=4, corridor_weight=0.0, max_strokes=1)
    result = refine_plan([MSF, PTS_RIGHT], BLOCKING_SCENE, ctx, np.random.default_rng(1))
    assert result.status is RefinementStatus.SOLVED, result.events
    assert result.backtracks >= 1
    assert any(event.startswith("backtracking") for event in result.events)
    first, second = result.actions
    assert first.rank > 0  # not the best sponge push: that one blocks large_box
    # the kept sponge push leaves large_box's way clear, and the goal holds at the end
    assert second.chosen.predicted.object("sponge").pose.position_m[:2] == pytest.approx(
        first.predicted.object("sponge").pose.position_m[:2], abs=1e-6)
    state = ground_scene(second.predicted, DOMAIN)
    assert ("on-side", "large_box", "small_box", "right") in state.facts


def test_without_backtracking_the_blocked_second_push_fails():
    ctx = context(KinematicEffects(), travel_weight=1.0, robustness_weight=0.0,
                  diversity_m=0.15, max_backtracks=0, corridor_weight=0.0, max_strokes=1)
    result = refine_plan([MSF, PTS_RIGHT], BLOCKING_SCENE, ctx, np.random.default_rng(1))
    assert result.status is RefinementStatus.REFINEMENT_FAILED
    assert result.failed_at == 1
    blamed = result.failing_attempt.blamed_counts()
    assert blamed.get("sponge", 0) > 0
    assert result.failing_attempt.rejection_counts().get(Rejection.DISTURBS.value, 0) > 0


def test_the_corridor_lookahead_clears_the_sponge_out_of_the_way_at_once():
    ctx = context(KinematicEffects(), travel_weight=1.0, robustness_weight=0.0,
                  diversity_m=0.15, max_backtracks=0)
    result = refine_plan([MSF, PTS_RIGHT], BLOCKING_SCENE, ctx, np.random.default_rng(1))
    assert result.status is RefinementStatus.SOLVED, result.events
    assert result.backtracks == 0


# --- replanning with a forbidden action ----------------------------------------------------


# The thesis's scene: large_box left of small_box, the sponge on its right. A straight push
# from the left to the right side runs through small_box, so the planner's first plan
# cannot be refined; forbidding that push where it failed leads to the thesis's detour.
THESIS_SCENE = Scene(TABLE, (
    box("large_box", 0.70, 0.22, (0.20, 0.12, 0.10)),
    box("small_box", 0.70, 0.0),
    box("sponge", 0.70, -0.10, (0.09, 0.06, 0.03)),
))


def test_replanning_forbids_the_failing_action_and_keeps_the_refined_prefix():
    ctx = context(KinematicEffects(), samples_per_action=64, max_replans=3)
    result = plan_and_refine(ctx, THESIS_SCENE, np.random.default_rng(0))
    assert result.status is RefinementStatus.SOLVED, result.reason
    assert result.replans >= 1
    assert result.episodes[0].plan == (MSF, PTS_RIGHT)
    assert result.bans[0].action == PTS_RIGHT
    assert result.plan[0] == MSF  # make-side-free first, as in the thesis
    assert result.plan[-1] == PTS_RIGHT and len(result.plan) == 3
    via = result.plan[1]
    assert via.name == "push-to-side" and via.args[:2] == ("large_box", "small_box")
    final = result.refinement.actions[-1].predicted
    assert ("on-side", "large_box", "small_box", "right") in ground_scene(final, DOMAIN).facts
    assert [a.index for a in result.refinement.actions] == [0, 1, 2]


class TopplesInDrawnScenes(KinematicEffects):
    """Kinematic pushes; in the scenes of `drawn` every push also lays small_box on its
    side."""

    name = "topples-in-drawn"

    def __init__(self, drawn: tuple[Scene, ...]) -> None:
        self.drawn = drawn

    def predict(self, scene, pushes):
        predicted = super().predict(scene, pushes)
        if not any(scene is d for d in self.drawn):
            return predicted
        on_side = np.array([np.cos(np.pi / 4), np.sin(np.pi / 4), 0.0, 0.0])
        return [s.with_poses({"small_box": Pose(s.object("small_box").pose.position_m,
                                                on_side)}) for s in predicted]


def test_a_push_that_topples_something_in_a_drawn_scene_is_rejected():
    drawn = (THESIS_SCENE.with_poses({}),)  # the same geometry, drawn "from" the perception
    ctx = dataclasses.replace(context(TopplesInDrawnScenes(drawn), "(free small_box right)"),
                              drawn_from=THESIS_SCENE, drawn_scenes=drawn)
    result = refine_plan([MSF], THESIS_SCENE, ctx, np.random.default_rng(0))
    assert result.status is RefinementStatus.REFINEMENT_FAILED
    evaluations = result.failing_attempt.evaluations
    assert not any(e.valid for e in evaluations)
    fell = [e for e in evaluations if e.rejection is Rejection.FELL]
    assert fell and all("scene 1 of 1 drawn from the perception's uncertainty" in e.detail
                        and e.blamed == ("small_box",) and e.in_drawn_scene for e in fell)
    assert f"{len(fell)} of them valid in the perceived scene but not in one drawn" in \
        result.failing_attempt.summary()
    # the drawn scenes are about the scene they were drawn around, not another start
    elsewhere = dataclasses.replace(ctx, drawn_from=drawn[0])
    assert refine_plan([MSF], THESIS_SCENE, elsewhere,
                       np.random.default_rng(0)).status is RefinementStatus.SOLVED


class TopplesMostInDrawnScenes(TopplesInDrawnScenes):
    """As `TopplesInDrawnScenes`, for about two pushes in three (by their end point)."""

    def predict(self, scene, pushes, held=()):
        toppled = super().predict(scene, pushes)
        return [down if int(push.end_m[0] * 1e4) % 3 != 2 else up for push, up, down in
                zip(pushes, KinematicEffects.predict(self, scene, pushes), toppled,
                    strict=True)]


@pytest.mark.parametrize("checked", [False, True])
def test_only_the_best_valid_pushes_are_tried_in_the_drawn_scenes(checked):
    """Judging the valid candidates in the drawn scenes cheapest first, until
    `check_enough` topple nothing there, ranks first what judging them all ranks first."""
    from planner.refinement.plan_refinement import evaluate_action

    drawn = (SPONGE_SCENE.with_poses({}),)
    effects = TopplesMostInDrawnScenes(drawn)
    attempts = []
    for enough in (2, 10_000):
        ctx = dataclasses.replace(context(effects, "(free small_box right)",
                                          samples_per_action=64, check_enough=enough),
                                  drawn_from=SPONGE_SCENE, drawn_scenes=drawn)
        if checked:  # the checker judges the drawn scenes, behind a model that does not
            ctx = dataclasses.replace(ctx, effects=KinematicEffects(), checker=effects)
        attempts.append(evaluate_action(0, [MSF], SPONGE_SCENE, ctx, np.random.default_rng(0)))
    best, every = attempts
    tried = [e for e in best.evaluations if e.tried_in_drawn_scenes]
    assert best.ranked[:2] == every.ranked[:2] and len(best.ranked) >= 2
    assert any(e.in_drawn_scene for e in tried)  # some of the cheapest fell there
    assert all(best.evaluations[i].tried_in_drawn_scenes for i in best.ranked[:2])
    assert len(tried) < sum(e.tried_in_drawn_scenes for e in every.evaluations)
    # every valid push cheaper than the second best was tried
    second = best.evaluations[best.ranked[1]].cost
    assert all(e.tried_in_drawn_scenes for e in best.evaluations
               if e.valid and e.cost < second)


def test_a_push_that_would_leave_an_object_out_of_the_cameras_view_is_rejected():
    """The head camera does not see the table nearer than about x = 0.36 m; a push that
    ends the large box there leaves the robot blind to it, one that keeps it in view does
    not (tasks-2612 011: the cylinder pushed to x = 0.26 m vanished)."""
    from planner.refinement.candidate_judging import judge_candidate
    from robot.depth_camera import head_camera_over
    from robot.gaze import FollowingGaze

    camera = head_camera_over(TABLE)
    ctx = context(KinematicEffects(), view=FollowingGaze(camera))
    start = THESIS_SCENE
    large = start.object("large_box")
    assert camera.sees_whole(large, 0.95)
    (candidate,) = sample_candidates(PTS_RIGHT, start, {o.name: o.name for o in start.objects},
                                     np.random.default_rng(0), 1)
    for x_m, lost in ((0.30, True), (0.55, False)):
        moved = Pose([x_m, *large.pose.position_m[1:]], large.pose.quat_wxyz)
        predicted = start.with_poses({"large_box": moved})
        assert camera.sees_whole(predicted.object("large_box"), 0.95) is not lost
        verdict = judge_candidate(candidate, predicted, start, PTS_RIGHT, (), ctx)
        assert (verdict.rejection is Rejection.OUT_OF_VIEW) is lost
        if lost:
            assert verdict.detail == "large_box would leave the camera's view"
        without = judge_candidate(candidate, predicted, start, PTS_RIGHT, (),
                                  context(KinematicEffects()))
        assert without.rejection is not Rejection.OUT_OF_VIEW
    # nearer, a corner out of the image but all of its footprint in: perceived well, kept
    near = Pose([0.47, *large.pose.position_m[1:]], large.pose.quat_wxyz)
    predicted = start.with_poses({"large_box": near})
    assert not camera.sees_whole(predicted.object("large_box"), 0.95)
    assert camera.footprint_share_seen([predicted.object("large_box")], 0.95)[0] >= 0.95
    verdict = judge_candidate(candidate, predicted, start, PTS_RIGHT, (), ctx)
    assert verdict.rejection is not Rejection.OUT_OF_VIEW


@pytest.mark.parametrize("robot", ["armar6", "armar3"])
def test_a_push_out_of_the_first_aim_is_kept_where_the_head_can_turn_to_see_it(robot):
    """The pushes the fixed camera loses (the large box near the robot, or far left) stay
    seen by a head that turns with its neck; one that spreads the objects wider than one
    image loses them for a head that looks once (the sponge too), and not for one that
    looks in several views."""
    from planner.refinement.candidate_judging import judge_candidate
    from robot.depth_camera import head_camera_over
    from robot.gaze import FollowingGaze

    camera = head_camera_over(TABLE)
    fixed, once, several = (
        context(KinematicEffects(), view=view, max_look_views=views) for view, views in (
            (FollowingGaze(camera), 3), (FollowingGaze.of_head(robot, camera), 1),
            (FollowingGaze.of_head(robot, camera), 3)))
    start = THESIS_SCENE
    large = start.object("large_box")
    (candidate,) = sample_candidates(PTS_RIGHT, start, {o.name: o.name for o in start.objects},
                                     np.random.default_rng(0), 1)
    for (x_m, y_m), lost_once in (((0.30, 0.22), ""), ((0.70, 0.75), ""),
                                  ((0.35, 0.70), "large_box, sponge")):
        moved = Pose([x_m, y_m, large.pose.position_m[2]], large.pose.quat_wxyz)
        predicted = start.with_poses({"large_box": moved})
        assert judge_candidate(candidate, predicted, start, PTS_RIGHT, (),
                               fixed).detail == "large_box would leave the camera's view"
        verdict = judge_candidate(candidate, predicted, start, PTS_RIGHT, (), once)
        assert (verdict.rejection is Rejection.OUT_OF_VIEW) is bool(lost_once)
        if lost_once:
            assert verdict.detail == f"{lost_once} would leave the camera's view"
        verdict = judge_candidate(candidate, predicted, start, PTS_RIGHT, (), several)
        assert verdict.rejection is not Rejection.OUT_OF_VIEW


def test_refinement_reports_the_action_that_failed():
    # with no way round (no replans), the straight push is reported as action 2
    ctx = context(KinematicEffects(), samples_per_action=32, max_replans=0)
    result = plan_and_refine(ctx, THESIS_SCENE, np.random.default_rng(0))
    assert result.status is RefinementStatus.REFINEMENT_FAILED
    assert result.failed_at == 1 and result.plan[1] == PTS_RIGHT
    assert "action 2" in result.reason


ROBOT_DOMAIN_PATH = DOMAINS_DIR / "robot-actions.pddl"
PILE = Scene(TABLE, (box("base", 0.6, 0.0, (0.12, 0.12, 0.12)),
                     SceneObject("top", Box((0.06, 0.06, 0.06)),
                                 Pose([0.6, 0.0, TABLE.top_z_m + 0.15], quat_from_yaw(0.0)),
                                 0.2)))
PILE_SUPPORT = {("table", "base"): 1.0, ("base", "top"): 1.0}
APART = Scene(TABLE, (box("base", 0.6, 0.15, (0.12, 0.12, 0.12)), box("top", 0.6, -0.15)))
APART_SUPPORT = {("table", "base"): 1.0, ("table", "top"): 1.0}


def test_a_lift_leaves_the_scene_without_the_lifted_object():
    ctx = RefinementContext.create(ROBOT_DOMAIN_PATH, "(lifted top)", KinematicEffects(),
                                   RefinementConfig(samples_per_action=8))
    lift = GroundAction("lift", ("top", "base", "left_hand"))
    result = refine_plan([lift], PILE, ctx, np.random.default_rng(0), PILE_SUPPORT)
    assert result.status is RefinementStatus.SOLVED
    chosen = result.actions[0]
    assert chosen.lift is not None and chosen.attempt is None
    assert chosen.predicted.names == ["base"] and chosen.start.names == ["base", "top"]


def test_the_bottom_of_a_pile_is_lifted_after_what_rests_on_it():
    ctx = RefinementContext.create(ROBOT_DOMAIN_PATH, "(lifted base)", KinematicEffects(),
                                   RefinementConfig(samples_per_action=8))
    result = plan_and_refine(ctx, PILE, np.random.default_rng(0), PILE_SUPPORT)
    assert result.status is RefinementStatus.SOLVED, result.reason
    assert [(a.name, a.args[:2]) for a in result.plan] == [("lift", ("top", "base")),
                                                           ("lift", ("base", "table"))]
    assert result.refinement.actions[-1].predicted.names == []


def _stacked(name: str, z_bottom_m: float, size=(0.06, 0.06, 0.06)) -> SceneObject:
    return SceneObject(name, Box(size), Pose([0.6, 0.0, z_bottom_m + size[2] / 2],
                                             quat_from_yaw(0.0)), 0.2)


STACK_OF_THREE = Scene(TABLE, (box("base", 0.6, 0.0, (0.12, 0.12, 0.12)),
                               _stacked("mid", TABLE.top_z_m + 0.12),
                               _stacked("top", TABLE.top_z_m + 0.18)))
STACK_SUPPORT = {("table", "base"): 1.0, ("base", "mid"): 1.0, ("mid", "top"): 1.0}


def test_with_two_hands_the_bottom_of_three_is_lifted_after_a_hand_over():
    ctx = RefinementContext.create(ROBOT_DOMAIN_PATH, "(lifted base)", KinematicEffects(),
                                   RefinementConfig(samples_per_action=8))
    result = plan_and_refine(ctx, STACK_OF_THREE, np.random.default_rng(0), STACK_SUPPORT)
    assert result.status is RefinementStatus.SOLVED, result.reason
    names = [a.name for a in result.plan]
    assert sorted(names) == ["hand-over", "lift", "lift", "lift"] and names[-1] == "lift"
    over = result.refinement.actions[names.index("hand-over")]
    assert over.lift is not None and over.lift.handed_over
    assert over.predicted.names == over.start.names  # what it hands over was not on the table
    assert "hand" in over.lift.describe() and "over" in over.lift.describe()


def test_a_held_object_stays_an_object_of_the_problem():
    from planner.abstraction.grounding import NOTHING_HIDDEN

    ctx = RefinementContext.create(ROBOT_DOMAIN_PATH, "(lifted base)", KinematicEffects(),
                                   RefinementConfig(samples_per_action=8))
    held = NOTHING_HIDDEN.after(ctx.domain, GroundAction("lift", ("top", "base", "left_hand")))
    state = ground_scene(Scene(TABLE, PILE.objects[:1]), ctx.domain, {("table", "base"): 1.0},
                         hidden=held)
    assert state.objects["top"] == "movable" and state.holds(("supp", "left_hand", "top"))
    # with one hand, which holds the top, the base is lifted once the top is handed over
    with_one_hand = dataclasses.replace(
        ctx, config=dataclasses.replace(ctx.config, grounding=dataclasses.replace(
            ctx.config.grounding, hands=("left_hand",))))
    result = plan_and_refine(with_one_hand, Scene(TABLE, PILE.objects[:1]),
                             np.random.default_rng(0), {("table", "base"): 1.0}, hidden=held)
    assert result.status is RefinementStatus.SOLVED, result.reason
    assert result.plan == (GroundAction("hand-over", ("top", "left_hand")),
                           GroundAction("lift", ("base", "table", "left_hand")))


def test_a_refused_lift_rules_out_every_lift_of_its_object_with_a_free_hand():
    from planner.refinement.lift_refinement import same_attempt

    objects = {"table": "item", "board": "movable", "a": "movable", "b": "movable",
               "left_hand": "hand", "right_hand": "hand", "cup": "movable"}
    facts = {("supp", "a", "board"), ("supp", "b", "board"), ("supp", "left_hand", "cup"),
             ("hand-free", "right_hand"), ("supp", "table", "a")}
    lift = GroundAction("lift", ("board", "a", "right_hand"))
    assert set(same_attempt(lift, objects, facts)) == {
        lift, GroundAction("lift", ("board", "b", "right_hand"))}
    secured = GroundAction("lift-secured", ("board", "a", "left_hand", "right_hand"))
    assert set(same_attempt(secured, objects, facts)) == {
        secured, GroundAction("lift-secured", ("board", "a", "right_hand", "left_hand"))}
    push = GroundAction("push", ("board", "a", "right_hand"))
    assert same_attempt(push, objects, facts) == (push,)


def test_planning_a_lift_then_a_push_carries_what_the_camera_cannot_see():
    ctx = RefinementContext.create(ROBOT_DOMAIN_PATH, "(and (lifted top) (pushed base))",
                                   KinematicEffects(), RefinementConfig(samples_per_action=16))
    result = plan_and_refine(ctx, APART, np.random.default_rng(0), APART_SUPPORT)
    assert result.status is RefinementStatus.SOLVED, result.reason
    names = [a.name for a in result.plan]
    assert sorted(names) == ["lift", "push"]  # the goal needs both hidden facts
    push = result.refinement.actions[names.index("push")]
    assert push.chosen.valid and push.chosen.candidate.moved == "base"
    assert push.chosen.candidate.travel_m >= ctx.config.pushed_min_m


def test_actions_of_other_domains_are_unsupported():
    ctx = context(KinematicEffects())
    wipe = GroundAction("wipe", ("sponge",))
    result = refine_plan([wipe], THESIS_SCENE, ctx, np.random.default_rng(0))
    assert result.status is RefinementStatus.UNSUPPORTED_ACTION


def test_time_limit_stops_refinement():
    ctx = dataclasses.replace(context(KinematicEffects()), deadline_s=0.0)
    result = refine_plan([MSF], THESIS_SCENE, ctx, np.random.default_rng(0))
    assert result.status is RefinementStatus.TIME_LIMIT


def test_a_push_ending_in_the_next_pushes_corridor_costs_more():
    from planner.refinement.candidate_judging import _in_next_corridor
    from planner.refinement.push_sampling import PushCandidate

    config = RefinementConfig()
    start = Scene(TABLE, (box("large_box", 0.52, 0.24, (0.20, 0.12, 0.10)),
                          box("small_box", 0.68, 0.02), box("sponge", 0.68, -0.13)))
    push = PushCandidate(0, "sponge", PushAction([1, 0, 0], [0.7, -0.13, 0.9]), 0.1, (0, 0))
    in_the_way = start.with_poses({"sponge": Pose([0.50, -0.05, 0.88], quat_from_yaw(0.0))})
    aside = start.with_poses({"sponge": Pose([0.68, -0.40, 0.88], quat_from_yaw(0.0))})
    assert _in_next_corridor(push, in_the_way, [PTS_RIGHT], config)
    assert not _in_next_corridor(push, aside, [PTS_RIGHT], config)
    assert not _in_next_corridor(push, in_the_way, [], config)  # nothing follows


def test_auto_effects_are_learned_where_the_model_was_trained():
    from planner.refinement.effect_models import learned_trained_on_piles, resolve_effects
    from planner.scenario.loading import SCENARIOS_DIR, load_scenario

    assert resolve_effects("auto", SPONGE_SCENE)[0] == "learned"
    cereal = load_scenario(SCENARIOS_DIR / "cereal-push-top-down.yaml").scene
    name, why = resolve_effects("auto", cereal)
    assert name == "simulated" and "tray" in why and "small_box" in why
    # the shipped model saw boxes on the table only; a model of piles judges piles too
    assert not learned_trained_on_piles()
    assert resolve_effects("auto", cereal, learned_trained_on_piles)[0] == "simulated"
    name, why = resolve_effects("auto", cereal, lambda: True)
    assert name == "learned" and "trained on piles" in why
    assert resolve_effects("simulated", SPONGE_SCENE) == ("simulated", "as asked")
