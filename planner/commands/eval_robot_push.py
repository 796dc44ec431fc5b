"""`stacktamp eval robot-push`: the paddle's and the learned model's predictions against
pushes made by the robot's own arm in MuJoCo.

Each of N pushes draws a scene of the push generator (1-5 boxes) where the robot reaches,
and a push the generator's way; the robot plans it as a run does (either arm, the hand
yaw with the largest distance to the joint limits among the motions that sweep no other
object) and executes it: that is the truth here. The paddle simulation (the floating
4.4 cm hand refinement simulates with) and the learned model predict the same push from
the same settled scene. Pushes no arm can do are skipped and counted.

Printed per comparison (paddle against robot, learned against robot, and learned against
paddle, the learned model's own prediction error): median and mean position and
orientation errors of the pushed object and of all objects, their means relative to the
reference's mean motion, and how often both outcomes agree on the facts refinement
judges by (pushed object moved >= 2 cm, something toppled or left the table, another
object moved > 3 cm or turned > 20°). One JSON line per push goes to --out as it ends:
rerun the same command to resume, or with a larger --pushes to add pushes.
"""

import argparse
import json
import math
from pathlib import Path

from perception.errors import InputError
from planner.commands.bench_run import append_record
from planner.commands.common import console, integer_at_least, output_file

ROBOTS = ("armar6", "armar3")


def default_out(robot: str, seed: int) -> Path:
    return Path(f"out/eval-robot-push-{robot}-seed{seed}.jsonl")


def read_records(path: Path, seed: int, robot: str) -> list[dict]:
    """The pushes already in `path`; InputError when a line does not read or is of another
    seed or robot."""
    if not path.exists():
        return []
    records = []
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError:
            record = None
        if not (isinstance(record, dict) and {"index", "seed", "robot", "status"} <= record.keys()):
            raise InputError(f"{path}:{number}: not a push record of stacktamp eval robot-push;"
                             " expected a file an earlier evaluation wrote, or a new --out")
        if (record["seed"], record["robot"]) != (seed, robot):
            raise InputError(f"{path}:{number}: a push of seed {record['seed']} with "
                             f"{record['robot']}, not of --seed {seed} --robot {robot}; use "
                             "another --out")
        records.append(record)
    return records


def _predictors(model_path: Path | None) -> dict:
    from planner.refinement.effect_models import LearnedEffects, SimulatedEffects

    return {"paddle": SimulatedEffects(), "learned": LearnedEffects(model_path=model_path)}


def run(args: argparse.Namespace) -> int:
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeRemainingColumn,
    )

    from planner.evaluation.robot_push_eval import ROBOT_TABLE, evaluate_push
    from planner.evaluation.robot_push_stats import summary

    if args.model is not None and not args.model.is_file():
        raise InputError(f"--model {args.model}: no such weights file")
    out_path = args.out or default_out(args.robot, args.seed)
    records = read_records(out_path, args.seed, args.robot)
    done = {record["index"] for record in records}
    todo = [index for index in range(args.pushes) if index not in done]
    out = console()
    if not args.json and len(todo) < args.pushes:
        out.print(f"resuming: {args.pushes - len(todo)} of {args.pushes} pushes already in "
                  f"{out_path}")
    if todo:
        predictors = _predictors(args.model)
        columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                   TextColumn("pushes"), TimeRemainingColumn())
        with Progress(*columns, console=out, disable=args.quiet or args.json,
                      transient=True) as progress:
            task = progress.add_task(f"{args.robot} pushes", total=len(todo))
            for index in todo:
                record = evaluate_push(args.seed, index, args.robot, predictors)
                append_record(out_path, record)
                records.append(record)
                progress.advance(task)
    chosen = sorted((r for r in records if r["index"] < args.pushes),
                    key=lambda r: r["index"])
    result = summary(chosen, ROBOT_TABLE.top_polygon())
    result.update(robot=args.robot, seed=args.seed, out=str(out_path))
    if args.json:
        print(json.dumps(result))
        return 0
    _print(out, result)
    return 0


