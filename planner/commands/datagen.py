"""`stacktamp datagen`: training data for the prediction models (`push` for now)."""

import argparse
from pathlib import Path

from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from planner.commands.common import console, object_count_range
from planner.support_benchmark.dataset import BenchmarkSpec, pending_jobs
from planner.support_benchmark.dataset import generate as generate_support
from prediction.push.shards import DatasetSpec, generate, pending_shards


def run_push(args: argparse.Namespace) -> int:
    min_objects, max_objects = args.objects
    spec = DatasetSpec(seed=args.seed, scenes=args.scenes, pushes_per_scene=args.pushes_per_scene,
                       scenes_per_shard=args.scenes_per_shard, min_objects=min_objects,
                       max_objects=max_objects)
    out = console()
    todo = len(pending_shards(args.out, spec)) if args.out.exists() else spec.n_shards
    if todo < spec.n_shards:
        out.print(f"resuming: {spec.n_shards - todo} of {spec.n_shards} shards already in "
                  f"{args.out}")
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
               TextColumn("shards"), TimeRemainingColumn())
    with Progress(*columns, console=out, disable=args.quiet) as progress:
        task = progress.add_task("push data", total=todo)
        generate(args.out, spec, args.workers,
                 on_shard=lambda _shard, _count: progress.advance(task))
    out.print(f"{spec.scenes * spec.pushes_per_scene} pushes in {spec.n_shards} shards "
              f"in {args.out}")
    return 0


def _register_push(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "push", help="random pushes in random box scenes (thesis §4.1.2), as HDF5 shards",
        description=(
            "Random scenes of 1-5 boxes (0.05-0.20 m, yaw only, varied mass and friction) in a "
            "1 m x 1 m region; pushes end near a target object's centre in a random horizontal "
            "direction and accumulate, with a fresh scene when an object leaves the table or "
            "topples. Shards are written atomically: rerun the same command to resume."
        ),
    )
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="data set folder")
    parser.add_argument("--scenes", type=int, default=100, metavar="N")
    parser.add_argument("--pushes-per-scene", type=int, default=200, metavar="K")
    parser.add_argument("--scenes-per-shard", type=int, default=10, metavar="S")
    parser.add_argument("--workers", type=int, default=1, metavar="W",
                        help="local worker processes (default 1)")
    parser.add_argument("--objects", type=object_count_range, default=(1, 5), metavar="MIN-MAX",
                        help="objects per scene, uniform in MIN-MAX (default 1-5; N for exactly N)")
    parser.add_argument("--seed", type=int, default=0, metavar="S")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run_push)


def run_support(args: argparse.Namespace) -> int:
    spec = BenchmarkSpec(seed=args.seed, per_group=args.per_group, osd=args.osd)
    out = console()
    todo = len(pending_jobs(args.out, spec)) if args.out.exists() else len(spec.jobs())
    if todo < len(spec.jobs()):
        out.print(f"resuming: {len(spec.jobs()) - todo} of {len(spec.jobs())} scenes already in "
                  f"{args.out}")
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
               TextColumn("scenes"), TimeRemainingColumn())
    with Progress(*columns, console=out, disable=args.quiet) as progress:
        task = progress.add_task("support scenes", total=todo)
        made = generate_support(args.out, spec, args.workers,
                                on_scene=lambda _record: progress.advance(task))
    draws = sum(record.attempts for record in made)
    out.print(f"{len(spec.jobs())} scenes ({spec.per_group} per KIT-SR group, {spec.osd} "
              f"OSD-like) in {args.out}; {len(made)} made now from {draws} drawn layouts")
    return 0


def _register_support(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "support", help="stable scenes with support ground truth (KIT-SR groups, OSD-like)",
        description=(
            "Household boxes and cylinders on a table in the six KIT-SR complexity groups "
            "(thesis Appendix A: free-standing; contact between two; two support situations; "
            "three or more; cluttered small objects; cluttered big boxes) plus an OSD-like "
            "set of 2-16 objects, with side contacts and overhanging planks held from above. "
            "Each scene is settled and kept only if nothing moved more than 1 cm; its folder "
            "DIR/<group>/<NN>/ holds scene.yaml (settled poses), support.csv (KIT-SR style "
            "source,target rows of the direct edges of the ground truth by removal) and "
            "support-truth.json. Files are written atomically: rerun to resume."
        ),
    )
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="data set folder")
    parser.add_argument("--per-group", type=int, default=10, metavar="N",
                        help="scenes per KIT-SR complexity group (default 10)")
    parser.add_argument("--osd", type=int, default=20, metavar="N",
                        help="OSD-like cluttered scenes (default 20)")
    parser.add_argument("--workers", type=int, default=1, metavar="W",
                        help="local worker processes (default 1)")
    parser.add_argument("--seed", type=int, default=0, metavar="S")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run_support)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("datagen", help="generate training data sets",
                                   description="Generates data sets for the prediction models.")
    kinds = parser.add_subparsers(title="data sets", metavar="KIND", required=True)
    _register_push(kinds)
    _register_support(kinds)
