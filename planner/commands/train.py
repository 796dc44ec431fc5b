"""`stacktamp train push|bag`: trains the push graph network or the bag APM/PPM modules."""

import argparse
import os
import sys
from pathlib import Path

from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from perception.errors import InputError
from planner.commands.common import console, object_count_range, output_file, output_folder
from prediction.shipped import DEFAULT_WEIGHTS

TRAINED_WEIGHTS_DIR = Path("data/models")
"""Where training writes by default: git-ignored, so a run never replaces shipped weights."""
TRAINED_PUSH_WEIGHTS = TRAINED_WEIGHTS_DIR / "push_gnn.pt"


def run_push(args: argparse.Namespace) -> int:
    # Long by design: a command's argument checks, the training with its progress bar,
    # then the model card's numbers; each part is a few lines of the same command.
    import torch

    from prediction.push.data import PushData
    from prediction.push.model import CONFIGS
    from prediction.push.plots import plot_history
    from prediction.push.training import (
        TrainConfig,
        dataset_manifest,
        evaluate,
        save_weights,
        today,
        train,
    )

    if args.config not in CONFIGS:
        raise InputError(f"--config: unknown {args.config!r}; expected one of {list(CONFIGS)}")
    if args.threads is not None:
        if args.threads < 1:
            raise InputError(f"--threads: expected >= 1, got {args.threads}")
        torch.set_num_threads(args.threads)
    torch.set_flush_denormal(True)
    config = TrainConfig(
        data=str(args.data), model=CONFIGS[args.config], epochs=args.epochs, batch=args.batch,
        lr=args.lr, seed=args.seed, patience=args.patience, objects=args.objects,
        max_pushes=args.max_pushes, mirror=not args.no_mirror, huber_delta=args.huber,
    )
    checkpoint = args.checkpoint or args.out.with_name(args.out.name + ".ckpt")
    out = console()
    data = PushData.load(args.data, config.objects)
    if checkpoint.exists():
        out.print(f"resuming from {checkpoint}")
    out.print(f"{len(data)} pushes from {args.data}; model {args.config}; checkpoints in "
              f"{checkpoint}")
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
               TextColumn("batches"), TimeElapsedColumn())
    with Progress(*columns, console=out, disable=args.quiet, transient=True) as progress:
        task = progress.add_task("epoch", total=None)

        def on_batch(done: int, total: int) -> None:
            progress.update(task, completed=done, total=total)

        def on_epoch(record, improved: bool) -> None:
            progress.update(task, description=f"epoch {record.epoch + 1}", completed=0)
            out.print(f"epoch {record.epoch + 1:3d}  train {record.train_loss:.4f}  "
                      f"val {record.val_loss:.4f}  val error {record.val_position_cm:.2f} cm "
                      f"{record.val_orientation_deg:.2f}°  lr {record.lr:.1e}  "
                      f"{record.elapsed_s / 60:.1f} min{'  *' if improved else ''}")

        result = train(config, checkpoint, args.max_minutes, on_batch, on_epoch, data=data)
    metrics = {
        name: {"model": evaluate(result.model, data, index).summary(),
               "no_motion": evaluate(None, data, index).summary()}
        for name, index in result.splits.items()
    }
    best = result.history[result.best_epoch]
    metadata = {
        "date": today(), "command": "stacktamp " + " ".join(sys.argv[1:]),
        "train_config": config.to_dict(), "config_name": args.config,
        "dataset": dataset_manifest(args.data), "pushes": len(data),
        "split_pushes": {name: len(index) for name, index in result.splits.items()},
        "epochs": len(result.history), "best_epoch": result.best_epoch + 1,
        "stopped": result.stopped, "train_minutes": best.elapsed_s / 60,
        "total_train_minutes": result.history[-1].elapsed_s / 60,
        "history": [vars(record) for record in result.history], "metrics": metrics,
        "torch_threads": torch.get_num_threads(),
    }
    save_weights(args.out, result.model, metadata)
    plot_history(result.history, args.out.with_name(args.out.stem + "_loss.png"),
                 title=f"push GNN ({args.config}) on {len(data)} pushes")
    if result.stopped == "time budget":
        out.print(f"stopped after --max-minutes {args.max_minutes:g}; the weights are the best "
                  f"so far; run the same command again to continue from {checkpoint}")
    elif not args.keep_checkpoint:
        os.remove(checkpoint)
    out.print(f"weights: {args.out} (epoch {result.best_epoch + 1} of {len(result.history)}, "
              f"{result.stopped}); loss curve: {args.out.stem}_loss.png")
    for name, values in metrics.items():
        m, b = values["model"], values["no_motion"]
        out.print(f"{name:5s}  {m['position_cm_mean']:.2f} ± {m['position_cm_std']:.2f} cm  "
                  f"{m['orientation_deg_mean']:.2f} ± {m['orientation_deg_std']:.2f}°   "
                  f"(no motion {b['position_cm_mean']:.2f} cm, {b['orientation_deg_mean']:.2f}°)")
    return 0


