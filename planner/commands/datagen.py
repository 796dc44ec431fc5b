"""`stacktamp datagen`: training data for the prediction models (push, support, bag) and
random tasks for the planner (tasks)."""

import argparse
from pathlib import Path

from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from planner.commands.common import console, integer_at_least, object_count_range, output_folder
from planner.evaluation.support_benchmark.dataset import BenchmarkSpec, pending_jobs
from planner.evaluation.support_benchmark.dataset import generate as generate_support
from prediction.push.shards import DatasetSpec, generate, pending_shards


def _progress(out, todo: int, total: int, unit: str, folder: Path, quiet: bool) -> Progress:
    """The bar over the `todo` of `total` files still to make (saying so when resuming)."""
    if todo < total:
        out.print(f"resuming: {total - todo} of {total} {unit} already in {folder}")
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
               TextColumn(unit), TimeRemainingColumn())
    return Progress(*columns, console=out, disable=quiet)


def run_push(args: argparse.Namespace) -> int:
    min_objects, max_objects = args.objects
    spec = DatasetSpec(seed=args.seed, scenes=args.scenes, pushes_per_scene=args.pushes_per_scene,
                       scenes_per_shard=args.scenes_per_shard, min_objects=min_objects,
                       max_objects=max_objects, profile=args.profile)
    out = console()
    todo = len(pending_shards(args.out, spec)) if args.out.exists() else spec.n_shards
    with _progress(out, todo, spec.n_shards, "shards", args.out, args.quiet) as progress:
        task = progress.add_task("push data", total=todo)
        generate(args.out, spec, args.workers,
                 on_shard=lambda _shard, _count: progress.advance(task),
                 ray_address=args.ray_address)
    out.print(f"{spec.scenes * spec.pushes_per_scene} pushes in {spec.n_shards} shards "
              f"in {args.out}")
    return 0


def _register_push(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "push", help="random pushes in random scenes (thesis §4.1.2), as HDF5 shards",
        description=(
            "Random scenes of 1-5 objects (0.05-0.20 m, varied mass and friction) in a "
            "1 m x 1 m region; pushes end near a target object's centre in a random horizontal "
            "direction and accumulate, with a fresh scene when an object leaves the table or "
            "topples. --profile boxes: upright boxes, uniform masses and frictions, the "
            "thesis's scenes and the shipped model's data; --profile mixed: boxes and "
            "cylinders (upright and lying), 2- and 3-level piles, masses and frictions from "
            "the perception's priors, pushes 5-30 cm beyond the target's centre with the "
            "robot's paddle hand. "
            "Shards are written atomically: rerun the same command to resume. "
            "With --ray-address each shard is a Ray task on a cluster (the tasks return "
            "arrays, this process writes the files) and the data are the same as with local "
            "workers; every node needs stacktamp installed."
        ),
    )
    parser.add_argument("--out", type=output_folder, required=True, metavar="DIR",
                        help="data set folder")
    parser.add_argument("--scenes", type=int, default=100, metavar="N")
    parser.add_argument("--pushes-per-scene", type=int, default=200, metavar="K")
    parser.add_argument("--scenes-per-shard", type=int, default=10, metavar="S")
    parser.add_argument("--workers", type=int, default=1, metavar="W",
                        help="local worker processes, or the CPUs of --ray-address local "
                             "(default 1)")
    parser.add_argument("--ray-address", metavar="ADDRESS",
                        help="run the shards on a Ray cluster: auto (RAY_ADDRESS, or the one "
                             "`ray start` joined here), HOST:PORT, ray://HOST:10001, or local "
                             "(start one here); needs pip install 'stacktamp[ray]'")
    parser.add_argument("--objects", type=object_count_range, default=(1, 5), metavar="MIN-MAX",
                        help="objects per scene, uniform in MIN-MAX (default 1-5; N for exactly N)")
    parser.add_argument("--profile", choices=("boxes", "mixed"), default="boxes",
                        help="the scene and push sampler (default boxes, the thesis's)")
    parser.add_argument("--seed", type=int, default=0, metavar="S")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run_push)


