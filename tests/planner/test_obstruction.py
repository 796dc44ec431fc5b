"""Obstruction-aware replanning (planner.refinement.obstruction): a push whose candidates all shove
the same object teaches the planner that the object is in the way, and the plan moves it first."""

import dataclasses
import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from perception.scene import Scene
from planner.abstraction.grounding import NOTHING_HIDDEN, HiddenState, ground_scene
from planner.execution.action_outcomes import ActionOutcomes
from planner.execution.run_records import ActionRefused, PushExecution
from planner.pddl.planning_task import PlanningTask
from planner.pddl.symbolic import GroundAction
from planner.refinement.obstruction import find_obstruction, sweep_obstruction
from planner.refinement.plan_refinement import RefinementStatus, plan_and_refine
from planner.refinement.push_sampling import cleared_path, push_path, sample_candidates
from planner.refinement.refinement_context import RefinementConfig
from planner.refinement.refinement_types import (
    ActionAttempt,
    CandidateEvaluation,
    RefinedAction,
    Rejection,
)
from robot.reach_map import REACH_GRID, ReachMap
from tests.planner.test_refinement import DOMAIN, TABLE, KinematicEffects, box, context

FIXTURE = Path(__file__).parent / "scenarios" / "obstructed-push.yaml"
GOAL = "(on-side red_box blue_box left)"
PUSH = GroundAction("push-to-side", ("red_box", "blue_box", "left"))
CLEAR = GroundAction("clear-path", ("green_box", "red_box", "blue_box", "left"))
OBSTRUCTS = ("obstructs", "green_box", "red_box", "blue_box", "left")


def blocked_scene() -> Scene:
    """The fixture's scene: the long green box lies across the red box's way to the blue
    box's left side, outside that region."""
    return Scene(TABLE, (box("red_box", 0.72, 0.40, (0.08, 0.08, 0.06)),
                         box("green_box", 0.72, 0.24, (0.22, 0.06, 0.06)),
                         box("blue_box", 0.72, -0.15, (0.08, 0.08, 0.06))))


def attempt_with(blamed: list[tuple[Rejection, tuple[str, ...]]], action=PUSH) -> ActionAttempt:
    """An attempt none of whose candidates is valid, rejected as `blamed` says."""
    scene = blocked_scene()
    candidate = sample_candidates(PUSH, scene, {o.name: o.name for o in scene.objects},
                                  np.random.default_rng(0), 1)[0]
    evaluations = tuple(CandidateEvaluation(candidate, scene, rejection, "", 0.0, 0.0, names)
                        for rejection, names in blamed)
    return ActionAttempt(0, action, "red_box", scene, evaluations, (), 0.0, 0.0)


# --- the evidence ---------------------------------------------------------------------------


def test_an_object_hit_by_most_failing_candidates_obstructs_the_push() -> None:
    hits = [(Rejection.DISTURBS, ("green_box",))] * 6 + [(Rejection.FELL, ("green_box",))] + \
        [(Rejection.DISTURBS, ("blue_box",))] * 3 + [(Rejection.EFFECTS, ())] * 10
    obstruction = find_obstruction(attempt_with(hits), DOMAIN)
    assert obstruction is not None and obstruction.atom == OBSTRUCTS
    assert (obstruction.blamed, obstruction.hits, obstruction.candidates) == (7, 10, 20)
    assert obstruction.to_json()["fact"] == "(obstructs green_box red_box blue_box left)"


@pytest.mark.parametrize("blamed", [
    # no majority: the hits scatter over two neighbours
    [(Rejection.DISTURBS, ("green_box",))] * 5 + [(Rejection.DISTURBS, ("yellow_box",))] * 5,
    # too few hits: nearly every candidate missed the region
    [(Rejection.DISTURBS, ("green_box",))] + [(Rejection.EFFECTS, ())] * 30,
    # only the reference moved: it is no obstacle to push away
    [(Rejection.DISTURBS, ("blue_box",))] * 10,
    # reach and effects are no hits
    [(Rejection.REACH, ()), (Rejection.EFFECTS, ())] * 5,
])
def test_no_obstruction_without_one_object_mostly_to_blame(blamed) -> None:
    assert find_obstruction(attempt_with(blamed), DOMAIN) is None