def _print(out, result: dict) -> None:
    from rich.table import Table as RichTable

    counts = result["by_status"]
    executed = counts.get("executed", 0)
    out.print(f"{result['pushes']} pushes ({result['robot']}, seed {result['seed']}): "
              f"{executed} executed by the robot ({_counts(result['skill'])}), skipped "
              f"{counts.get('unreachable', 0)} no arm reaches, {counts.get('self-contact', 0)} "
              f"every arm motion hits the robot's own body, {counts.get('sweeps', 0)} "
              f"every arm motion sweeps another object; records in {result['out']}")
    if not executed:
        return
    table = RichTable(title="Prediction against outcome (errors; means relative to the "
                      "reference's mean motion)", title_justify="left")
    for column in ("predicted vs. reference", "objects", "position (cm) median / mean",
                   "÷ motion", "orientation (°) median / mean", "÷ turn", "facts agree"):
        table.add_column(column, justify="left" if column.startswith("pred") else "right")
    for comparison in result["comparisons"]:
        for which in ("pushed", "all"):
            part = comparison[which]
            position, orientation = part["position_m"], part["orientation_rad"]
            table.add_row(
                f"{comparison['predicted']} vs. {comparison['reference']}, {which}",
                str(part["objects"]), f"{_cm(position['median'])} / {_cm(position['mean'])}",
                _fraction(part["relative_position"]),
                f"{_deg(orientation['median'])} / {_deg(orientation['mean'])}",
                _fraction(part["relative_orientation"]),
                "" if which == "all" else
                f"{100 * comparison['agreement']['all_facts']:.0f} %")
    out.print(table)
    for comparison in result["comparisons"]:
        agreement = ", ".join(f"{fact} {100 * share:.0f} %"
                              for fact, share in comparison["agreement"].items())
        out.print(f"{comparison['predicted']} vs. {comparison['reference']}: {agreement}")
    tracked = result.get("paddle_vs_tracked_robot")
    if tracked:
        pushed = tracked["pushed"]
        out.print(f"paddle vs. robot, the {tracked['pushes']} pushes whose hand reached its "
                  f"endpoint: pushed object {_cm(pushed['position_m']['median'])} cm, "
                  f"{_deg(pushed['orientation_rad']['median'])}° (medians)")
    within = result.get("within_prediction_error")
    if within:
        verdicts = ", ".join(f"{key}: {'yes' if value else 'no'}" for key, value in within.items())
        out.print(f"paddle vs. robot within learned vs. paddle (medians): {verdicts}")


def _counts(counts: dict[str, int]) -> str:
    return ", ".join(f"{n} {status}" for status, n in sorted(counts.items())) or "none"


def _cm(value: float | None) -> str:
    return "-" if value is None else f"{100 * value:.2f}"


def _deg(value: float | None) -> str:
    return "-" if value is None else f"{math.degrees(value):.1f}"


def _fraction(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"


def register_eval(kinds: argparse._SubParsersAction) -> None:
    parser = kinds.add_parser(
        "robot-push", help="paddle and learned predictions against the robot's own pushes",
        description=__doc__.split("\n\n", 1)[1],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--pushes", type=integer_at_least(1), required=True, metavar="N",
                        help="pushes to draw (indices 0 .. N-1); those no arm can do are "
                        "skipped and counted")
    parser.add_argument("--seed", type=integer_at_least(0), default=0,
                        help="seed of the scenes and pushes (default 0)")
    parser.add_argument("--robot", choices=ROBOTS, default="armar6",
                        help="the robot that pushes (default armar6)")
    parser.add_argument("--out", type=output_file, metavar="FILE.jsonl",
                        help="JSON lines, one per push (default "
                        "out/eval-robot-push-ROBOT-seedS.jsonl); rerun to resume")
    parser.add_argument("--model", type=Path, metavar="PATH",
                        help="weights of the learned model (default: the shipped ones)")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)
