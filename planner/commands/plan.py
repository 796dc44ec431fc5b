"""`stacktamp plan DOMAIN PROBLEM`: plain PDDL planning, one action per line."""

import argparse
import sys

from planner.pddl.files import resolve_domain
from planner.pddl.symbolic import DEFAULT_ENGINE, DEFAULT_TIMEOUT_S, PlanStatus, plan_files

EXIT_SOLVED = 0
EXIT_FAILURE = 1
EXIT_BAD_INPUT = 2
EXIT_NO_PLAN = 3

_EXIT = {
    PlanStatus.SOLVED: EXIT_SOLVED,
    PlanStatus.UNSOLVABLE: EXIT_NO_PLAN,
    PlanStatus.TIMEOUT: EXIT_NO_PLAN,
    PlanStatus.UNSUPPORTED: EXIT_BAD_INPUT,
    PlanStatus.ERROR: EXIT_FAILURE,
}


def run(args: argparse.Namespace) -> int:
    result = plan_files(
        resolve_domain(args.domain), args.problem, engine=args.engine, timeout_s=args.timeout_s
    )
    if result.status is PlanStatus.SOLVED:
        for action in result.plan:
            print(action)
        return EXIT_SOLVED
    print(f"stacktamp: {result.status.value}: {result.reason}", file=sys.stderr)
    return _EXIT[result.status]


def _positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got {text}")
    return value


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "plan",
        help="solve a PDDL problem and print the plan",
        description=(
            "Solves a PDDL problem (STRIPS with typing, negative preconditions, equality; "
            "quantifiers and disjunctions are compiled away where the engine needs it) and "
            "prints the validated plan, one action per line, e.g. '(pick-up b)'. Exit "
            "status: 0 solved, 3 no plan (unsolvable or timeout; the reason goes to "
            "stderr), 2 bad input (unreadable file, PDDL error, unknown engine, a problem "
            "the engine does not support), 1 engine failure."
        ),
    )
    parser.add_argument(
        "domain",
        help="PDDL domain file, or the name of a domain in domains/ (e.g. push-planning)",
    )
    parser.add_argument("problem", help="PDDL problem file")
    parser.add_argument(
        "--engine",
        default=DEFAULT_ENGINE,
        help=f"unified-planning engine (default: {DEFAULT_ENGINE}); an unknown name lists "
        "the installed ones",
    )
    parser.add_argument(
        "--timeout-s",
        type=_positive_seconds,
        default=DEFAULT_TIMEOUT_S,
        help=f"give up after this many seconds (default: {DEFAULT_TIMEOUT_S:g})",
    )
    parser.set_defaults(func=run)