def test_only_a_push_to_side_is_obstructed() -> None:
    make_free = GroundAction("make-side-free", ("red_box", "blue_box", "left"))
    assert find_obstruction(attempt_with([(Rejection.DISTURBS, ("green_box",))] * 8,
                                         make_free), DOMAIN) is None


# --- the domain and the grounded problem ----------------------------------------------------


def _problem(facts_hidden: frozenset) -> PlanningTask:
    state = ground_scene(blocked_scene(), DOMAIN, hidden=HiddenState(facts_hidden))
    assert set(state.objects) == {"table", "red_box", "green_box", "blue_box", "left_hand",
                                  "right_hand"}  # the side an obstructs fact names is none
    return PlanningTask.build(DOMAIN, state.objects, state.facts, GOAL)


def _action(problem: PlanningTask, name: str):
    return next(a for a in problem.problem.actions if a.name == name)


def test_without_obstructions_the_problem_has_no_clear_path_and_no_obstructs_condition() -> None:
    problem = _problem(frozenset())
    assert not [name for name in problem.actions if name.startswith("clear-path")]
    push = _action(problem, "push-to-side__red_box__blue_box__left")
    assert "obstructs" not in str(push.preconditions)


def test_an_obstruction_blocks_the_push_until_clear_path() -> None:
    problem = _problem(frozenset({OBSTRUCTS}))
    assert set(a for a in problem.actions if a.startswith("clear-path")) == {
        "clear-path__green_box__red_box__blue_box__left"}
    push = _action(problem, "push-to-side__red_box__blue_box__left")
    assert "obstructs(green_box, red_box, blue_box, left)" in str(push.preconditions)
    operator = DOMAIN.operator(CLEAR)
    assert operator.delete == {OBSTRUCTS} and not operator.add


# --- sampling the clearing push -------------------------------------------------------------


def test_clear_path_candidates_push_the_obstacle_across_the_path() -> None:
    scene = blocked_scene()
    names = {o.name: o.name for o in scene.objects}
    path = cleared_path(CLEAR, scene, names)
    assert path.intersects(scene.object("green_box").footprint())
    assert not path.intersects(scene.object("blue_box").footprint())
    assert path.covers(push_path(scene.object("red_box"), scene.object("blue_box"), "left"))
    candidates = sample_candidates(CLEAR, scene, names, np.random.default_rng(1), 32)
    assert all(c.moved == "green_box" for c in candidates)
    # the path runs along -y; the green box is pushed along x, out of it
    assert all(abs(c.push.direction[0]) > 0.49 for c in candidates)
    assert all(c.travel_m > 0.1 for c in candidates)


# --- planning and refining ------------------------------------------------------------------


def test_the_plan_moves_the_obstacle_first_and_reaches_the_goal() -> None:
    """With a predictable kinematic effect model: the only straight push shoves the green
    box, so the planner learns it is in the way and clears the path first."""
    task = plan_and_refine(context(KinematicEffects(), GOAL), blocked_scene(),
                           np.random.default_rng(0))
    assert task.status is RefinementStatus.SOLVED, task.reason
    assert task.plan == (CLEAR, PUSH)
    (obstruction,) = task.obstructions
    assert obstruction.atom == OBSTRUCTS and obstruction.blamed > obstruction.hits / 2
    assert not task.bans  # learned, not forbidden
    end = task.refinement.actions[-1].predicted
    facts = ground_scene(end, DOMAIN).facts
    assert ("on-side", "red_box", "blue_box", "left") in facts
    assert any("learned that green_box is in the way" in e for e in task.refinement.events)


@pytest.mark.slow
def test_a_run_goes_around_the_obstacle_in_strokes() -> None:
    """The robot's own arms, MuJoCo effects, the oracle's geometry (the fixture's
    perception.mode): no single straight push of red_box is valid (they shove green_box);
    two strokes go around it, each arm plan dry-run (one may touch green_box in the
    robot's model without moving it), and the second reaches the goal."""
    from planner.execution.executive import RunOptions, run_scenario
    from planner.scenario.loading import load_scenario

    result = run_scenario(load_scenario(FIXTURE),
                          RunOptions(seed=0, effects="simulated", drawn_scenes=0))
    assert result.succeeded and result.score.goal_holds, result.reason
    assert [x.action for x in result.executions] == [PUSH, PUSH]
    assert [(x.stroke, x.strokes_planned) for x in result.executions] == [(1, 2), (2, 2)]
    assert {x.execution.executor for x in result.executions} == {"robot"}


