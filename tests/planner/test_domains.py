"""The PDDL domains in domains/: each parses, round-trips through PDDLWriter, and solves
hand-written problems with the plans the thesis describes (Paus 2022, chapter 5)."""

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import pytest
from unified_planning.engines import ValidationResultStatus
from unified_planning.plans import ActionInstance, SequentialPlan
from unified_planning.shortcuts import PlanValidator

from planner.pddl.files import (
    DOMAINS_DIR,
    PddlText,
    domain_names,
    read_domain,
    read_problem_from_parts,
    read_problem_text,
    write_pddl,
)
from planner.pddl.symbolic import GroundAction, PlanStatus, plan_goal, solve

REPOSITORY = Path(__file__).resolve().parents[2]
HANDS = {"left_hand": "hand", "right_hand": "hand"}
FREE_HANDS = ["(hand-free left_hand)", "(hand-free right_hand)"]


@dataclass(frozen=True)
class Task:
    goal: str
    objects: Mapping[str, str]
    init: Sequence[str]


# The §5.2.4 experiment: bring large_box to the right of small_box; the sponge lies on
# small_box's right side, large_box on its left.
THESIS_PUSH = Task(
    goal="(on-side large_box small_box right)",
    objects={
        "large_box": "movable",
        "small_box": "movable",
        "sponge": "movable",
        "table": "item",
        **HANDS,
    },
    init=[
        "(on-side large_box small_box left)",
        "(occupies large_box small_box left)",
        "(on-side sponge small_box right)",
        "(occupies sponge small_box right)",
        "(free small_box front)",
        "(free small_box behind)",
    ],
)

# Figure 5.2: lift the coffee filters (box4) off the container (box3) beneath it.
PILE = {"box3": "movable", "box4": "movable", "table": "item", **HANDS}
PILE_INIT = ["(supp table box3)", "(supp box3 box4)", *FREE_HANDS]
TOP_DOWN = "(supp box4 box3)"  # box4 supports box3 from above

# One task per shipped domain; a new domain needs one here.
DOMAIN_TASKS = {
    "push-planning": THESIS_PUSH,
    "robot-actions": Task("(lifted box4)", PILE, PILE_INIT),
}


def domain_path(name: str) -> Path:
    return DOMAINS_DIR / f"{name}.pddl"


def plan_task(domain: str, task: Task):
    return plan_goal(domain_path(domain), task.goal, task.objects, task.init, timeout_s=30)


def is_valid(domain: str, task: Task, plan: Sequence[GroundAction]) -> bool:
    problem = read_problem_from_parts(domain_path(domain), task.goal, task.objects, task.init)
    instances = [
        ActionInstance(problem.action(a.name), [problem.object(n) for n in a.args]) for a in plan
    ]
    sequential = SequentialPlan(instances)
    with PlanValidator(problem_kind=problem.kind, plan_kind=sequential.kind) as validator:
        return validator.validate(problem, sequential).status is ValidationResultStatus.VALID


def test_domains_folder_is_the_repositorys():
    assert DOMAINS_DIR == REPOSITORY / "domains"
    assert set(domain_names()) == set(DOMAIN_TASKS)


@pytest.mark.parametrize("name", sorted(DOMAIN_TASKS))
def test_domain_parses_with_typed_actions(name):
    domain = read_domain(domain_path(name))
    assert domain.actions
    assert {"hand", "item", "movable", "side"} <= {t.name for t in domain.user_types}
    for action in domain.actions:
        assert all(p.type.is_user_type() for p in action.parameters), action.name


