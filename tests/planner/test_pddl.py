"""The PDDL stack on unified-planning: grounding, progression, the planning task, bans."""

import dataclasses

import pytest
from unified_planning.model import Problem
from unified_planning.plans import ActionInstance, SequentialPlan
from unified_planning.shortcuts import PlanValidator

from perception.errors import InputError
from perception.pose import Pose
from perception.primitives import Box
from perception.rotations import quat_from_yaw
from perception.scene import Scene, SceneObject, Table
from planner.abstraction.grounding import SymbolicState, ground_scene
from planner.pddl.atoms import formula_atoms
from planner.pddl.domain import Domain
from planner.pddl.engines import compile_for
from planner.pddl.files import DOMAINS_DIR
from planner.pddl.planning_task import PlanningTask
from planner.pddl.progression import goal_holds, progress, task_problem
from planner.pddl.symbolic import GroundAction, PlanStatus, solve
from planner.refinement.forbid import action_context

DOMAIN = Domain.from_file(DOMAINS_DIR / "push-planning.pddl")
ROBOT_ACTIONS = Domain.from_file(DOMAINS_DIR / "robot-actions.pddl")
TABLE = Table((1.2, 1.6, 0.04), 0.85, (0.75, 0.0))
MSF = GroundAction("make-side-free", ("sponge", "small_box", "right"))
PTS_RIGHT = GroundAction("push-to-side", ("large_box", "small_box", "right"))
TWO_BOXES = {"table": "item", "a": "movable", "b": "movable"}


def box(name, x, y, size=(0.08, 0.06, 0.06)) -> SceneObject:
    return SceneObject(name, Box(tuple(size)),
                       Pose([x, y, TABLE.top_z_m + size[2] / 2], quat_from_yaw(0.0)), 0.2)


# The thesis's scene (section 5.2.4): large_box left of small_box, the sponge on its right.
THESIS_SCENE = Scene(TABLE, (
    box("large_box", 0.70, 0.22, (0.20, 0.12, 0.10)),
    box("small_box", 0.70, 0.0),
    box("sponge", 0.70, -0.10, (0.09, 0.06, 0.03)),
))


# --- delete before add -----------------------------------------------------------------------


BEHIND = {("on-side", "a", "b", "behind"), ("occupies", "a", "b", "behind"),
          ("free", "b", "front")}
# Unreachable: every action that makes a occupy b's front puts it on that side too.
DELETE_ADD_GOAL = "(and (occupies a b front) (not (on-side a b front)))"


def _lifted_task(domain: Domain, objects, facts, goal: str) -> Problem:
    """The lifted problem, as unified-planning reads it, with `facts` true."""
    problem = task_problem(domain, objects, goal).problem.clone()
    fluents = {f.name: f for f in problem.fluents}
    for atom in facts:
        problem.set_initial_value(
            fluents[atom[0]](*(problem.object(a) for a in atom[1:])), True)
    return problem


def test_the_lifted_pipeline_lets_pyperplan_believe_a_deleted_and_added_atom_false() -> None:
    """The reproduction. push-to-side a b front deletes (on-side a b front) and adds it;
    compiled for pyperplan, its complement is both added and deleted, and pyperplan
    keeps it: it believes (not (on-side a b front)) after the push, and returns a plan
    for a goal no plan reaches, which the validator rejects."""
    lifted = _lifted_task(DOMAIN, TWO_BOXES, BEHIND, DELETE_ADD_GOAL)
    result = solve(lifted, timeout_s=30)
    assert result.status is PlanStatus.ERROR and "invalid plan" in result.reason


def test_the_planning_task_drops_the_delete_so_the_goal_is_found_unreachable() -> None:
    task = PlanningTask.build(DOMAIN, TWO_BOXES, BEHIND, DELETE_ADD_GOAL)
    push = task.problem.action("push-to-side__a__b__front")
    on_front = [e for e in push.effects if str(e.fluent) == "on-side(a, b, front)"]
    assert [e.value.is_true() for e in on_front] == [True]
    compilation = compile_for(task.problem, "pyperplan")
    (compiled,) = [a for a in compilation.problem.actions
                   if a.name == "push-to-side__a__b__front"]
    touched = [str(e.fluent) for e in compiled.effects if "a, b, front" in str(e.fluent)]
    assert len(set(touched)) == len(touched)  # no atom both added and deleted
    assert solve(task.problem, timeout_s=30).status is PlanStatus.UNSOLVABLE
    reachable = PlanningTask.build(DOMAIN, TWO_BOXES, BEHIND, "(on-side a b front)")
    result = solve(reachable.problem, timeout_s=30)
    assert [reachable.action_of(a) for a in result.plan] == [
        GroundAction("push-to-side", ("a", "b", "front"))]


def test_progression_adds_what_an_action_both_deletes_and_adds() -> None:
    push = GroundAction("push-to-side", ("a", "b", "front"))
    outcome = progress(DOMAIN, BEHIND, [push], "(on-side a b front)", TWO_BOXES)
    assert outcome.valid
    assert ("on-side", "a", "b", "front") in outcome.final
    assert ("on-side", "a", "b", "behind") not in outcome.final
    assert ("free", "b", "front") not in outcome.final


