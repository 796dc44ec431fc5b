"""`stacktamp eval push`: push prediction errors, thesis Tables 4.1-4.3 analogues.

Per object: position error (cm) and orientation error (deg, angle of R_gtᵀ R_pred),
mean and standard deviation, beside the no-motion baseline (predicting that nothing
moves; its error is the motion in the data, thesis Table 4.2), on the train, val and
test splits of the model's training data, and by number of objects on held-out scenes
(combinatorial generalization, Table 4.3): the test split of `--data` (every scene if
`--data` is not the model's training set, or its scenes the model never saw) plus
every push of `--more-data` (e.g. a `datagen push --objects 6-8` set).
"""

import argparse
import json
from pathlib import Path

import numpy as np
from rich.table import Table as RichTable

from perception.errors import InputError
from planner.commands.common import console
from prediction.shipped import DEFAULT_WEIGHTS


def _errors_row(model, data, index) -> dict:
    from prediction.push.training import evaluate

    return {"pushes": int(len(index)), "model": evaluate(model, data, index).summary(),
            "no_motion": evaluate(None, data, index).summary()}


def _groups(counts: np.ndarray, trained: tuple[int, int]) -> list[tuple[int, int]]:
    """The trained range, then every count up to 5 on its own, then all counts above 5."""
    present = sorted(set(int(c) for c in counts))
    groups = [trained] if any(trained[0] <= c <= trained[1] for c in present) else []
    groups += [(c, c) for c in present if c <= 5 and (c, c) != trained]
    above = [c for c in present if c > 5]
    if above:
        groups.append((min(above), max(above)))
    return groups


def _without_scenes(manifest: dict | None) -> dict | None:
    return None if manifest is None else {k: v for k, v in manifest.items() if k != "scenes"}


def evaluate_push(data_dir: Path, model_path: Path, more: list[Path]) -> dict:
    from prediction.push.data import PushData, split_by_scene
    from prediction.push.model import fold_batch_norm
    from prediction.push.training import dataset_manifest, load_weights

    model, metadata = load_weights(model_path)
    model = fold_batch_norm(model)
    train_config = metadata.get("train_config", {})
    objects = tuple(train_config["objects"]) if train_config.get("objects") else None
    seed = int(train_config.get("seed", 0))
    # Scenes are seeded by (seed, index): sets that differ only in how many scenes were
    # asked for hold the same pushes for the scenes both have.
    same_data = _without_scenes(metadata.get("dataset")) == \
        _without_scenes(dataset_manifest(data_dir))
    data = PushData.load(data_dir)
    result: dict = {"model": str(model_path), "data": str(data_dir),
                    "model_training_data": same_data, "splits": {}, "by_objects": []}
    if same_data:
        trained = PushData.load(data_dir, objects) if objects else data
        splits = split_by_scene(trained.scene_index, seed)
        seen = np.concatenate([np.unique(trained.scene_index[splits[s]])
                               for s in ("train", "val")])
        for name, index in splits.items():
            result["splits"][name] = _errors_row(model, trained, index)
        held_out = np.flatnonzero(~np.isin(data.scene_index, seen))
    else:
        held_out = np.arange(len(data))
    sets = [(data, held_out)] + [(PushData.load(path), None) for path in more]
    trained_range = objects or (1, 5)
    counts = np.concatenate([d.n_objects if i is None else d.n_objects[i] for d, i in sets])
    for low, high in _groups(counts, trained_range):
        rows = []
        for dataset, index in sets:
            index = np.arange(len(dataset)) if index is None else index
            rows.append(index[(dataset.n_objects[index] >= low) &
                              (dataset.n_objects[index] <= high)])
        merged = _merge([_errors_parts(model, d, i) for (d, _), i in zip(sets, rows,
                                                                         strict=True)])
        label = f"{low}" if low == high else f"{low}-{high}"
        result["by_objects"].append({"objects": label, "trained_on": trained_range[0] <= low
                                     and high <= trained_range[1], **merged})
    result["trained_objects"] = list(trained_range)
    return result


def _errors_parts(model, data, index):
    from prediction.push.training import evaluate

    return len(index), evaluate(model, data, index), evaluate(None, data, index)


def _merge(parts) -> dict:
    from prediction.push.training import Errors

    def cat(which: int) -> dict:
        return Errors(np.concatenate([p[which].position_m for p in parts]),
                      np.concatenate([p[which].angle_rad for p in parts])).summary()
    return {"pushes": int(sum(p[0] for p in parts)), "model": cat(1), "no_motion": cat(2)}


def _table(title: str, first: str, rows: list[tuple[str, dict]]) -> RichTable:
    table = RichTable(title=title, title_justify="left")
    for column in (first, "pushes", "objects", "pos. mean [cm]", "pos. std [cm]",
                   "orient. mean [°]", "orient. std [°]", "no-motion pos. [cm]",
                   "no-motion orient. [°]"):
        table.add_column(column, justify="left" if column == first else "right")
    for label, row in rows:
        m, b = row["model"], row["no_motion"]
        table.add_row(label, str(row["pushes"]), str(m["objects"]), f"{m['position_cm_mean']:.2f}",
                      f"{m['position_cm_std']:.2f}", f"{m['orientation_deg_mean']:.2f}",
                      f"{m['orientation_deg_std']:.2f}",
                      f"{b['position_cm_mean']:.2f} ± {b['position_cm_std']:.2f}",
                      f"{b['orientation_deg_mean']:.2f} ± {b['orientation_deg_std']:.2f}")
    return table


def run(args: argparse.Namespace) -> int:
    for path in [args.data, *args.more_data]:
        if not path.is_dir():
            raise InputError(f"{path}: no such data set folder")
    result = evaluate_push(args.data, args.model, list(args.more_data))
    if args.json:
        print(json.dumps(result))
        return 0
    out = console()
    if result["splits"]:
        out.print(_table(f"Push prediction error per object ({args.model.name}, thesis Table "
                         "4.1), beside the no-motion baseline (Table 4.2)", "split",
                         list(result["splits"].items())))
    else:
        out.print(f"{args.data} is not the model's training data: every scene is held out")
    low, high = result["trained_objects"]
    out.print(_table(f"By number of objects, held-out scenes (Table 4.3); trained on "
                     f"{low}-{high} objects", "objects",
                     [(r["objects"] + (" (trained)" if r["trained_on"] else ""), r)
                      for r in result["by_objects"]]))
    return 0


def register_eval(kinds: argparse._SubParsersAction) -> None:
    parser = kinds.add_parser(
        "push", help="push prediction errors (thesis Tables 4.1-4.3)",
        description=__doc__.split("\n\n", 1)[1],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--data", type=Path, required=True, metavar="DIR",
                        help="a `stacktamp datagen push` folder (normally the training data)")
    parser.add_argument("--model", type=Path, default=DEFAULT_WEIGHTS, metavar="PATH",
                        help="weights file (default: the shipped prediction/weights/push_gnn.pt)")
    parser.add_argument("--more-data", type=Path, action="append", default=[], metavar="DIR",
                        help="further data sets, all held out (repeatable)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)