def run_support(args: argparse.Namespace) -> int:
    spec = BenchmarkSpec(seed=args.seed, per_group=args.per_group, osd=args.osd)
    out = console()
    todo = len(pending_jobs(args.out, spec)) if args.out.exists() else len(spec.jobs())
    with _progress(out, todo, len(spec.jobs()), "scenes", args.out, args.quiet) as progress:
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
    parser.add_argument("--out", type=output_folder, required=True, metavar="DIR",
                        help="data set folder")
    parser.add_argument("--per-group", type=int, default=10, metavar="N",
                        help="scenes per KIT-SR complexity group (default 10)")
    parser.add_argument("--osd", type=int, default=20, metavar="N",
                        help="OSD-like cluttered scenes (default 20)")
    parser.add_argument("--workers", type=int, default=1, metavar="W",
                        help="local worker processes (default 1)")
    parser.add_argument("--seed", type=int, default=0, metavar="S")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run_support)


def run_bag(args: argparse.Namespace) -> int:
    from prediction.bag.shards import BagDatasetSpec, generate, pending
    from prediction.bag.tasks import parse_tasks

    tasks = parse_tasks(args.tasks)
    spec = BagDatasetSpec(seed=args.seed, trajectories=args.trajectories,
                          task_ids=tuple(t.task_id for t in tasks), per_part=args.per_part)
    out = console()
    total = len(tasks) * spec.n_parts
    todo = len(pending(args.out, spec)) if args.out.exists() else total
    with _progress(out, todo, total, "parts", args.out, args.quiet) as progress:
        bar = progress.add_task("bag trajectories", total=todo)

        def on_part(task, part, _count) -> None:
            progress.update(bar, advance=1, description=f"{task.name} part {part + 1}")

        generate(args.out, spec, on_part=on_part)
    out.print(f"{len(tasks)} tasks x {spec.trajectories} trajectories (61 frames, 6 s) in "
              f"{args.out}")
    return 0


def _register_bag(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "bag", help="deformable bag trajectories, one HDF5 file per task (thesis App. B)",
        description=(
            "A flex-cloth bag with two handles, rigid spheres and a table (robot/bag); the "
            "20 tasks of thesis Appendix B (push a sphere towards the bag or another sphere, "
            "move the left handle on a circle, open the bag, lift it; soft or stiff; empty "
            "or with a sphere inside; right handle fixed or released). Each trajectory is "
            "recorded at 10 Hz for 6 s (61 frames). Parts are written atomically and joined "
            "into DIR/task-NN.h5 per task: rerun the same command to resume."
        ),
    )
    parser.add_argument("--out", type=output_folder, required=True, metavar="DIR",
                        help="data set folder")
    parser.add_argument("--trajectories", type=int, default=30, metavar="N",
                        help="trajectories per task (default 30; the thesis had 1000)")
    parser.add_argument("--tasks", default="all", metavar="LIST",
                        help="'all' (default), ids '1-4,9', an action (push, circle, open, "
                        "lift) or task names")
    parser.add_argument("--per-part", type=int, default=5, metavar="K",
                        help="trajectories per atomically written part (default 5)")
    parser.add_argument("--seed", type=int, default=0, metavar="S")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run_bag)


def run_tasks(args: argparse.Namespace) -> int:
    from planner.scenario.task_generator import TaskSetSpec, generate

    spec = TaskSetSpec(seed=args.seed, n=args.n, objects=args.objects)
    out = console()
    robots: dict[str, int] = {}
    with _progress(out, spec.n, spec.n, "tasks", args.out, args.quiet) as progress:
        bar = progress.add_task("random tasks", total=spec.n)

        def on_task(record) -> None:
            robots[record.robot] = robots.get(record.robot, 0) + 1
            progress.advance(bar)

        made = generate(args.out, spec, on_task=on_task)
    drafts = sum(record.attempts for record in made)
    by_robot = ", ".join(f"{count} {robot}" for robot, count in sorted(robots.items()))
    out.print(f"{len(made)} tasks ({by_robot}) in {args.out}, from {drafts} drafts; run them "
              f"with: stacktamp bench run {args.out}/task-*.yaml")
    return 0


