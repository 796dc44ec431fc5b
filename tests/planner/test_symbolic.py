"""Symbolic planning (planner.pddl.symbolic, planner.pddl.files, planner.pddl.engines) and the
`stacktamp plan` command, on standard benchmark problems and tiny hand-written ones."""

import dataclasses
import re
from pathlib import Path

import pytest
from unified_planning.engines import ValidationResultStatus
from unified_planning.plans import ActionInstance, SequentialPlan
from unified_planning.shortcuts import PlanValidator

from perception.errors import InputError
from planner import cli
from planner.pddl.engines import available_engines, compile_for
from planner.pddl.files import PddlText, read_problem, read_problem_text, resolve_domain
from planner.pddl.symbolic import (
    GroundAction,
    PlanResult,
    PlanStatus,
    plan_files,
    plan_goal,
    solve,
)

BENCHMARKS = Path(__file__).resolve().parent / "pddl-benchmarks"

# Small instances: pyperplan solves each in well under a second.
BENCHMARK_TASKS = [
    ("blocks", "task01"),
    ("blocks", "task02"),
    ("blocks", "task04"),
    ("gripper", "task01"),
    ("gripper", "task02"),
    ("logistics", "task01"),
    ("logistics", "task02"),
]

UNSOLVABLE_DOMAIN = """
(define (domain switches)
  (:requirements :strips :typing)
  (:types switch)
  (:predicates (on ?s - switch) (powered))
  (:action flip
    :parameters (?s - switch)
    :precondition (powered)
    :effect (on ?s)))
"""

UNSOLVABLE_PROBLEM = """
(define (problem dark) (:domain switches)
  (:objects lamp - switch)
  (:init)
  (:goal (on lamp)))
"""

NUMERIC_DOMAIN = """
(define (domain counter)
  (:requirements :strips :numeric-fluents)
  (:functions (count))
  (:action step :parameters () :precondition (< (count) 3)
    :effect (increase (count) 1)))
"""

NUMERIC_PROBLEM = """
(define (problem three) (:domain counter)
  (:init (= (count) 0))
  (:goal (>= (count) 3)))
"""


def benchmark(domain: str, task: str) -> tuple[Path, Path]:
    return BENCHMARKS / domain / "domain.pddl", BENCHMARKS / domain / f"{task}.pddl"


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def assert_valid(domain_path: Path, problem_path: Path, result: PlanResult) -> None:
    """Independent of solve(): rebuild the plan from its names and validate it."""
    problem = read_problem(domain_path, problem_path)
    plan = SequentialPlan(
        [
            ActionInstance(problem.action(a.name), [problem.object(n) for n in a.args])
            for a in result.plan
        ]
    )
    with PlanValidator(problem_kind=problem.kind, plan_kind=plan.kind) as validator:
        assert validator.validate(problem, plan).status is ValidationResultStatus.VALID


@pytest.mark.parametrize(("domain", "task"), BENCHMARK_TASKS)
def test_benchmark_problems_are_solved_with_valid_plans(domain, task):
    domain_path, problem_path = benchmark(domain, task)
    result = plan_files(domain_path, problem_path, timeout_s=30)
    assert result.status is PlanStatus.SOLVED, result.reason
    assert result.plan and result.engine == "pyperplan"
    assert result.planning_time_s > 0
    assert_valid(domain_path, problem_path, result)


def test_every_installed_engine_solves_blocksworld():
    domain_path, problem_path = benchmark("blocks", "task01")
    for engine in available_engines():
        result = plan_files(domain_path, problem_path, engine=engine, timeout_s=30)
        assert result.status is PlanStatus.SOLVED, (engine, result.reason)
        assert_valid(domain_path, problem_path, result)


def test_unsolvable_problem_gives_unsolvable(tmp_path):
    domain = write(tmp_path, "domain.pddl", UNSOLVABLE_DOMAIN)
    problem = write(tmp_path, "problem.pddl", UNSOLVABLE_PROBLEM)
    result = plan_files(domain, problem, timeout_s=30)
    assert result.status is PlanStatus.UNSOLVABLE
    assert result.plan == ()
    assert result.reason and "\n" not in result.reason


