"""Symbolic planning: solve a PDDL problem with a unified-planning engine, under a timeout,
and validate the plan.

    result = plan_files("domains/push-planning.pddl", "task.pddl", timeout_s=10)
    if result.status is PlanStatus.SOLVED:
        for action in result.plan:
            print(action)            # (push-to-side large_box small_box right)

The engine runs in a forked child process that is killed when the timeout passes
(pyperplan ignores unified-planning's timeout argument), so a call never hangs.
Features the engine lacks (pyperplan: negative preconditions, equality) are compiled
away first (`planner.pddl.engines`); the plan is mapped back to the original actions
and checked by unified-planning's plan validator against the original problem.
"""

import multiprocessing
import time
import warnings
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from enum import Enum
from pathlib import Path

from unified_planning.engines import PlanGenerationResultStatus, ValidationResultStatus
from unified_planning.model import Problem
from unified_planning.plans import ActionInstance, SequentialPlan
from unified_planning.shortcuts import get_environment

from perception.errors import InputError
from planner.pddl.engines import compile_for, require_engine
from planner.pddl.files import PddlText, read_problem, read_problem_from_parts

__all__ = [
    "DEFAULT_ENGINE",
    "DEFAULT_TIMEOUT_S",
    "GroundAction",
    "PlanResult",
    "PlanStatus",
    "plan_files",
    "plan_goal",
    "solve",
]

DEFAULT_ENGINE = "pyperplan"
DEFAULT_TIMEOUT_S = 60.0


class PlanStatus(Enum):
    """How a planning call ended (after unified-planning's PlanGenerationResultStatus)."""

    SOLVED = "solved"  # a plan was found and the validator accepted it
    UNSOLVABLE = "unsolvable"  # the engine found that no plan exists
    TIMEOUT = "timeout"  # no answer within the time limit
    ERROR = "error"  # the engine failed, or returned a plan that does not validate
    UNSUPPORTED = "unsupported"  # the problem uses features the engine cannot handle


@dataclass(frozen=True)
class GroundAction:
    """An action with its arguments (object names), e.g. ``(pick-up b)``."""

    name: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return "(" + " ".join((self.name, *self.args)) + ")"


@dataclass(frozen=True)
class PlanResult:
    """Outcome of a planning call.

    plan: the actions in order (empty unless SOLVED; empty and SOLVED when the goal
    holds initially). planning_time_s: wall time of compiling and solving [s].
    reason: one line saying what happened. engine: the engine's name.
    """

    status: PlanStatus
    plan: tuple[GroundAction, ...]
    planning_time_s: float
    reason: str
    engine: str

    @property
    def solved(self) -> bool:
        return self.status is PlanStatus.SOLVED


_STATUS = {
    PlanGenerationResultStatus.SOLVED_SATISFICING: PlanStatus.SOLVED,
    PlanGenerationResultStatus.SOLVED_OPTIMALLY: PlanStatus.SOLVED,
    PlanGenerationResultStatus.UNSOLVABLE_PROVEN: PlanStatus.UNSOLVABLE,
    PlanGenerationResultStatus.UNSOLVABLE_INCOMPLETELY: PlanStatus.UNSOLVABLE,
    PlanGenerationResultStatus.TIMEOUT: PlanStatus.TIMEOUT,
    PlanGenerationResultStatus.MEMOUT: PlanStatus.ERROR,
    PlanGenerationResultStatus.INTERNAL_ERROR: PlanStatus.ERROR,
    PlanGenerationResultStatus.UNSUPPORTED_PROBLEM: PlanStatus.UNSUPPORTED,
    PlanGenerationResultStatus.INTERMEDIATE: PlanStatus.ERROR,
}

_REASON = {
    PlanGenerationResultStatus.UNSOLVABLE_PROVEN: "no plan exists (search space exhausted)",
    PlanGenerationResultStatus.UNSOLVABLE_INCOMPLETELY: (
        "no plan found (the engine reports its search as incomplete)"
    ),
    PlanGenerationResultStatus.TIMEOUT: "the engine stopped at its time limit",
    PlanGenerationResultStatus.MEMOUT: "the engine ran out of memory",
    PlanGenerationResultStatus.INTERNAL_ERROR: "the engine reported an internal error",
    PlanGenerationResultStatus.UNSUPPORTED_PROBLEM: "the engine does not support this problem",
    PlanGenerationResultStatus.INTERMEDIATE: "the engine returned only an intermediate result",
}


