"""`stacktamp bench ...`: benchmarks; each benchmark is a sub-subcommand (`bench ik`, ...)."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from perception.errors import InputError
from robot.models.robot_data import ROBOT_NAMES, SIDES


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "bench", help="benchmarks (IK, support, ...)",
        description="Speed and accuracy benchmarks; results and commands go to "
        "docs/benchmarks.md. Timings on shared machines are noisy: compare medians.",
    )
    benches = parser.add_subparsers(title="benchmarks", metavar="BENCH", required=True)
    for register_benchmark in BENCHMARKS:
        register_benchmark(benches)


def _register_ik(benches) -> None:
    parser = benches.add_parser(
        "ik",
        help="IK success rate and solve time on reachable targets (FK of random "
        "in-limit, collision-free arm configurations)",
    )
    parser.add_argument("--robot", default="armar6", help=f"one of {', '.join(ROBOT_NAMES)}")
    parser.add_argument("--n", type=int, default=200, help="number of targets")
    parser.add_argument("--bimanual", action="store_true", help="both hands plus torso")
    parser.add_argument("--arm", default="left", help="left | right (single arm)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run_ik)


def run_ik(args: argparse.Namespace) -> int:
    if args.robot not in ROBOT_NAMES:
        raise InputError(
            f"--robot: unknown robot {args.robot!r}; expected one of {list(ROBOT_NAMES)}"
        )
    if args.arm not in SIDES:
        raise InputError(f"--arm: expected one of {list(SIDES)}, got {args.arm!r}")
    if args.n < 1:
        raise InputError(f"--n: expected a positive number of targets, got {args.n}")
    result = ik_benchmark(args.robot, args.n, bimanual=args.bimanual, side=args.arm, seed=args.seed)
    if args.json:
        print(json.dumps(result))
    else:
        mode = "bimanual" if args.bimanual else f"{args.arm} arm"
        print(
            f"IK {args.robot} {mode}: success {100 * result['success_rate']:.1f}% of {args.n}, "
            f"median {result['median_ms']:.2f} ms, p95 {result['p95_ms']:.2f} ms"
        )
    return 0


def ik_benchmark(robot: str, n: int, bimanual: bool, side: str, seed: int) -> dict:
    """Solve `n` reachable targets from the fixed start posture; wall time per solve."""
    from robot.ik import arm_solver, bimanual_solver, sample_reachable_targets

    solver = bimanual_solver(robot) if bimanual else arm_solver(robot, side)
    targets = sample_reachable_targets(solver, n, seed=seed)
    times_s, successes = [], 0
    for target in targets:
        start = time.perf_counter()
        result = solver.solve(target)
        times_s.append(time.perf_counter() - start)
        successes += result.success
    times_ms = 1e3 * np.asarray(times_s)
    return {
        "success_rate": successes / n,
        "median_ms": float(np.median(times_ms)),
        "p95_ms": float(np.percentile(times_ms, 95)),
        "n": n,
    }


def _register_support(benches) -> None:
    parser = benches.add_parser(
        "support", help="wall time of Monte-Carlo support extraction (thesis Alg. 4)",
    )
    parser.add_argument("--objects", type=int, default=10, help="objects in the random pile")
    parser.add_argument("--samples", type=int, default=100, help="Monte-Carlo samples")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run_support)


def run_support(args: argparse.Namespace) -> int:
    from perception.support import benchmark_support

    for flag in ("objects", "samples", "repeats"):
        if getattr(args, flag) < 1:
            raise InputError(f"--{flag}: expected an integer >= 1, got {getattr(args, flag)}")
    result = benchmark_support(args.objects, args.samples, args.seed, args.repeats)
    if args.json:
        print(json.dumps(result))
    else:
        print(f"support {args.objects} objects x {args.samples} samples: median "
              f"{result['median_s']:.3f} s, min {result['min_s']:.3f} s over {args.repeats}")
    return 0


def _register_fitting(benches) -> None:
    parser = benches.add_parser(
        "fitting", help="wall time of probabilistic RANSAC fitting of a synthetic scene",
    )
    parser.add_argument("--objects", type=int, default=8, help="objects in the synthetic scene")
    parser.add_argument("--points", type=int, default=1000, help="points per object")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run_fitting)


def run_fitting(args: argparse.Namespace) -> int:
    from perception.fitting import benchmark_fitting

    for flag in ("objects", "points", "repeats"):
        if getattr(args, flag) < 1:
            raise InputError(f"--{flag}: expected an integer >= 1, got {getattr(args, flag)}")
    result = benchmark_fitting(args.objects, args.seed, args.points, repeats=args.repeats)
    if args.json:
        print(json.dumps(result))
    else:
        print(f"fitting {args.objects} objects x {args.points} points: median "
              f"{result['total_s']:.3f} s, types correct {result['types_correct']}/"
              f"{args.objects}, worst centre error {100 * result['max_centre_error_m']:.2f} cm")
    return 0


def _register_predict(benches) -> None:
    parser = benches.add_parser(
        "predict", help="batched GNN push prediction vs MuJoCo simulation of the same pushes",
    )
    parser.add_argument("--objects", type=int, default=5, help="boxes in the random scene")
    parser.add_argument("--n", type=int, default=1000, help="candidate pushes predicted at once")
    parser.add_argument("--simulate", type=int, default=100, metavar="M",
                        help="the first M of the pushes are also simulated (per-push times)")
    parser.add_argument("--repeats", type=int, default=7, help="timed prediction repeats")
    parser.add_argument("--model", type=Path, default=None, metavar="PATH",
                        help="weights (default: the shipped prediction/weights/push_gnn.pt)")
    parser.add_argument("--config", default=None, metavar="NAME",
                        help="time an untrained network of this architecture instead "
                        "(a name from prediction/push/model.py CONFIGS, e.g. thesis)")
    parser.add_argument("--chunk", type=int, default=128,
                        help="graphs per forward pass (0: all at once)")
    parser.add_argument("--dense", action="store_true", help="complete-graph dense layout")
    parser.add_argument("--threads", type=int, default=1,
                        help="torch CPU threads (default 1: on a CPU shared with other jobs, "
                        "two threads that wait for each other stall)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run_predict)


def run_predict(args: argparse.Namespace) -> int:
    from prediction.push.model import CONFIGS
    from prediction.push.predictor import DEFAULT_WEIGHTS, benchmark_predict

    for flag in ("objects", "n", "simulate", "repeats"):
        if getattr(args, flag) < 1:
            raise InputError(f"--{flag}: expected an integer >= 1, got {getattr(args, flag)}")
    if args.threads is not None and args.threads < 1:
        raise InputError(f"--threads: expected >= 1, got {args.threads}")
    if args.config is not None and args.config not in CONFIGS:
        raise InputError(f"--config: unknown {args.config!r}; expected one of {list(CONFIGS)}")
    if args.chunk < 0:
        raise InputError(f"--chunk: expected >= 0, got {args.chunk}")
    result = benchmark_predict(args.model or DEFAULT_WEIGHTS, args.objects, args.n,
                               min(args.simulate, args.n), args.repeats, args.seed, args.threads,
                               args.config, args.chunk or None, args.dense)
    if args.json:
        print(json.dumps(result))
    else:
        print(f"predict {args.n} pushes on one {args.objects}-object scene: median "
              f"{1e3 * result['predict_s']:.0f} ms ({result['predict_ms_per_push']:.3f} ms/push, "
              f"{result['threads']} threads; poses as arrays only "
              f"{1e3 * result['predict_poses_s']:.0f} ms)\n"
              f"simulate {result['simulated']} of them: median "
              f"{result['simulate_ms_per_push']:.1f} ms/push with the world built per push "
              f"(as `stacktamp simulate`), "
              f"{result['simulate_reuse_ms_per_push']:.1f} ms/push reusing one world\n"
              f"speed-up per push: {result['speedup']:.0f}x (vs world reuse "
              f"{result['speedup_reuse']:.0f}x); {args.n} simulated pushes would take about "
              f"{result['simulate_n_s_extrapolated']:.1f} s (extrapolated)")
    return 0


# Each entry registers one benchmark under `stacktamp bench`; add yours to this tuple.
def _register_run(benches) -> None:
    from planner.commands.bench_look import register_look_bench
    from planner.commands.bench_plan import register_plan_bench
    from planner.commands.bench_reach import register_reach_bench
    from planner.commands.bench_refine import register_refine_bench
    from planner.commands.bench_run import register_run_bench

    register_run_bench(benches)
    register_refine_bench(benches)
    register_reach_bench(benches)
    register_plan_bench(benches)
    register_look_bench(benches)


BENCHMARKS = (_register_ik, _register_support, _register_fitting, _register_predict,
              _register_run)