def test_progression_is_the_same_from_the_cache_in_any_order_of_its_inputs() -> None:
    from planner.pddl.progression import _progress

    push = GroundAction("push-to-side", ("a", "b", "front"))
    first = progress(DOMAIN, BEHIND, [push], "(on-side a b front)", TWO_BOXES)
    again = progress(DOMAIN, list(reversed(sorted(BEHIND))), (push,), "(on-side a b front)",
                     dict(reversed(list(TWO_BOXES.items()))))
    assert again is first
    fresh = _progress.__wrapped__(DOMAIN, frozenset(BEHIND), (push,), "(on-side a b front)",
                                  tuple(sorted(TWO_BOXES.items())))
    assert fresh == first
    blocked = progress(DOMAIN, BEHIND - {("free", "b", "front")}, [push], None, TWO_BOXES)
    assert not blocked.valid and blocked.failed_at == 0


# --- progression and goals -------------------------------------------------------------------


def test_a_plan_found_by_the_engine_progresses_to_the_goal_and_validates() -> None:
    state = ground_scene(THESIS_SCENE, DOMAIN)
    goal = "(on-side large_box small_box right)"
    task = PlanningTask.build(DOMAIN, state.objects, state.facts, goal)
    result = solve(task.problem, timeout_s=30)
    plan = tuple(task.action_of(a) for a in result.plan)
    assert plan == (MSF, PTS_RIGHT)
    assert progress(DOMAIN, state.facts, plan, goal, state.objects).valid
    problem = _lifted_task(DOMAIN, state.objects, state.facts, goal)  # unified-planning's
    actions = [ActionInstance(problem.action(a.name), [problem.object(x) for x in a.args])
               for a in plan]
    with PlanValidator(problem_kind=problem.kind, name="sequential_plan_validator") as check:
        assert check.validate(problem, SequentialPlan(actions)).status.name == "VALID"


def test_progression_names_the_failing_atom_of_an_expanded_forall() -> None:
    objects = {"table": "item", "box3": "movable", "box4": "movable",
               "left_hand": "hand", "right_hand": "hand"}
    facts = {("supp", "table", "box3"), ("supp", "box3", "box4"),
             ("hand-free", "left_hand"), ("hand-free", "right_hand")}
    direct = progress(ROBOT_ACTIONS, facts,
                      [GroundAction("lift", ("box3", "table", "left_hand"))],
                      "(lifted box3)", objects)
    assert not direct.valid and direct.failed_at == 0
    assert direct.unmet == ("(not (supp box3 box4))",)
    loads_first = [GroundAction("lift", ("box4", "box3", "left_hand")),
                   GroundAction("lift", ("box3", "table", "right_hand"))]
    assert progress(ROBOT_ACTIONS, facts, loads_first, "(lifted box3)", objects).valid


def test_a_goal_that_fails_only_at_the_end_is_reported_as_the_goal() -> None:
    facts = {("free", "b", "right")}
    outcome = progress(DOMAIN, facts, [], "(on-side a b right)", TWO_BOXES)
    assert not outcome.valid and outcome.failed_at is None
    assert outcome.unmet == ("(on-side a b right)",)
    assert goal_holds(DOMAIN, TWO_BOXES, facts, "(and (free b right) (not (free b left)))")
    assert not goal_holds(DOMAIN, TWO_BOXES, facts, "(exists (?s - side) (on-side a b ?s))")


def test_quantifiers_expand_over_the_objects_of_their_type() -> None:
    objects = {"table": "item", "a": "movable", "b": "movable", "h": "hand"}
    lift = GroundAction("lift", ("a", "table", "h"))
    expanded = {str(p) for p in ROBOT_ACTIONS.operator(lift, objects).preconditions}
    # (forall (?o - item) ...) over the items table, a, b; hands are not items
    assert {"(not supp(a, table))", "(not supp(a, a))", "(not supp(a, b))"} <= expanded
    assert not any("supp(a, h)" in p for p in expanded)
    facts = frozenset({("supp", "table", "a"), ("hand-free", "h")})
    assert progress(ROBOT_ACTIONS, facts, [lift], None, objects).valid
    assert not progress(ROBOT_ACTIONS, facts | {("supp", "a", "b")}, [lift], None,
                        objects).valid


def test_a_lifted_object_rests_on_nothing_whichever_supporter_the_lift_names() -> None:
    objects = {"table": "item", "board": "movable", "a": "movable", "b": "movable",
               "h": "hand"}
    facts = frozenset({("supp", "a", "board"), ("supp", "b", "board"), ("hand-free", "h")})
    lift = GroundAction("lift", ("board", "a", "h"))
    after = progress(ROBOT_ACTIONS, facts, [lift], None, objects).final
    assert not any(atom[0] == "supp" and atom[2] == "board" and atom[1] != "h"
                   for atom in after)
    assert ("supp", "h", "board") in after  # the hand's support is added after the deletes
    # without the objects, the forall effect ranges over the lift's own arguments
    assert ("supp", "b", "board") not in ROBOT_ACTIONS.operator(lift).delete