def _register_tasks(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "tasks", help="random push-planning tasks as scenario files (a benchmark of tasks)",
        description=(
            "Writes N random push-planning scenarios, DIR/task-000.yaml and on: 3-5 upright "
            "boxes and cylinders of distinct colours at random poses, apart, where the head "
            "camera sees them and the robot (ARMAR-6 or ARMAR-III, drawn) reaches, and a goal "
            "(on-side A B S) whose region lies within that reach. Each file is loaded by the "
            "scenario loader, settled in MuJoCo on the table alone and with the robot (drawn "
            "again if anything moves more than 1 cm), and kept only if its goal is false at "
            "the start and the camera sees at least half of every object. Task k depends "
            "only on --seed and k: the same seed gives byte-identical files, and a larger "
            "--n adds tasks after the same first ones. Files are written atomically; "
            "existing files of the same names are replaced."
        ),
    )
    parser.add_argument("--out", type=output_folder, required=True, metavar="DIR",
                        help="folder for the scenario files")
    parser.add_argument("--n", type=integer_at_least(1), required=True, metavar="N",
                        help="number of tasks")
    parser.add_argument("--objects", type=object_count_range, default=(3, 5), metavar="MIN-MAX",
                        help="objects per task, uniform in MIN-MAX (default 3-5; at most 7, "
                             "one colour each)")
    parser.add_argument("--seed", type=integer_at_least(0), default=0, metavar="S",
                        help="seed of the task set (default 0)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run_tasks)


def run_reach_map(args: argparse.Namespace) -> int:
    import shutil

    from planner.scenario.loading import load_scenario
    from planner.scenario.task_drafts import TABLE
    from robot.reach_map import REACH_GRID, build_reach_map, cached_path, parts_path

    table = load_scenario(args.scenario).scene.table if args.scenario else TABLE
    target = args.out or cached_path(args.robot, table)
    parts = parts_path(target)
    out = console()
    total = len(REACH_GRID.heights_above_push_line_m) * REACH_GRID.headings * 2
    todo = total - (len(list(parts.glob("*.npy"))) if parts.is_dir() else 0)
    with _progress(out, todo, total, "slices", parts, args.quiet) as progress:
        bar = progress.add_task(f"{args.robot} reach", total=total, completed=total - todo)
        reach = build_reach_map(args.robot, table, REACH_GRID,
                                on_slice=lambda done, _: progress.update(bar, completed=done),
                                parts=parts)
    reach.save(target)
    shutil.rmtree(parts, ignore_errors=True)
    shares = ", ".join(f"{side} {reach.reachable[a].mean():.0%}"
                       for a, side in enumerate(("left", "right")))
    out.print(f"reach map of {args.robot} for a table top at {table.top_z_m:g} m in {target} "
              f"(cells reached: {shares})")
    return 0


def _register_reach_map(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "reach-map", help="where a robot's hands reach fingers down over a table (for refinement)",
        description=(
            "Samples with the push skill's IK where each hand of the robot reaches fingers "
            "down, its arm off the robot's own body: a 5 cm grid in front of the robot, 12 "
            "hand headings, the push line and the pre-pose 12 cm above it (robot.reach_map). "
            "Refinement rejects the candidate pushes no arm can follow with it. Maps of the "
            "standard table ship with stacktamp; a run "
            "on another table builds its map once and keeps it in the cache folder "
            "(STACKTAMP_CACHE, default ~/.cache/stacktamp), which is where this command writes "
            "unless given --out. About 15 minutes per robot on one core; each slice is written "
            "atomically as it is done: rerun the same command to resume."
        ),
    )
    parser.add_argument("--robot", choices=("armar6", "armar3"), required=True)
    parser.add_argument("--scenario", type=Path, metavar="FILE",
                        help="take the table from this scenario (default: the standard table, "
                             "1.2 x 1.6 m, top at 0.85 m)")
    parser.add_argument("--out", type=Path, metavar="FILE.npz",
                        help="where to write the map (default: the cache, where runs look)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run_reach_map)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "datagen", help="generate data sets (training data, random tasks)",
        description="Generates data sets for the prediction models, and random tasks for "
                    "the planner.")
    kinds = parser.add_subparsers(title="data sets", metavar="KIND", required=True)
    _register_push(kinds)
    _register_support(kinds)
    _register_bag(kinds)
    _register_tasks(kinds)
    _register_reach_map(kinds)