def test_constant_goals_are_simplified_before_the_engine(tmp_path):
    """A `()` in a goal conjunction reads as true, which pyperplan refused with an internal
    error (found by the PDDL fuzz test); `(or)` is false: unsolvable, not an error."""
    domain_path, _ = benchmark("blocks", "task01")
    problem = ("(define (problem b) (:domain BLOCKS) (:objects A B - block) (:INIT (CLEAR A) "
               "(CLEAR B) (ONTABLE A) (ONTABLE B) (HANDEMPTY)) (:goal (AND {} (ON A B))))")
    for empty, status in (("()", PlanStatus.SOLVED), ("(or)", PlanStatus.UNSOLVABLE)):
        path = write(tmp_path, "problem.pddl", problem.format(empty))
        result = plan_files(domain_path, path, timeout_s=30)
        assert result.status is status, result.reason
        if status is PlanStatus.SOLVED:
            assert_valid(domain_path, path, result)


def test_same_problem_from_strings_gives_same_result():
    problem = read_problem_text(
        PddlText(UNSOLVABLE_DOMAIN, "test domain"), PddlText(UNSOLVABLE_PROBLEM, "test problem")
    )
    assert solve(problem, timeout_s=30).status is PlanStatus.UNSOLVABLE


def test_goal_string_with_objects_and_init_facts():
    domain_path, _ = benchmark("blocks", "task01")
    result = plan_goal(
        domain_path,
        "(and (on a b) (on b c))",
        {"a": "block", "b": "block", "c": "block"},
        ["(clear a)", "(clear b)", "(clear c)", "(handempty)"]
        + [f"(ontable {name})" for name in "abc"],
        timeout_s=30,
    )
    assert result.status is PlanStatus.SOLVED, result.reason
    assert [a.name for a in result.plan][-2:] == ["pick-up", "stack"]
    assert result.plan[-1] == GroundAction("stack", ("a", "b"))


def test_goal_already_true_gives_empty_solved_plan():
    domain_path, _ = benchmark("blocks", "task01")
    result = plan_goal(
        domain_path, "(clear a)", {"a": "block"}, ["(clear a)", "(ontable a)", "(handempty)"]
    )
    assert result.status is PlanStatus.SOLVED and result.plan == ()


def test_timeout_is_enforced_and_never_hangs():
    domain_path, problem_path = benchmark("depot", "task03")  # about 0.7 s with pyperplan
    result = plan_files(domain_path, problem_path, timeout_s=0.01)
    assert result.status is PlanStatus.TIMEOUT
    assert result.plan == ()
    assert result.planning_time_s < 5.0
    assert "0.01 s" in result.reason


def test_unsupported_feature_is_named(tmp_path):
    problem = read_problem_text(
        PddlText(NUMERIC_DOMAIN, "numeric domain"), PddlText(NUMERIC_PROBLEM, "numeric problem")
    )
    result = solve(problem, timeout_s=30)
    assert result.status is PlanStatus.UNSUPPORTED
    assert "NUMERIC" in result.reason


def test_quantifiers_negative_preconditions_and_equality_are_compiled_away_for_pyperplan():
    problem = read_problem_text(
        PddlText(resolve_domain("robot-actions").read_text(), "robot-actions"),
        PddlText(
            """(define (problem p) (:domain robot-actions)
                 (:objects a - movable table - item h1 h2 - hand)
                 (:init (supp table a) (hand-free h1) (hand-free h2))
                 (:goal (lifted a)))""",
            "test problem",
        ),
    )
    assert {"NEGATIVE_CONDITIONS", "EQUALITIES", "UNIVERSAL_CONDITIONS"} <= problem.kind.features
    compilation = compile_for(problem, "pyperplan")
    assert compilation.supported and not compilation.missing
    assert compilation.steps == ("up_quantifiers_remover", "up_disjunctive_conditions_remover",
                                 "up_grounder", "up_negative_conditions_remover")
    result = solve(problem, timeout_s=30)
    assert result.status is PlanStatus.SOLVED
    assert result.plan[0].name == "lift" and result.plan[0].args[:2] == ("a", "table")


def test_unknown_engine_lists_installed_ones():
    domain_path, problem_path = benchmark("blocks", "task01")
    with pytest.raises(InputError, match="pyperplan"):
        plan_files(domain_path, problem_path, engine="no-such-planner")


@pytest.mark.parametrize("timeout_s", [0, -1.0])
def test_non_positive_timeout_is_rejected(timeout_s):
    domain_path, problem_path = benchmark("blocks", "task01")
    with pytest.raises(InputError, match="timeout"):
        plan_files(domain_path, problem_path, timeout_s=timeout_s)


def test_missing_file_is_named(tmp_path):
    domain_path, _ = benchmark("blocks", "task01")
    missing = tmp_path / "nope.pddl"
    with pytest.raises(InputError, match="nope.pddl"):
        read_problem(domain_path, missing)