def test_conditional_effects_are_rejected_with_the_action_named(tmp_path) -> None:
    path = tmp_path / "d.pddl"
    path.write_text("(define (domain d) (:requirements :strips :conditional-effects)"
                    " (:predicates (p) (q))"
                    " (:action a :parameters () :precondition (p) :effect (when (p) (q))))")
    with pytest.raises(InputError, match="a: effect"):
        Domain.from_file(path)


def test_an_action_of_another_domain_or_arity_is_refused_by_name() -> None:
    with pytest.raises(InputError, match="no action 'wipe'"):
        DOMAIN.operator(GroundAction("wipe", ("a",)))
    with pytest.raises(InputError, match="takes 3 arguments"):
        DOMAIN.operator(GroundAction("push-to-side", ("a", "b")))


def test_formula_atoms_read_through_connectives_and_quantifiers() -> None:
    atoms = formula_atoms("(and (On-Side a b right) ; comment\n"
                          " (forall (?s - side) (not (free b ?s))))")
    assert atoms == [("on-side", "a", "b", "right"), ("free", "b", "?s")]
    for text, message in [("(on-side a b", "unclosed"), ("(a))", "unbalanced"),
                          ("(a) (b)", "one parenthesised"), ("()", "empty")]:
        with pytest.raises(ValueError, match=message):
            formula_atoms(text)


# --- bans in the planning task ---------------------------------------------------------------


def _plan(state: SymbolicState, bans=()) -> tuple[GroundAction, ...]:
    goal = "(on-side large_box small_box right)"
    task = PlanningTask.build(DOMAIN, state.objects, state.facts, goal, bans)
    result = solve(task.problem, timeout_s=30)
    assert result.status is PlanStatus.SOLVED, result.reason
    plan = tuple(task.action_of(a) for a in result.plan)
    assert progress(DOMAIN, state.facts, plan, goal, state.objects).valid
    return plan


def test_a_ban_holds_only_in_its_context() -> None:
    state = ground_scene(THESIS_SCENE, DOMAIN)
    assert _plan(state) == (MSF, PTS_RIGHT)
    after_msf = dataclasses.replace(
        state, facts=progress(DOMAIN, state.facts, [MSF], None, state.objects).final)
    ban = action_context(DOMAIN, after_msf, PTS_RIGHT, "no valid push")
    assert ("occupies", "large_box", "small_box", "left") in ban.context_true
    replanned = _plan(state, [ban])
    assert len(replanned) == 3 and replanned[-1] == PTS_RIGHT  # allowed from elsewhere
    # a second ban of the same action in the new context forces yet another detour
    k = len(replanned) - 1
    there = dataclasses.replace(state, facts=progress(DOMAIN, state.facts, replanned[:k],
                                                     objects=state.objects).final)
    second = action_context(DOMAIN, there, PTS_RIGHT, "no valid push")
    third = _plan(state, [ban, second])
    assert third[-1] == PTS_RIGHT and third[:-1] != replanned[:-1]


def test_the_planning_task_solves_the_robot_actions_domain() -> None:
    objects = {"table": "item", "box3": "movable", "box4": "movable",
               "left_hand": "hand", "right_hand": "hand"}
    facts = {("supp", "table", "box3"), ("supp", "box3", "box4"), ("supp", "box4", "box3"),
             ("hand-free", "left_hand"), ("hand-free", "right_hand")}
    task = PlanningTask.build(ROBOT_ACTIONS, objects, facts, "(lifted box4)")
    result = solve(task.problem, timeout_s=30)
    assert result.status is PlanStatus.SOLVED, result.reason
    (action,) = (task.action_of(a) for a in result.plan)
    assert action.name == "lift-secured" and action.args[:2] == ("box4", "box3")


def test_the_planning_task_lifts_the_load_before_the_object_it_rests_on() -> None:
    objects = {"table": "item", "box3": "movable", "box4": "movable",
               "left_hand": "hand", "right_hand": "hand"}
    facts = {("supp", "table", "box3"), ("supp", "box3", "box4"),
             ("hand-free", "left_hand"), ("hand-free", "right_hand")}
    task = PlanningTask.build(ROBOT_ACTIONS, objects, facts, "(lifted box3)")
    result = solve(task.problem, timeout_s=30)
    assert result.status is PlanStatus.SOLVED, result.reason
    plan = tuple(task.action_of(a) for a in result.plan)
    assert [a.args[0] for a in plan] == ["box4", "box3"]
    assert progress(ROBOT_ACTIONS, facts, plan, "(lifted box3)", objects).valid


def test_grounding_decides_equalities_and_objects_that_are_their_own_reference() -> None:
    grounding = DOMAIN.grounding(TWO_BOXES)
    assert grounding.ground(GroundAction("push-to-side", ("a", "a", "right"))) is None
    operator = grounding.ground(GroundAction("push-to-side", ("a", "b", "right")))
    assert not any(p.is_equals() or "==" in str(p) for p in operator.preconditions)
    assert ("on-side", "a", "b", "right") in operator.add
    assert ("on-side", "a", "b", "front") in operator.delete
