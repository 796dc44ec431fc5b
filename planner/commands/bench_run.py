"""`stacktamp bench run`: end-to-end success rate of scenarios over seeds (docs/DESIGN.md §5).

Each (scenario, seed) run appends one JSON line to `--out` as soon as it ends, so an
interrupted benchmark resumes where it stopped; the table is printed from the file.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
from pathlib import Path

from perception.atomic_files import write_text_atomically
from perception.errors import InputError
from planner.commands.common import integer_at_least, output_file
from planner.commands.run import add_effects_arguments
from planner.scenario.loading import SCENARIOS_DIR, load_scenario

DEFAULT_OUT = Path("out/bench-run.jsonl")


def _record(result) -> dict:
    from planner.reporting.report_json import timings

    times = timings(result)
    refinement, planning = times["refinement_per_action"], times["planning"]
    secured = [x.execution.fall for x in result.executions if x.execution.fall]
    return {
        "scenario": result.scenario.name, "seed": result.seed,
        "status": result.status.value, "succeeded": result.succeeded,
        "outcome": result.outcome, "believed_done": result.believed_done,
        "goal_holds_true": bool(result.score and result.score.goal_holds),
        "reason": result.reason, "actions": [str(x.action) for x in result.executions],
        "executed_by": [{"action": str(x.action), "executor": x.execution.executor,
                         "arm": x.execution.arm, "yaw_deg": None if x.execution.yaw_rad is None
                         else round(math.degrees(x.execution.yaw_rad), 1)}
                        for x in result.executions],
        "secured": secured, "replans": result.replans,
        "second_looks": sum(1 for p in result.perceptions
                            if p.second_look and p.second_look.get("looked_again")),
        "planning_s": planning, "refinement_per_action_s": refinement,
        "time_s": round(result.time_s, 2),
        "options": {"effects": result.options.effects, "check_top_k": result.options.check_top_k,
                    "model": None if result.options.model_path is None
                    else str(result.options.model_path),
                    "drawn_scenes": result.options.drawn_scenes,
                    "views": result.options.views,
                    "executor": result.options.executor,
                    "perception": result.options.perception},
    }


def _entries(path: Path) -> list[dict]:
    """The runs recorded in `path`; a line that does not read is an InputError naming it."""
    entries = []
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        if not line.strip():
            continue
        try:
            entry = json.loads(line)
        except json.JSONDecodeError:
            entry = None
        if not (isinstance(entry, dict) and {"scenario_file", "seed"} <= entry.keys()):
            raise InputError(f"{path}:{number}: not a run record of stacktamp bench run; "
                             "expected the file an earlier run wrote, or a new --out")
        entries.append(entry)
    return entries


def _done(path: Path) -> set[tuple[str, int, int]]:
    if not path.exists():
        return set()
    return {(entry["scenario_file"], entry["seed"], entry.get("repeat", 0))
            for entry in _entries(path)}


def append_record(path: Path, entry: dict) -> None:
    """Adds one line by rewriting the file atomically: a kill at any moment leaves the old
    file or the new one, never a torn last line."""
    old = path.read_text(encoding="utf-8") if path.exists() else ""
    write_text_atomically(path, old + json.dumps(entry) + "\n", durable=True)


def summary(path: Path) -> list[dict]:
    """Per scenario: runs, successes, median planning and refinement time, replans."""
    rows: dict[str, list[dict]] = {}
    for entry in _entries(path):
        rows.setdefault(entry["scenario_file"], []).append(entry)
    table = []
    for name, entries in rows.items():
        refinement = [t for e in entries for t in e["refinement_per_action_s"]]
        planning = [t for e in entries for t in e["planning_s"]]
        table.append({
            "scenario": name, "runs": len(entries),
            "succeeded": sum(e["succeeded"] for e in entries),
            "believed_done_but_false": sum(e.get("outcome") == "believed done, but false"
                                           for e in entries),
            "actions_by": {who: sum(x["executor"] == who for e in entries
                                    for x in e.get("executed_by", ()))
                           for who in ("robot", "hand")},
            "secured_runs": sum(bool(e["secured"]) for e in entries),
            "median_planning_s": round(statistics.median(planning), 3) if planning else None,
            "median_refinement_per_action_s":
                round(statistics.median(refinement), 3) if refinement else None,
            "mean_replans": round(statistics.fmean(e["replans"] for e in entries), 2),
            "median_run_s": round(statistics.median(e["time_s"] for e in entries), 1),
            "failures": sorted({e["reason"][:120] for e in entries if not e["succeeded"]}),
        })
    return table


def soak(path: Path) -> list[dict]:
    """Per process that ran the recorded runs: its peak memory and open files at its first
    run and at its last, in the order the runs were recorded (a leak grows them)."""
    by_process: dict[int, list[dict]] = {}
    for entry in _entries(path):
        if "process" in entry:
            by_process.setdefault(entry["process"]["pid"], []).append(entry["process"])
    return [{"pid": pid, "runs": len(runs), "first_peak_rss_mb": runs[0]["peak_rss_mb"],
             "last_peak_rss_mb": runs[-1]["peak_rss_mb"],
             "max_peak_rss_mb": max(r["peak_rss_mb"] for r in runs),
             "first_open_files": runs[0]["open_files"], "last_open_files": runs[-1]["open_files"]}
            for pid, runs in by_process.items()]


def run_bench(args: argparse.Namespace) -> int:
    from planner.execution.executive import RunOptions
    from planner.execution.run_pool import RunJob, run_jobs

    if args.seeds < 1:
        raise InputError(f"--seeds: expected >= 1, got {args.seeds}")
    if args.repeat > 1 and args.workers > 1:
        raise InputError("--repeat: a soak repeats each run in one process; expected "
                         "--workers 1")
    files = args.scenarios or sorted(SCENARIOS_DIR.glob("*.yaml"))
    for f in files:
        load_scenario(Path(f))  # every file read before any run starts
    done = _done(args.out)
    if args.model is not None and not args.model.is_file():
        raise InputError(f"--model {args.model}: no such weights file")
    jobs = [RunJob(Path(f), RunOptions(seed=seed, effects=args.effects, model_path=args.model,
                                       time_limit_s=args.time_limit, check_top_k=args.check,
                                       drawn_scenes=args.drawn_scenes, views=args.views,
                                       executor=args.executor, perception=args.perception),
                   repeat)
            for f in files for seed in range(args.first_seed, args.first_seed + args.seeds)
            for repeat in range(args.repeat) if (Path(f).stem, seed, repeat) not in done]
    for job, record in run_jobs(jobs, _record, args.workers, args.ray_address):
        entry = {"scenario_file": job.scenario_path.stem} | record
        if args.repeat > 1:
            entry["repeat"] = job.repeat
        append_record(args.out, entry)
        if not args.json:
            again = f" (repeat {job.repeat})" if args.repeat > 1 else ""
            print(f"{job.scenario_path.stem} seed {job.options.seed}{again}: "
                  f"{entry['outcome']} ({entry['time_s']} s, peak "
                  f"{entry['process']['peak_rss_mb']:.0f} MB)"
                  f"{'' if entry['succeeded'] else ': ' + entry['reason'][:160]}", flush=True)
    table = summary(args.out)
    if args.json:
        print(json.dumps(table))
        return 0
    for process in soak(args.out):
        if process["runs"] > 1:
            print(f"process {process['pid']}: {process['runs']} runs, peak memory "
                  f"{process['first_peak_rss_mb']:.0f} MB in the first, "
                  f"{process['last_peak_rss_mb']:.0f} MB in the last (max "
                  f"{process['max_peak_rss_mb']:.0f}), open files {process['first_open_files']}"
                  f" -> {process['last_open_files']}")
    for row in table:
        actors = row["actions_by"]
        print(f"{row['scenario']}: {row['succeeded']}/{row['runs']} succeeded (scored), "
              f"{row['believed_done_but_false']} believed done but false, actions "
              f"{actors['robot']} robot / {actors['hand']} hand, secured in "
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
                        help="scenario files (default: every file directly in scenarios/; "
                             "experiments/ is left out)")
    parser.add_argument("--seeds", type=int, default=10, help="seeds per scenario (default 10)")
    parser.add_argument("--first-seed", type=int, default=0)
    add_effects_arguments(parser)
    parser.add_argument("--model", type=Path, default=None,
                        help="weights of the learned push model (default: the shipped ones)")
    parser.add_argument("--executor", choices=("robot", "hand"), default="robot",
                        help="the robot's arms (default) or the floating-hand ablation")
    parser.add_argument("--perception", choices=("robot", "oracle"), default="robot",
                        help="the robot's own perception (default) or the oracle ablation")
    parser.add_argument("--time-limit", type=float, default=600.0,
                        help="wall-clock limit per run, s")
    parser.add_argument("--out", type=output_file, default=str(DEFAULT_OUT),
                        help=f"JSON lines of the runs (default {DEFAULT_OUT})")
    parser.add_argument("--workers", type=integer_at_least(1), default=1, metavar="W",
                        help="runs side by side in W processes (default 1); each run gives "
                        "the same record as alone, the lines land in the order runs end")
    parser.add_argument("--ray-address", metavar="ADDRESS",
                        help="run each (scenario, seed) as a Ray task: auto, HOST:PORT, "
                        "ray://HOST:10001, or local (an instance of --workers CPUs); the "
                        "scenario files must be at the same paths on every node; needs pip "
                        "install 'stacktamp[ray]'")
    parser.add_argument("--repeat", type=integer_at_least(1), default=1, metavar="R",
                        help="run each (scenario, seed) R times, one after another in one "
                        "process (--workers 1): a soak, whose runs are the same, so that "
                        "growing peak memory or open files show a leak (default 1)")
    parser.add_argument("--json", action="store_true", help="print the table as JSON")
    parser.set_defaults(func=run_bench)
