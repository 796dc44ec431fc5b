"""`stacktamp bench run`: end-to-end success rate of scenarios over seeds (DESIGN §5).

Each (scenario, seed) run appends one JSON line to `--out` as soon as it ends, so an
interrupted benchmark resumes where it stopped; the table is printed from the file.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
from pathlib import Path

from perception.errors import InputError
from planner.scenario import SCENARIOS_DIR, load_scenario

DEFAULT_OUT = Path("out/bench-run.jsonl")


def _record(result) -> dict:
    refinement = [a.attempt.time_s for r in result.rounds for e in r.task.episodes
                  if e.refinement is not None for a in e.refinement.actions
                  if a.attempt is not None]
    planning = [e.plan_result.planning_time_s for r in result.rounds for e in r.task.episodes]
    secured = [x.execution.fall for x in result.executions if x.execution.fall]
    return {
        "scenario": result.scenario.name, "seed": result.seed,
        "status": result.status.value, "succeeded": result.succeeded,
        "reason": result.reason, "actions": [str(x.action) for x in result.executions],
        "secured": secured, "replans": result.replans,
        "planning_s": planning, "refinement_per_action_s": refinement,
        "time_s": round(result.time_s, 2),
    }


def _done(path: Path) -> set[tuple[str, int]]:
    if not path.exists():
        return set()
    done = set()
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.strip():
            entry = json.loads(line)
            done.add((entry["scenario_file"], entry["seed"]))
    return done


def _append(path: Path, entry: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a", encoding="utf-8") as handle:  # one line per run: a crash loses one run
        handle.write(json.dumps(entry) + "\n")
        handle.flush()
        os.fsync(handle.fileno())


def summary(path: Path) -> list[dict]:
    """Per scenario: runs, successes, median planning and refinement time, replans."""
    rows: dict[str, list[dict]] = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.strip():
            entry = json.loads(line)
            rows.setdefault(entry["scenario_file"], []).append(entry)
    table = []
    for name, entries in rows.items():
        refinement = [t for e in entries for t in e["refinement_per_action_s"]]
        planning = [t for e in entries for t in e["planning_s"]]
        table.append({
            "scenario": name, "runs": len(entries),
            "succeeded": sum(e["succeeded"] for e in entries),
            "secured_runs": sum(bool(e["secured"]) for e in entries),
            "median_planning_s": round(statistics.median(planning), 3) if planning else None,
            "median_refinement_per_action_s":
                round(statistics.median(refinement), 3) if refinement else None,
            "mean_replans": round(statistics.fmean(e["replans"] for e in entries), 2),
            "median_run_s": round(statistics.median(e["time_s"] for e in entries), 1),
            "failures": sorted({e["reason"][:120] for e in entries if not e["succeeded"]}),
        })
    return table


def run_bench(args: argparse.Namespace) -> int:
    from planner.executive import RunOptions, run_scenario

    if args.seeds < 1:
        raise InputError(f"--seeds: expected >= 1, got {args.seeds}")
    files = args.scenarios or sorted(SCENARIOS_DIR.glob("*.yaml"))
    scenarios = [(Path(f), load_scenario(Path(f))) for f in files]
    done = _done(args.out)
    for path, scenario in scenarios:
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            if (path.stem, seed) in done:
                continue
            result = run_scenario(scenario, RunOptions(seed=seed, effects=args.effects,
                                                       time_limit_s=args.time_limit))
            entry = {"scenario_file": path.stem} | _record(result)
            _append(args.out, entry)
            if not args.json:
                print(f"{path.stem} seed {seed}: {entry['status']} ({entry['time_s']} s)"
                      f"{'' if entry['succeeded'] else ': ' + entry['reason'][:160]}",
                      flush=True)
    table = summary(args.out)
    if args.json:
        print(json.dumps(table))
    else:
        for row in table:
            print(f"{row['scenario']}: {row['succeeded']}/{row['runs']} succeeded, secured in "
                  f"{row['secured_runs']}, planning {row['median_planning_s']} s, refinement "
                  f"{row['median_refinement_per_action_s']} s/action, replans "
                  f"{row['mean_replans']}, run {row['median_run_s']} s (medians)")
    return 0


def register_run_bench(benches) -> None:
    parser = benches.add_parser(
        "run", help="end-to-end success rate of scenarios over seeds (stacktamp run)",
        description="Runs `stacktamp run` on each scenario for each seed and prints the "
        "success rate, median planning and refinement time per action, and replans. Results "
        "are appended to --out one run per line: rerun the same command to resume.",
    )
    parser.add_argument("scenarios", nargs="*", type=Path,
                        help="scenario files (default: every file in scenarios/)")
    parser.add_argument("--seeds", type=int, default=10, help="seeds per scenario (default 10)")
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--effects", choices=("simulated", "learned"), default="simulated")
    parser.add_argument("--time-limit", type=float, default=600.0,
                        help="wall-clock limit per run, s")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT,
                        help=f"JSON lines of the runs (default {DEFAULT_OUT})")
    parser.add_argument("--json", action="store_true", help="print the table as JSON")
    parser.set_defaults(func=run_bench)