@pytest.mark.slow
def test_a_run_pushes_the_obstacle_away_first_and_reaches_the_goal(tmp_path: Path,
                                                                   monkeypatch) -> None:
    """As above, with an arm that may not touch another object at all (every touching
    plan refused, as a dry run that shoves it would): the pushes refinement finds for
    red_box are ones the robot's arm cannot do without sweeping green_box (or at all):
    that refusal is the evidence learned here; the plan then goes around it, and red_box's
    last push reaches the goal."""
    import planner.execution.robot_push_plan as robot_push_plan
    from planner.commands.run import _summary
    from planner.execution.executive import RunOptions, run_scenario
    from planner.reporting.report import write_report
    from planner.scenario.loading import load_scenario

    touching_allowed = robot_push_plan.clear_plan_and_reasons

    def clear_only(*args):
        plan, reasons, swept, regions = touching_allowed(*args)
        return (None if swept else plan), reasons, swept, regions

    monkeypatch.setattr(robot_push_plan, "clear_plan_and_reasons", clear_only)
    result = run_scenario(load_scenario(FIXTURE),
                          RunOptions(seed=0, effects="simulated", drawn_scenes=0))
    assert result.succeeded and result.score.goal_holds, result.reason
    assert result.executions[-1].action == PUSH
    assert {x.execution.executor for x in result.executions} == {"robot"}
    learned = [(k, o) for k, r in enumerate(result.rounds) for o in r.task.obstructions
               if o.by_arm]
    assert learned, "no obstruction learned from the arm's sweeps"
    learned_in, obstruction = learned[0]
    assert obstruction.atom[:4] == OBSTRUCTS[:4]  # green_box is in the way of red_box
    assert any(line.startswith("learned: (obstructs green_box") for line in _summary(result))
    files = write_report(result, tmp_path)
    data = json.loads(files.json_path.read_text())
    (reported,) = [o for o in data["rounds"][learned_in]["obstructions"] if o["by_arm"]]
    assert reported["fact"] == f"({' '.join(obstruction.atom)})"
    assert reported["blamed"] == obstruction.blamed
    assert "arm would sweep green_box" in reported["evidence"]
    assert any(line.startswith("Learned: (obstructs green_box") for line in data["decisions"])
    assert f"learned <code>({' '.join(obstruction.atom)})</code>" in \
        files.html_path.read_text()


# --- reach as a reason (the refinement's check, before any arm is planned) -------------------


def near_reach_map(robot: str, table, max_x_m: float) -> ReachMap:
    """A reach map in which both hands reach every cell up to `max_x_m` at every heading."""
    heights = np.array([table.top_z_m + 0.075, table.top_z_m + 0.195])
    reachable = np.zeros((2, 2, REACH_GRID.headings, len(REACH_GRID.axis(REACH_GRID.x_m)),
                          len(REACH_GRID.axis(REACH_GRID.y_m))), dtype=bool)
    reachable[:, :, :, REACH_GRID.axis(REACH_GRID.x_m) <= max_x_m] = True
    return ReachMap(robot, table, REACH_GRID, heights, reachable)


def test_a_push_out_of_reach_says_where_the_hands_path_goes() -> None:
    from planner.refinement.candidate_judging import judge_candidate

    scene = blocked_scene()
    names = {o.name: o.name for o in scene.objects}
    ctx = context(KinematicEffects(), GOAL, reach=near_reach_map("armar6", scene.table, 0.6))
    (candidate,) = sample_candidates(PUSH, scene, names, np.random.default_rng(0), 1)
    verdict = judge_candidate(candidate, scene, scene, PUSH, (), ctx)
    assert verdict.rejection is Rejection.REACH
    # the red box stands at x = 0.72 m: the hand's path lies beyond 0.6 m
    assert verdict.detail.startswith("neither arm reaches the hand's path from (")
    assert verdict.detail.endswith("at any of 5 hand yaws (the robot's reach map)")
    ctx = context(KinematicEffects(), GOAL, reach=near_reach_map("armar6", scene.table, 1.1))
    assert judge_candidate(candidate, scene, scene, PUSH, (), ctx).rejection \
        is not Rejection.REACH