@pytest.mark.parametrize("name", sorted(DOMAIN_TASKS))
def test_domain_and_problem_round_trip_through_pddl_writer(name):
    task = DOMAIN_TASKS[name]
    problem = read_problem_from_parts(domain_path(name), task.goal, task.objects, task.init)
    domain_text, problem_text = write_pddl(problem)
    again = read_problem_text(
        PddlText(domain_text, "written domain"), PddlText(problem_text, "written problem")
    )
    # the writer appends "-problem" to the name and renames the variables of quantifiers
    # (?o becomes ?o_0); all else is preserved
    assert again.name.startswith(problem.name)
    again.name = problem.name
    assert [re.sub(r"\b(\w+)_0\b", r"\1", str(a)) for a in again.actions] == [
        str(a) for a in problem.actions]
    without_actions = again.clone(), problem.clone()
    for copy in without_actions:
        copy.clear_actions()
    assert without_actions[0] == without_actions[1]
    assert write_pddl(again) == (domain_text, problem_text)
    assert {a.name for a in again.actions} == {a.name for a in problem.actions}
    assert {f.name for f in again.fluents} == {f.name for f in problem.fluents}
    assert {o.name for o in again.all_objects} == {o.name for o in problem.all_objects}
    assert again.kind == problem.kind
    # the written problem plans like the original
    first, second = solve(problem, timeout_s=30), solve(again, timeout_s=30)
    assert first.status is second.status is PlanStatus.SOLVED
    assert len(first.plan) == len(second.plan)


@pytest.mark.parametrize("name", sorted(DOMAIN_TASKS))
def test_domain_solves_its_task_with_a_valid_plan(name):
    result = plan_task(name, DOMAIN_TASKS[name])
    assert result.status is PlanStatus.SOLVED, result.reason
    assert result.plan
    assert is_valid(name, DOMAIN_TASKS[name], result.plan)


# --- push-planning ---------------------------------------------------------------------


def test_make_side_free_has_the_three_argument_form_of_the_thesis_plan():
    action = read_domain(domain_path("push-planning")).action("make-side-free")
    assert [p.type.name for p in action.parameters] == ["movable", "item", "side"]


def test_thesis_push_to_side_task_frees_the_side_before_the_final_push():
    result = plan_task("push-planning", THESIS_PUSH)
    assert result.status is PlanStatus.SOLVED, result.reason
    names = [a.name for a in result.plan]
    assert result.plan[-1] == GroundAction("push-to-side", ("large_box", "small_box", "right"))
    free = result.plan.index(GroundAction("make-side-free", ("sponge", "small_box", "right")))
    assert free < len(names) - 1
    assert "make-side-free" not in names[free + 1 :]


def test_the_thesis_three_step_plan_is_valid_too():
    thesis_plan = [
        GroundAction("make-side-free", ("sponge", "small_box", "right")),
        GroundAction("push-to-side", ("large_box", "small_box", "behind")),
        GroundAction("push-to-side", ("large_box", "small_box", "right")),
    ]
    assert is_valid("push-planning", THESIS_PUSH, thesis_plan)
    # ... while pushing without freeing the side first is not
    assert not is_valid("push-planning", THESIS_PUSH, thesis_plan[1:])


def test_a_side_nothing_can_clear_makes_the_task_unsolvable():
    # right is not free but no known object occupies it: nothing to push away
    task = Task(
        THESIS_PUSH.goal, THESIS_PUSH.objects, ["(free small_box front)", "(free small_box behind)"]
    )
    assert plan_task("push-planning", task).status is PlanStatus.UNSOLVABLE


def test_goal_already_on_side_needs_no_action():
    task = Task("(on-side sponge small_box right)", THESIS_PUSH.objects, THESIS_PUSH.init)
    result = plan_task("push-planning", task)
    assert result.status is PlanStatus.SOLVED and result.plan == ()


# --- robot-actions: one hand or two -------------------------------------------------------


@pytest.mark.parametrize(
    ("goal", "one_hand"), [("(lifted box4)", "lift"), ("(pushed box4)", "push")]
)
def test_top_down_support_makes_the_planner_secure_with_the_other_hand(goal, one_hand):
    secured = plan_task("robot-actions", Task(goal, PILE, [*PILE_INIT, TOP_DOWN]))
    assert secured.status is PlanStatus.SOLVED, secured.reason
    (action,) = secured.plan
    assert action.name == f"{one_hand}-secured"
    target, under, hand, securing = action.args
    assert (target, under) == ("box4", "box3")
    assert {hand, securing} == {"left_hand", "right_hand"}


@pytest.mark.parametrize(
    ("goal", "one_hand"), [("(lifted box4)", "lift"), ("(pushed box4)", "push")]
)
def test_without_top_down_support_one_hand_suffices(goal, one_hand):
    single = plan_task("robot-actions", Task(goal, PILE, PILE_INIT))
    assert single.status is PlanStatus.SOLVED, single.reason
    (action,) = single.plan
    assert action.name == one_hand
    assert action.args[:2] == ("box4", "box3")


