"""Planning engines installed with unified-planning, and what each one supports.

An engine declares the problem features it supports (`supported_kind()`); a problem
that uses more is first rewritten by unified-planning's compilers, one per missing
feature group, in `COMPILATION_STEPS` order. What still is not supported afterwards is
reported by name (`Compilation.missing`).
"""

from collections.abc import Callable
from dataclasses import dataclass

from unified_planning.engines import CompilationKind
from unified_planning.engines.mixins import OneshotPlannerMixin
from unified_planning.model import Problem, ProblemKind
from unified_planning.plans import ActionInstance
from unified_planning.shortcuts import get_environment

from perception.errors import InputError

__all__ = [
    "COMPILATION_STEPS",
    "Compilation",
    "CompilationStep",
    "available_engines",
    "compile_for",
    "engine_kind",
    "require_engine",
    "simplified_goals",
]


@dataclass(frozen=True)
class CompilationStep:
    """Remove `features` from a problem with the compiler `compiler` (a unified-planning
    engine name) of kind `kind`."""

    features: frozenset[str]
    kind: CompilationKind
    compiler: str


COMPILATION_STEPS: tuple[CompilationStep, ...] = (
    CompilationStep(
        frozenset({"EXISTENTIAL_CONDITIONS", "UNIVERSAL_CONDITIONS", "FORALL_EFFECTS"}),
        CompilationKind.QUANTIFIERS_REMOVING,
        "up_quantifiers_remover",
    ),
    CompilationStep(
        frozenset({"CONDITIONAL_EFFECTS"}),
        CompilationKind.CONDITIONAL_EFFECTS_REMOVING,
        "up_conditional_effects_remover",
    ),
    CompilationStep(
        frozenset({"DISJUNCTIVE_CONDITIONS"}),
        CompilationKind.DISJUNCTIVE_CONDITIONS_REMOVING,
        "up_disjunctive_conditions_remover",
    ),
    # Grounding evaluates (= ?a ?b) on the objects, which removes equalities.
    CompilationStep(frozenset({"EQUALITIES"}), CompilationKind.GROUNDING, "up_grounder"),
    CompilationStep(
        frozenset({"NEGATIVE_CONDITIONS"}),
        CompilationKind.NEGATIVE_CONDITIONS_REMOVING,
        "up_negative_conditions_remover",
    ),
)


def _quiet_environment():
    environment = get_environment()
    environment.credits_stream = None  # engines print their credits on creation otherwise
    return environment


def available_engines() -> tuple[str, ...]:
    """Names of the installed one-shot planners, e.g. ``("pyperplan", "pyperplan-opt")``."""
    factory = _quiet_environment().factory
    return tuple(
        name for name in factory.engines if issubclass(factory.engine(name), OneshotPlannerMixin)
    )


def require_engine(name: str) -> str:
    """`name` if it is an installed one-shot planner, else an `InputError` listing them."""
    engines = available_engines()
    if name not in engines:
        raise InputError(
            f"unknown planning engine {name!r}. Installed engines: {', '.join(engines)}. "
            "Others (e.g. fast-downward) become available when their unified-planning "
            "package (up-fast-downward) is installed."
        )
    return name


def engine_kind(name: str) -> ProblemKind:
    """The problem kind the engine `name` declares it supports."""
    return _quiet_environment().factory.engine(require_engine(name)).supported_kind()


@dataclass(frozen=True)
class Compilation:
    """A problem rewritten for an engine.

    problem: what the engine is given. steps: the compilers applied, in order.
    supported: whether the engine supports `problem`. missing: the features of `problem`
    it does not support (empty when `supported`). map_back: turns an action of
    `problem`'s plans into one of the original problem (None for an action a compiler
    added that has no original).
    """

    problem: Problem
    steps: tuple[str, ...]
    supported: bool
    missing: frozenset[str]
    map_back: Callable[[ActionInstance], ActionInstance | None]


def _identity(action: ActionInstance) -> ActionInstance:
    return action


def simplified_goals(problem: Problem) -> Problem:
    """`problem` with its goals simplified, true ones dropped: a `()` in a goal conjunction
    reads as the constant true, which no engine accepts (pyperplan raises on it)."""
    simplify = problem.environment.simplifier.simplify
    goals = [simplify(goal) for goal in problem.goals]
    if goals == list(problem.goals):
        return problem
    simplified = problem.clone()
    simplified.clear_goals()
    for goal in goals:
        if not goal.is_true():
            simplified.add_goal(goal)
    return simplified


def compile_for(problem: Problem, engine: str) -> Compilation:
    """Rewrite `problem` until `engine` supports it, or until no compiler helps; its goals
    simplified first (`simplified_goals`)."""
    factory = _quiet_environment().factory
    engine_class = factory.engine(require_engine(engine))
    supported = engine_class.supported_kind().features
    map_backs: list[Callable[[ActionInstance], ActionInstance | None]] = []
    steps: list[str] = []
    current = simplified_goals(problem)
    kind = current.kind  # computed from the whole problem each time it is asked for
    for step in COMPILATION_STEPS:
        needed = (kind.features & step.features) - supported
        if not needed:
            continue
        compiler = factory.Compiler(name=step.compiler)
        if not compiler.supports(kind):
            continue
        result = compiler.compile(current, step.kind)
        current = result.problem
        kind = current.kind
        map_backs.append(result.map_back_action_instance)
        steps.append(step.compiler)

    def map_back(action: ActionInstance) -> ActionInstance | None:
        mapped: ActionInstance | None = action
        for function in reversed(map_backs):
            if mapped is None:
                return None
            mapped = function(mapped)
        return mapped

    ok = bool(engine_class.supports(kind))
    return Compilation(
        problem=current,
        steps=tuple(steps),
        supported=ok,
        missing=frozenset() if ok else frozenset(kind.features - supported),
        map_back=map_back if map_backs else _identity,
    )