def _register_push(kinds: argparse._SubParsersAction) -> None:
    parser = kinds.add_parser(
        "push", help="the push effect graph network (thesis §4.1.3)",
        description=(
            "Adam on the MSE of position and rotation, 70/20/10 split by scene, early "
            "stopping on the validation loss, a checkpoint after every epoch (written "
            "atomically; rerun the same command to continue an interrupted run), a loss "
            "curve PNG next to the weights. On a CPU shared with other jobs use --threads 1: "
            "two threads that wait for each other stall badly when a core is taken."
        ),
    )
    parser.add_argument("--data", type=Path, required=True, metavar="DIR",
                        help="a `stacktamp datagen push` folder")
    parser.add_argument("--out", type=output_file, default=str(TRAINED_PUSH_WEIGHTS),
                        metavar="PATH",
                        help=f"weights file (default {TRAINED_PUSH_WEIGHTS}; the shipped "
                        f"weights, {DEFAULT_WEIGHTS}, are only written when named)")
    parser.add_argument("--config", default="default",
                        help="model configuration (prediction/push/model.py CONFIGS): "
                        "default | thesis | small | small-global-mean | small-mean | "
                        "small-mean-shapes | medium-mean-shapes (these two read shape "
                        "kinds: for --profile mixed data)")
    parser.add_argument("--epochs", type=int, default=100, metavar="E")
    parser.add_argument("--batch", type=int, default=256, metavar="B")
    parser.add_argument("--lr", type=float, default=1e-3)
    parser.add_argument("--seed", type=int, default=0, metavar="S")
    parser.add_argument("--patience", type=int, default=8,
                        help="early stopping: epochs without a better validation loss")
    parser.add_argument("--objects", type=object_count_range, default=None, metavar="MIN-MAX",
                        help="train only on pushes in scenes of MIN-MAX objects")
    parser.add_argument("--huber", type=float, default=None, metavar="DELTA",
                        help="Huber loss with threshold DELTA (standardized units) instead of "
                        "the thesis's MSE")
    parser.add_argument("--no-mirror", action="store_true",
                        help="no mirror augmentation (reflecting pushes across the push axis)")
    parser.add_argument("--max-pushes", type=int, default=None, metavar="N",
                        help="use only the first N pushes of each split (quick runs)")
    parser.add_argument("--max-minutes", type=float, default=None, metavar="T",
                        help="stop after the epoch that passes T minutes, write the best "
                        "weights so far and keep the checkpoint (rerun to continue)")
    parser.add_argument("--checkpoint", type=output_file, default=None, metavar="PATH",
                        help="checkpoint file (default: OUT.ckpt)")
    parser.add_argument("--keep-checkpoint", action="store_true",
                        help="keep the checkpoint after training finished")
    parser.add_argument("--threads", type=int, default=None, metavar="N",
                        help="torch CPU threads (default: torch's choice)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run_push)


def _int_list(text: str) -> tuple[int, ...]:
    try:
        values = tuple(int(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated integers, got {text!r}") from None
    if any(v < 1 for v in values):
        raise argparse.ArgumentTypeError(f"expected integers >= 1, got {text!r}")
    return values


def run_bag(args: argparse.Namespace) -> int:
    import json

    import torch

    from prediction.bag.data import load_trajectories
    from prediction.bag.model import KINDS, BagModelConfig
    from prediction.bag.training import (
        BagTrainConfig,
        metadata_of,
        save_weights,
        train,
        weights_path,
    )

    kinds = tuple(k.strip() for k in args.kinds.split(","))
    unknown = [k for k in kinds if k not in KINDS]
    if unknown:
        raise InputError(f"--kinds: unknown {unknown}; expected a comma-separated subset of "
                         f"{list(KINDS)}")
    if args.threads is not None:
        if args.threads < 1:
            raise InputError(f"--threads: expected >= 1, got {args.threads}")
        torch.set_num_threads(args.threads)
    torch.set_flush_denormal(True)
    out = console()
    trajectories = load_trajectories(args.data, args.seed)
    by_split = {s: [t for t in trajectories if t.split == s] for s in ("train", "val", "test")}
    out.print(f"{len(trajectories)} trajectories from {args.data}: "
              + ", ".join(f"{len(v)} {k}" for k, v in by_split.items()))
    manifest_path = args.data / "dataset.json"
    manifest = json.loads(manifest_path.read_text()) if manifest_path.exists() else None
    config = BagTrainConfig(epochs=args.epochs, batch=args.batch, lr=args.lr, seed=args.seed,
                            patience=args.patience, max_minutes=args.max_minutes,
                            max_samples=args.max_samples)
    for horizon in args.horizons:
        for kind in kinds:
            model_config = BagModelConfig(kind, horizon)

            def on_epoch(record, improved: bool, kind=kind, horizon=horizon) -> None:
                out.print(f"{kind} h={horizon} epoch {record.epoch + 1:3d}  train "
                          f"{record.train_loss:.4f}  val {record.val_loss:.4f}  "
                          f"{record.elapsed_s / 60:.1f} min{'  *' if improved else ''}")

            model, history, best = train(model_config, config, by_split["train"],
                                         by_split["val"], on_epoch)
            path = weights_path(kind, horizon, args.out_dir)
            save_weights(path, model, metadata_of(config, history, best, {
                "command": "stacktamp " + " ".join(sys.argv[1:]), "dataset": manifest,
                "trajectories": {k: len(v) for k, v in by_split.items()},
                "torch_threads": torch.get_num_threads()}))
            out.print(f"weights: {path} (epoch {best + 1} of {len(history)}, val loss "
                      f"{history[best].val_loss:.4f})")
    return 0


def _register_bag(kinds: argparse._SubParsersAction) -> None:
    parser = kinds.add_parser(
        "bag", help="the bag APM and PPM modules for horizons 1 and 5 (thesis §4.2.4)",
        description=(
            "Trains each (module, horizon) on a `stacktamp datagen bag` folder: the APM "
            "(active-vertex classifier, cross-entropy) and the PPM (position regression, "
            "MSE), Adam, early stopping on the validation split of the 80/10/10 split by "
            "trajectory; writes OUT_DIR/bag_{apm,ppm}_h{1,5}.pt. On a shared CPU use "
            "--threads 1."
        ),
    )
    parser.add_argument("--data", type=Path, required=True, metavar="DIR",
                        help="a `stacktamp datagen bag` folder")
    parser.add_argument("--out-dir", type=output_folder, default=str(TRAINED_WEIGHTS_DIR),
                        metavar="DIR", help=f"weights folder (default {TRAINED_WEIGHTS_DIR}; "
                        f"the shipped ones, {DEFAULT_WEIGHTS.parent}, only when named)")
    parser.add_argument("--kinds", default="apm,ppm", metavar="LIST",
                        help="modules to train: apm, ppm or apm,ppm (default)")
    parser.add_argument("--horizons", type=_int_list, default=(1, 5), metavar="LIST",
                        help="horizons in frames (default 1,5)")
    parser.add_argument("--epochs", type=int, default=30, metavar="E")
    parser.add_argument("--batch", type=int, default=64, metavar="B")
    parser.add_argument("--lr", type=float, default=1e-3)
    parser.add_argument("--seed", type=int, default=0, metavar="S",
                        help="seed of the split, the shuffling and the initialization")
    parser.add_argument("--patience", type=int, default=5,
                        help="early stopping: epochs without a better validation loss")
    parser.add_argument("--max-minutes", type=float, default=None, metavar="T",
                        help="per module: stop after the epoch that passes T minutes")
    parser.add_argument("--max-samples", type=int, default=None, metavar="N",
                        help="training pairs per epoch (a seeded random subset)")
    parser.add_argument("--threads", type=int, default=None, metavar="N",
                        help="torch CPU threads (default: torch's choice)")
    parser.set_defaults(func=run_bag)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("train", help="train prediction models",
                                   description="Trains the learned prediction models.")
    kinds = parser.add_subparsers(title="models", metavar="MODEL", required=True)
    _register_push(kinds)
    _register_bag(kinds)