def test_secured_lift_needs_two_distinct_free_hands():
    one_hand = {"box3": "movable", "box4": "movable", "table": "item", "right_hand": "hand"}
    init = ["(supp table box3)", "(supp box3 box4)", TOP_DOWN, "(hand-free right_hand)"]
    result = plan_task("robot-actions", Task("(lifted box4)", one_hand, init))
    assert result.status is PlanStatus.UNSOLVABLE


def test_lifted_object_is_held_and_its_hand_busy():
    task = Task("(and (lifted box4) (supp right_hand box4))", PILE, PILE_INIT)
    result = plan_task("robot-actions", task)
    assert result.status is PlanStatus.SOLVED
    assert result.plan == (GroundAction("lift", ("box4", "box3", "right_hand")),)
    # with the right hand already busy the same goal is out of reach
    busy = Task(task.goal, PILE, [*PILE_INIT[:2], "(hand-free left_hand)"])
    assert plan_task("robot-actions", busy).status is PlanStatus.UNSOLVABLE


def test_the_bottom_of_a_stack_is_lifted_only_after_its_load():
    # Listing 1 alone would lift box3 with box4 still on it
    result = plan_task("robot-actions", Task("(lifted box3)", PILE, PILE_INIT))
    assert result.status is PlanStatus.SOLVED, result.reason
    assert [(a.name, a.args[:2]) for a in result.plan] == [
        ("lift", ("box4", "box3")), ("lift", ("box3", "table"))]
    assert len({a.args[2] for a in result.plan}) == 2  # the load stays in the first hand


def test_with_one_hand_free_the_load_is_handed_over_first():
    init = ["(supp table box3)", "(supp box3 box4)", "(hand-free right_hand)"]
    one_hand = {"box3": "movable", "box4": "movable", "table": "item", "right_hand": "hand"}
    task = Task("(lifted box3)", one_hand, init)
    result = plan_task("robot-actions", task)
    assert result.status is PlanStatus.SOLVED, result.reason
    assert result.plan == (GroundAction("lift", ("box4", "box3", "right_hand")),
                           GroundAction("hand-over", ("box4", "right_hand")),
                           GroundAction("lift", ("box3", "table", "right_hand")))
    assert is_valid("robot-actions", task, result.plan)
    # without the hand-over the hand still holds box4
    assert not is_valid("robot-actions", task, result.plan[::2])


def test_the_bottom_of_a_stack_of_three_needs_a_hand_over_with_two_hands():
    objects = {**PILE, "cup": "movable"}
    init = [*PILE_INIT, "(supp box4 cup)"]
    task = Task("(lifted box3)", objects, init)
    result = plan_task("robot-actions", task)
    assert result.status is PlanStatus.SOLVED, result.reason
    assert [a.name for a in result.plan].count("hand-over") == 1
    assert [a.args[0] for a in result.plan if a.name == "lift"] == ["cup", "box4", "box3"]
    assert is_valid("robot-actions", task, result.plan)


def test_a_hand_over_needs_a_lifted_object_in_that_hand():
    init = ["(supp table box3)", "(supp right_hand box4)", "(hand-free left_hand)"]
    task = Task("(hand-free right_hand)", PILE, init)
    assert plan_task("robot-actions", task).status is PlanStatus.UNSOLVABLE  # not lifted
    lifted = Task(task.goal, PILE, [*init, "(lifted box4)"])
    assert plan_task("robot-actions", lifted).plan == (
        GroundAction("hand-over", ("box4", "right_hand")),)


def test_a_secured_lift_may_carry_only_what_it_secures():
    # box4 holds box3 from above and also carries a cup: the cup must go first
    objects = {**PILE, "cup": "movable", "third_hand": "hand"}
    init = [*PILE_INIT, TOP_DOWN, "(supp box4 cup)", "(hand-free third_hand)"]
    result = plan_task("robot-actions", Task("(lifted box4)", objects, init))
    assert result.status is PlanStatus.SOLVED, result.reason
    assert [a.name for a in result.plan] == ["lift", "lift-secured"]
    assert result.plan[0].args[:2] == ("cup", "box4")
    assert is_valid("robot-actions", Task("(lifted box4)", objects, init), result.plan)
