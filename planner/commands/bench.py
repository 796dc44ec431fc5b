"""`stacktamp bench ...`: benchmarks; each benchmark is a sub-subcommand (`bench ik`, ...)."""

from __future__ import annotations

import argparse
import json
import time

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


# Each entry registers one benchmark under `stacktamp bench`; add yours to this tuple.
BENCHMARKS = (_register_ik, _register_support, _register_fitting)