def test_an_object_the_arm_would_sweep_in_most_refused_pushes_obstructs_the_push() -> None:
    green, blue = frozenset({"green_box"}), frozenset({"blue_box"})
    obstruction = sweep_obstruction(PUSH, (green, green, frozenset(), blue), DOMAIN)
    assert obstruction is None  # 2 of 4: no majority
    obstruction = sweep_obstruction(PUSH, (green, green, green | blue, frozenset()), DOMAIN)
    assert obstruction is not None and obstruction.atom == OBSTRUCTS and obstruction.by_arm
    assert (obstruction.blamed, obstruction.hits, obstruction.candidates) == (3, 3, 4)
    assert "arm would sweep green_box in 3 of the 4" in obstruction.describe()
    # the push's own objects are not obstacles; other actions learn nothing
    assert sweep_obstruction(PUSH, (frozenset({"blue_box"}),) * 3, DOMAIN) is None
    assert sweep_obstruction(CLEAR, (green,) * 3, DOMAIN) is None


def test_a_learned_obstruction_makes_the_plan_clear_the_path_first() -> None:
    """plan_and_refine with an obstruction the robot's refusal showed: clear-path first."""
    obstruction = sweep_obstruction(PUSH, (frozenset({"green_box"}),), DOMAIN)
    task = plan_and_refine(context(KinematicEffects(), GOAL), blocked_scene(),
                           np.random.default_rng(0), learned=(obstruction,))
    assert task.status is RefinementStatus.SOLVED, task.reason
    assert task.plan[0] == CLEAR and task.plan[-1] == PUSH
    assert task.obstructions[0] is obstruction


def _arm_region():
    """Where an arm reaching in from the robot (x < 0.5 m) over the green box would pass
    low: a band along x across the green box's footprint, wider than the red box's path."""
    import shapely

    return shapely.box(0.30, 0.14, 0.86, 0.34)


def test_the_arm_region_of_an_obstacle_joins_the_refused_pushes_that_swept_it() -> None:
    import shapely

    green, blue = frozenset({"green_box"}), frozenset({"blue_box"})
    one, two, other = shapely.box(0, 0, 1, 1), shapely.box(2, 0, 3, 1), shapely.box(5, 5, 6, 6)
    obstruction = sweep_obstruction(PUSH, (green, green | blue, frozenset()), DOMAIN,
                                    ({"green_box": one}, {"green_box": two, "blue_box": other},
                                     {}))
    assert obstruction.arm_region.equals(shapely.union(one, two))  # blue's own is not in it
    assert obstruction.to_json()["arm_region"]["area_m2"] == pytest.approx(2.0)
    assert sweep_obstruction(PUSH, (green,), DOMAIN).arm_region is None


def test_clearing_an_obstacle_the_arm_showed_leaves_the_arms_region_too() -> None:
    """With the arm's region, clear-path's path is the union of both, and its candidates
    spread over every direction, each travelling far enough to leave the union's hull."""
    import shapely

    scene = blocked_scene()
    names = {o.name: o.name for o in scene.objects}
    region = _arm_region()
    path = cleared_path(CLEAR, scene, names, arm_region=region)
    grown = path.buffer(1e-9)  # a union's outline is exact only to rounding
    assert grown.covers(cleared_path(CLEAR, scene, names)) and grown.covers(region)
    candidates = sample_candidates(CLEAR, scene, names, np.random.default_rng(1), 64,
                                   arm_region=region)
    directions = np.array([c.push.direction[:2] for c in candidates])
    assert (directions[:, 0] < -0.5).any() and (directions[:, 0] > 0.5).any()
    assert (directions[:, 1] < -0.5).any() and (directions[:, 1] > 0.5).any()
    # a region beside the robot, off the table top, asks nothing more than the path
    beside = shapely.box(-0.4, 0.2, 0.1, 0.5)
    assert cleared_path(CLEAR, scene, names, arm_region=beside).equals(
        cleared_path(CLEAR, scene, names))
    assert [c.to_json() for c in sample_candidates(CLEAR, scene, names,
                                                   np.random.default_rng(1), 8,
                                                   arm_region=beside)] == \
        [c.to_json() for c in sample_candidates(CLEAR, scene, names, np.random.default_rng(1), 8)]
    hull = shapely.convex_hull(path)
    footprint = scene.object("green_box").footprint()
    for c in candidates:
        if c.travel_m < 0.40:  # not clipped to the longest travel
            moved = shapely.affinity.translate(footprint, *(c.push.direction[:2] * c.travel_m))
            assert not moved.intersects(hull)