def test_syntax_error_names_file_and_line(tmp_path):
    domain_path, problem_path = benchmark("blocks", "task01")
    broken = write(tmp_path, "broken.pddl", problem_path.read_text().rstrip().rstrip(")"))
    with pytest.raises(InputError, match=r"broken\.pddl.*line \d+"):
        read_problem(domain_path, broken)


def test_results_are_frozen_and_actions_print_as_pddl():
    action = GroundAction("pick-up", ("b",))
    assert str(action) == "(pick-up b)"
    assert str(GroundAction("noop")) == "(noop)"
    with pytest.raises(dataclasses.FrozenInstanceError):
        action.name = "put-down"


# --- stacktamp plan -------------------------------------------------------------------


@pytest.fixture
def run_cli(capsys):
    """planner.cli.main on `stacktamp plan ARGV`."""

    def run(*argv: str) -> tuple[int, str, str]:
        status = cli.main(["plan", *map(str, argv)])
        out, err = capsys.readouterr()
        assert "Traceback" not in err
        return status, out, err

    return run


def test_cli_prints_plan_and_exits_0(run_cli):
    domain_path, problem_path = benchmark("blocks", "task01")
    status, out, err = run_cli(domain_path, problem_path, "--timeout-s", "30")
    assert status == 0, err
    lines = out.splitlines()
    assert lines and all(
        re.fullmatch(r"\((pick-up|put-down|stack|unstack)( \w+)+\)", x) for x in lines
    )


def test_cli_accepts_a_shipped_domain_name(run_cli, tmp_path):
    problem = write(
        tmp_path,
        "push.pddl",
        """(define (problem p) (:domain push-planning)
             (:objects a b - movable table - item)
             (:init (free b left))
             (:goal (on-side a b left)))""",
    )
    status, out, _ = run_cli("push-planning", problem)
    assert status == 0
    assert out.splitlines() == ["(push-to-side a b left)"]


def test_cli_unsolvable_exits_3_with_one_line_reason(run_cli, tmp_path):
    domain = write(tmp_path, "domain.pddl", UNSOLVABLE_DOMAIN)
    problem = write(tmp_path, "problem.pddl", UNSOLVABLE_PROBLEM)
    status, out, err = run_cli(domain, problem)
    assert status == 3
    assert out == ""
    assert len(err.strip().splitlines()) == 1 and "unsolvable" in err


def test_cli_timeout_exits_3(run_cli):
    domain_path, problem_path = benchmark("depot", "task03")
    status, _, err = run_cli(domain_path, problem_path, "--timeout-s", "0.01")
    assert status == 3
    assert "timeout" in err


def test_cli_missing_file_exits_2(run_cli, tmp_path):
    domain_path, _ = benchmark("blocks", "task01")
    status, _, err = run_cli(domain_path, tmp_path / "missing.pddl")
    assert status == 2
    assert "missing.pddl" in err


def test_cli_syntax_error_exits_2_naming_file_and_line(run_cli, tmp_path):
    domain_path, problem_path = benchmark("blocks", "task01")
    broken = write(
        tmp_path, "domain.pddl", domain_path.read_text().replace(":parameters", ":params", 1)
    )
    status, _, err = run_cli(broken, problem_path)
    assert status == 2
    assert str(broken) in err and "line" in err


def test_cli_unknown_engine_exits_2_listing_engines(run_cli):
    domain_path, problem_path = benchmark("blocks", "task01")
    status, _, err = run_cli(domain_path, problem_path, "--engine", "nonesuch")
    assert status == 2
    assert "nonesuch" in err and "pyperplan" in err


def test_cli_unsupported_problem_exits_2(run_cli, tmp_path):
    domain = write(tmp_path, "domain.pddl", NUMERIC_DOMAIN)
    problem = write(tmp_path, "problem.pddl", NUMERIC_PROBLEM)
    status, out, err = run_cli(domain, problem)
    assert status == 2
    assert out == "" and "NUMERIC" in err


@pytest.mark.parametrize(
    ("goal", "first_action"),
    [
        ("(exists (?h - hand) (supp ?h a))", "lift"),
        ("(or (lifted a) (pushed a))", None),
    ],
)
def test_quantified_and_disjunctive_goals_are_compiled_away(goal, first_action):
    result = plan_goal(
        resolve_domain("robot-actions"),
        goal,
        {"a": "movable", "table": "item", "h1": "hand", "h2": "hand"},
        ["(supp table a)", "(hand-free h1)", "(hand-free h2)"],
        timeout_s=30,
    )
    assert result.status is PlanStatus.SOLVED, result.reason
    assert len(result.plan) == 1
    assert first_action is None or result.plan[0].name == first_action
