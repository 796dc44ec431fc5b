"""`stacktamp bench plan`: the installed planning engines side by side on PDDL benchmark
problems and on the planning tasks of the shipped scenarios."""

import argparse
import json
import statistics
from pathlib import Path

from perception.errors import InputError
from planner.commands.common import integer_at_least

REPOSITORY = Path(__file__).resolve().parents[2]
BENCHMARK_DIRS = (REPOSITORY.parent / "shared" / "pddl-benchmarks",
                  REPOSITORY / "tests" / "planner" / "pddl-benchmarks")


def _benchmark_problems(folders: list[Path]):
    """(name, unified-planning problem) of every task*.pddl with a domain.pddl beside it."""
    from planner.pddl.files import read_problem

    for folder in folders:
        for task in sorted(folder.glob("*/task*.pddl")):
            yield f"{task.parent.name}/{task.stem}", read_problem(task.parent / "domain.pddl",
                                                                  task)


def _scenario_problems(paths: list[Path]):
    """(name, ground planning task) of each scenario with a goal, from its true scene and
    its exact support relation."""
    from perception.support.extraction import deterministic_support
    from planner.abstraction.grounding import ground_scene
    from planner.pddl.domain import Domain
    from planner.pddl.planning_task import PlanningTask
    from planner.scenario.loading import load_scenario

    for path in paths:
        scenario = load_scenario(path)
        if scenario.task is None or scenario.task.goal is None:
            continue
        domain = Domain.from_file(scenario.task.domain_path)
        state = ground_scene(scenario.scene, domain, deterministic_support(scenario.scene))
        task = PlanningTask.build(domain, state.objects, state.facts, scenario.task.goal)
        yield f"{path.parent.name}/{path.stem}", task.problem


def run_plan_bench(args: argparse.Namespace) -> int:
    from planner.pddl.engines import available_engines, require_engine
    from planner.pddl.symbolic import solve
    from planner.scenario.loading import SCENARIOS_DIR

    engines = args.engines or [e for e in ("pyperplan", "fast-downward")
                               if e in available_engines()]
    for engine in engines:
        require_engine(engine)
    folders = args.benchmarks or [d for d in BENCHMARK_DIRS if d.is_dir()][:1]
    scenarios = sorted(SCENARIOS_DIR.glob("*.yaml")) + sorted(
        (SCENARIOS_DIR / "random-tasks").glob("*.yaml"))[:args.random_tasks]
    problems = list(_benchmark_problems(folders)) + list(_scenario_problems(scenarios))
    if not problems:
        raise InputError(f"no task*.pddl found under {', '.join(map(str, folders))}")
    rows = []
    for name, problem in problems:
        row = {"problem": name}
        for engine in engines:
            result = solve(problem, engine=engine, timeout_s=args.timeout)
            row[engine] = {"status": result.status.value, "length": len(result.plan),
                           "time_s": round(result.planning_time_s, 3)}
        rows.append(row)
        if not args.json:
            print(name.ljust(34), "  ".join(
                f"{e}: {row[e]['status']} {row[e]['length']} steps {row[e]['time_s']:.2f} s"
                for e in engines), flush=True)
    summary = {}
    for engine in engines:
        solved = [r[engine] for r in rows if r[engine]["status"] == "solved"]
        summary[engine] = {
            "solved": len(solved), "problems": len(rows),
            "median_time_s": round(statistics.median(s["time_s"] for s in solved), 3)
            if solved else None,
            "steps_where_all_solved": sum(r[engine]["length"] for r in rows
                                          if all(r[e]["status"] == "solved" for e in engines))}
    if args.json:
        print(json.dumps({"rows": rows, "summary": summary}))
    else:
        for engine, s in summary.items():
            print(f"{engine}: {s['solved']}/{s['problems']} solved, median "
                  f"{s['median_time_s']} s, {s['steps_where_all_solved']} steps on the "
                  "problems every engine solved")
    return 0


def register_plan_bench(benches) -> None:
    parser = benches.add_parser(
        "plan", help="the planning engines side by side on PDDL benchmarks and the shipped "
        "scenarios' tasks",
        description="Solves each benchmark problem (task*.pddl with domain.pddl beside it) "
        "and the planning task of each shipped scenario (grounded from its true scene) "
        "with each engine, and prints status, plan length and time (each plan validated "
        "by unified-planning).")
    parser.add_argument("benchmarks", nargs="*", type=Path,
                        help="folders of benchmark domains (default: ../shared/"
                        "pddl-benchmarks, else tests/planner/pddl-benchmarks)")
    parser.add_argument("--engines", nargs="+", help="engines to compare (default: pyperplan "
                        "and, when up-fast-downward is installed, fast-downward)")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds per problem")
    parser.add_argument("--random-tasks", type=integer_at_least(0), default=10,
                        help="how many of scenarios/random-tasks to include (default 10)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run_plan_bench)