def test_a_clear_path_refined_with_the_arms_region_pushes_the_obstacle_out_of_it() -> None:
    obstruction = dataclasses.replace(
        sweep_obstruction(PUSH, (frozenset({"green_box"}),), DOMAIN), arm_region=_arm_region())
    refining = dataclasses.replace(context(KinematicEffects(), GOAL),
                                   arm_regions={obstruction.atom: obstruction.arm_region})
    task = plan_and_refine(refining, blocked_scene(), np.random.default_rng(0),
                           learned=(obstruction,))
    assert task.status is RefinementStatus.SOLVED, task.reason
    assert task.plan[0] == CLEAR
    cleared = task.refinement.actions[0].chosen.predicted.object("green_box").footprint()
    assert not cleared.intersects(_arm_region())


class _RefusedRun(ActionOutcomes):
    """The part of a run that notes the robot's refusals, with nothing executed yet."""

    def __init__(self) -> None:
        self.context = SimpleNamespace(domain=DOMAIN)
        self.config = RefinementConfig()
        self.refusals, self.learned, self.refused, self.executions = [], [], [], []
        self.swept_learned, self.believed = set(), {}
        self.hidden = NOTHING_HIDDEN


def test_obstructions_the_arm_showed_stay_known_until_the_next_action() -> None:
    """Two sides refused for the same obstacle, one round after the other: the third round
    knows both (forgetting the first, it planned that push again), the next action neither."""
    run = _RefusedRun()
    behind = GroundAction("push-to-side", ("red_box", "blue_box", "behind"))
    green = (frozenset({"green_box"}),) * 2
    run.refuse(SimpleNamespace(action=PUSH), ActionRefused("swept", green), None)
    assert [o.action for o in run.known_obstructions()] == [PUSH]
    run.refuse(SimpleNamespace(action=behind), ActionRefused("swept", green), None)
    assert [o.action for o in run.known_obstructions()] == [PUSH, behind]
    assert [o.action for o in run.known_obstructions()] == [PUSH, behind]  # asked again
    assert not run.refused  # learned, not forbidden
    run.executions.append("an action")
    assert run.known_obstructions() == ()


def test_an_adopted_plans_obstruction_holds_until_its_clear_path_is_executed() -> None:
    """The plan's clear-path needs the fact: refined again after a look, or judged in the
    robot's dry run, it is in the hidden state until the clear-path deletes it."""
    run = _RefusedRun()
    obstruction = sweep_obstruction(PUSH, (frozenset({"green_box"}),), DOMAIN)
    run.believe((obstruction,))
    assert OBSTRUCTS in run.hidden.facts
    run.executions.append("another action")  # not the clear-path: still believed
    assert run.known_obstructions() == (obstruction,)
    run.hidden = run.hidden.after(DOMAIN, CLEAR)
    assert OBSTRUCTS not in run.hidden.facts and run.known_obstructions() == ()


@pytest.mark.parametrize(("success", "red_shift_m", "forbidden"), [
    (False, 0.005, True),   # blocked, and the box stayed: the same push would fail again
    (False, 0.05, False),   # blocked, but the box moved: the scene changed
    (True, 0.005, False),   # the arm did its path: the usual rules judge what it did
])
def test_a_blocked_push_that_moved_nothing_is_forbidden_there(success, red_shift_m,
                                                              forbidden) -> None:
    run = _RefusedRun()
    before = blocked_scene()
    red = before.object("red_box")
    moved = dataclasses.replace(red, pose=dataclasses.replace(
        red.pose, position_m=red.pose.position_m + [0.0, -red_shift_m, 0.0]))
    after = Scene(before.table, tuple(moved if o.name == "red_box" else o
                                      for o in before.objects))
    evaluation = attempt_with([(Rejection.EFFECTS, ())]).evaluations[0]
    execution = PushExecution("robot", "tracking-failed (TCP stopped 3 cm from the endpoint)",
                              evaluation, success, 0.0)
    refined = RefinedAction(0, PUSH, None, evaluation, 0)
    run.forbid_if_stuck(refined, execution, before, SimpleNamespace(scene=after, support=None))
    assert bool(run.refused) is forbidden
    if forbidden:
        assert run.refused[0].action == PUSH and "left red_box where it was" in \
            run.refused[0].reason