# What the child process sends back: (status, plan as (name, args) pairs, reason).
_Outcome = tuple[PlanStatus, tuple[tuple[str, tuple[str, ...]], ...], str]


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _run_engine(problem: Problem, engine: str, timeout_s: float) -> _Outcome:
    """Compile and solve in this process; the plan is in the original problem's terms."""
    environment = get_environment()
    environment.credits_stream = None
    compilation = compile_for(problem, engine)
    if any(goal.is_false() for goal in compilation.problem.goals):
        return (PlanStatus.UNSOLVABLE, (), "the goal is false in every state (e.g. (or))")
    if not compilation.supported:
        missing = ", ".join(sorted(compilation.missing)) or "unknown features"
        return (PlanStatus.UNSUPPORTED, (), f"engine {engine} does not support: {missing}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # e.g. "Pyperplan does not support timeout."
        with environment.factory.OneshotPlanner(name=engine) as planner:
            result = planner.solve(compilation.problem, timeout=timeout_s)
    status = _STATUS.get(result.status, PlanStatus.ERROR)
    if status is not PlanStatus.SOLVED:
        reason = _REASON.get(result.status, f"engine status {result.status.name}")
        return (status, (), reason)
    if not isinstance(result.plan, SequentialPlan):
        return (PlanStatus.ERROR, (), f"engine returned a {type(result.plan).__name__}")
    actions = []
    for compiled in result.plan.actions:
        original = compilation.map_back(compiled)
        if original is None:  # an action the compilers added, with no original
            continue
        args = tuple(parameter.object().name for parameter in original.actual_parameters)
        actions.append((original.action.name, args))
    return (PlanStatus.SOLVED, tuple(actions), "")


def _child(connection, problem: Problem, engine: str, timeout_s: float) -> None:
    try:
        outcome: _Outcome = _run_engine(problem, engine, timeout_s)
    except Exception as error:  # report any engine failure to the parent
        outcome = (PlanStatus.ERROR, (), f"{type(error).__name__}: {_one_line(error)}")
    connection.send(outcome)
    connection.close()


def _solve_in_child(problem: Problem, engine: str, timeout_s: float) -> _Outcome:
    context = multiprocessing.get_context("fork")  # the child inherits the parsed problem
    receiver, sender = context.Pipe(duplex=False)
    process = context.Process(target=_child, args=(sender, problem, engine, timeout_s), daemon=True)
    process.start()
    sender.close()
    try:
        if receiver.poll(timeout_s):
            try:
                return receiver.recv()
            except EOFError:
                process.join(1.0)
                return (
                    PlanStatus.ERROR,
                    (),
                    f"engine process died (exit code {process.exitcode})",
                )
        return (PlanStatus.TIMEOUT, (), f"no plan within the time limit of {timeout_s:g} s")
    finally:
        receiver.close()
        if process.is_alive():
            process.terminate()
            process.join(1.0)
            if process.is_alive():
                process.kill()
        process.join()


def _validate(problem: Problem, actions: Iterable[tuple[str, tuple[str, ...]]]) -> str | None:
    """None if the plan is valid for `problem`, else why not."""
    try:
        instances = [
            ActionInstance(problem.action(name), [problem.object(arg) for arg in args])
            for name, args in actions
        ]
        plan = SequentialPlan(instances)
        environment = get_environment()
        with environment.factory.PlanValidator(
            problem_kind=problem.kind, plan_kind=plan.kind
        ) as validator:
            result = validator.validate(problem, plan)
    except Exception as error:
        return f"the plan could not be validated ({type(error).__name__}: {_one_line(error)})"
    if result.status is ValidationResultStatus.VALID:
        return None
    return _one_line(result.reason or f"validator status {result.status.name}")


def solve(
    problem: Problem, *, engine: str = DEFAULT_ENGINE, timeout_s: float = DEFAULT_TIMEOUT_S
) -> PlanResult:
    """Plan for a parsed problem. Raises `InputError` for an unknown engine or a
    non-positive timeout; every other outcome is a `PlanResult`."""
    require_engine(engine)
    if not timeout_s > 0:
        raise InputError(f"timeout_s must be a positive number of seconds, got {timeout_s!r}.")
    start = time.perf_counter()
    status, actions, reason = _solve_in_child(problem, engine, float(timeout_s))
    elapsed_s = time.perf_counter() - start
    if status is PlanStatus.SOLVED:
        invalid = _validate(problem, actions)
        if invalid is not None:
            status, reason = PlanStatus.ERROR, f"{engine} returned an invalid plan: {invalid}"
        else:
            reason = f"plan of {len(actions)} actions found and validated"
    plan = tuple(GroundAction(name, args) for name, args in actions)
    return PlanResult(
        status=status,
        plan=plan if status is PlanStatus.SOLVED else (),
        planning_time_s=elapsed_s,
        reason=_one_line(reason),
        engine=engine,
    )


def plan_files(
    domain_path: str | Path,
    problem_path: str | Path,
    *,
    engine: str = DEFAULT_ENGINE,
    timeout_s: float = DEFAULT_TIMEOUT_S,
) -> PlanResult:
    """Plan for a domain file and a problem file (`InputError` if they do not read)."""
    require_engine(engine)
    return solve(read_problem(domain_path, problem_path), engine=engine, timeout_s=timeout_s)


def plan_goal(
    domain: str | Path | PddlText,
    goal: str,
    objects: Mapping[str, str],
    init: Iterable[str],
    *,
    engine: str = DEFAULT_ENGINE,
    timeout_s: float = DEFAULT_TIMEOUT_S,
) -> PlanResult:
    """Plan for a goal expression (a scenario's ``task.goal``) over typed objects
    (name -> type) and initial facts, e.g. those grounded from a scene."""
    require_engine(engine)
    problem = read_problem_from_parts(domain, goal, objects, init)
    return solve(problem, engine=engine, timeout_s=timeout_s)
