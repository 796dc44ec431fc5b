"""`stacktamp datagen`: training data for the prediction models (`push` for now)."""

import argparse
from pathlib import Path

from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from planner.commands.common import console
from prediction.push.shards import DatasetSpec, generate, pending_shards


def run_push(args: argparse.Namespace) -> int:
    spec = DatasetSpec(seed=args.seed, scenes=args.scenes, pushes_per_scene=args.pushes_per_scene,
                       scenes_per_shard=args.scenes_per_shard)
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
    parser.add_argument("--seed", type=int, default=0, metavar="S")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run_push)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("datagen", help="generate training data sets",
                                   description="Generates data sets for the prediction models.")
    kinds = parser.add_subparsers(title="data sets", metavar="KIND", required=True)
    _register_push(kinds)
