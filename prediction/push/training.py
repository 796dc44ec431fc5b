"""Training and evaluating the push graph network (thesis §4.1.3-4.1.4).

Adam on the MSE of `PushGNN.loss`, batches of pushes drawn from the training scenes
(70/20/10 split by scene), one checkpoint per epoch written atomically (temporary file,
then `os.replace`) holding the model, the optimizer, the learning-rate schedule, the
best weights so far and the history: an interrupted run given the same arguments
continues from its last checkpoint and ends where an uninterrupted run would have.
Early stopping keeps the weights of the epoch with the lowest validation loss.
"""

import copy
import dataclasses
import datetime
import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from perception.errors import InputError
from prediction.push.data import PushBatch, PushData, split_by_scene
from prediction.push.model import Normalization, PushGNN, PushModelConfig
from prediction.push.shards import MANIFEST
from prediction.weights_file import atomic_save, load_model, save_model

WEIGHTS_FORMAT = "stacktamp-push-gnn-v1"
CHECKPOINT_FORMAT = "stacktamp-push-gnn-checkpoint-v1"


@dataclass(frozen=True)
class TrainConfig:
    """Everything that decides a training run's result."""

    data: str
    model: PushModelConfig = field(default_factory=PushModelConfig)
    epochs: int = 100
    batch: int = 256
    lr: float = 1e-3
    seed: int = 0
    patience: int = 8
    """Stop after this many epochs without a better validation loss."""
    lr_patience: int = 3
    """Halve the learning rate after this many epochs without improvement (0: never)."""
    objects: tuple[int, int] | None = None
    """Train and validate only on scenes with this many objects (e.g. (2, 3))."""
    val_pushes: int = 8000
    """Validation pushes evaluated per epoch (a fixed seeded subset of the split)."""
    max_pushes: int | None = None
    """Use only the first this many pushes of each split (quick runs)."""
    mirror: bool = True
    """Augment: mirror half the training pushes of each batch across the push axis."""
    huber_delta: float | None = None
    """Train (and early-stop) on the Huber loss with this threshold instead of the MSE."""

    def __post_init__(self) -> None:
        for name in ("epochs", "batch", "val_pushes"):
            if getattr(self, name) < 1:
                raise InputError(f"--{name}: expected >= 1, got {getattr(self, name)}")
        if self.batch < 2:
            raise InputError(f"--batch: batch normalization needs >= 2 pushes, got {self.batch}")
        if not self.lr > 0:
            raise InputError(f"--lr: expected > 0, got {self.lr}")

    def to_dict(self) -> dict:
        values = dataclasses.asdict(self)
        values["objects"] = list(self.objects) if self.objects else None
        return values


@dataclass(frozen=True)
class Errors:
    """Per-object errors of one set of pushes."""

    position_m: np.ndarray
    """[n] Euclidean position error."""
    angle_rad: np.ndarray
    """[n] angle of R_gtᵀ R_pred."""

    def summary(self) -> dict[str, float]:
        cm, deg = 100 * self.position_m, np.degrees(self.angle_rad)
        if not len(cm):
            cm = deg = np.full(1, np.nan)
        return {"objects": int(len(self.position_m)),
                "position_cm_mean": float(cm.mean()), "position_cm_std": float(cm.std()),
                "orientation_deg_mean": float(deg.mean()),
                "orientation_deg_std": float(deg.std()),
                "position_cm_median": float(np.median(cm)),
                "position_cm_p95": float(np.percentile(cm, 95)),
                "orientation_deg_median": float(np.median(deg)),
                "orientation_deg_p95": float(np.percentile(deg, 95))}


def rotation_angle(r_true: np.ndarray, r_pred: np.ndarray) -> np.ndarray:
    """Angle [n] of R_trueᵀ R_pred for rotation matrices [n, 3, 3] (float64, atan2 form)."""
    diff = np.swapaxes(r_true, -1, -2) @ r_pred
    trace = np.trace(diff, axis1=-2, axis2=-1)
    skew = np.stack([diff[:, 2, 1] - diff[:, 1, 2], diff[:, 0, 2] - diff[:, 2, 0],
                     diff[:, 1, 0] - diff[:, 0, 1]], axis=-1)
    return np.arctan2(np.linalg.norm(skew, axis=-1), trace - 1.0)


def pose_errors(position: torch.Tensor, rotation: torch.Tensor, batch: PushBatch) -> Errors:
    position_m = np.linalg.norm((position - batch.position_after).double().numpy(), axis=-1)
    angle = rotation_angle(batch.rotation_after.double().numpy(), rotation.double().numpy())
    return Errors(position_m, angle)


def evaluate(model: PushGNN | None, data: PushData, index: np.ndarray,
             batch_size: int = 2048) -> Errors:
    """Per-object errors of `model` on pushes `index`; `None` is the no-motion baseline."""
    parts = []
    if model is not None:
        model.eval()
    with torch.inference_mode():
        for start in range(0, len(index), batch_size):
            batch = data.batch(index[start:start + batch_size])
            if model is None:
                x = batch.graphs.x
                position, rotation = x[:, :3], x[:, 3:12].reshape(-1, 3, 3)
            else:
                position, rotation = model.predict(batch.graphs)
            parts.append(pose_errors(position, rotation, batch))
    if not parts:
        return Errors(np.zeros(0), np.zeros(0))
    return Errors(np.concatenate([p.position_m for p in parts]),
                  np.concatenate([p.angle_rad for p in parts]))


def normalization_of(data: PushData, index: np.ndarray, config: PushModelConfig,
                     batch_size: int = 4096) -> Normalization:
    """Input and target statistics of the pushes `index` (the training split)."""
    xs, edges, targets = [], [], []
    identity = PushGNN(config, Normalization.identity(config.node_inputs))
    for start in range(0, len(index), batch_size):
        batch = data.batch(index[start:start + batch_size])
        xs.append(batch.graphs.x[:, :config.node_inputs])
        edges.append(batch.graphs.edge_attr)
        targets.append(identity.target(batch.graphs, batch.position_after, batch.rotation_after))
    edge_attr = torch.cat(edges) if sum(len(e) for e in edges) > 1 \
        else torch.zeros(2, 3)
    return Normalization.of(torch.cat(xs), edge_attr, torch.cat(targets))


@dataclass
class EpochRecord:
    epoch: int
    train_loss: float
    val_loss: float
    val_position_cm: float
    val_orientation_deg: float
    lr: float
    elapsed_s: float


def dataset_manifest(folder: Path) -> dict:
    try:
        return json.loads((Path(folder) / MANIFEST).read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise InputError(f"{folder}: unreadable {MANIFEST} ({error})") from None


def _val_loss(model: PushGNN, data: PushData, index: np.ndarray, huber_delta: float | None,
              batch_size: int = 2048) -> float:
    model.eval()
    total, count = 0.0, 0
    with torch.inference_mode():
        for start in range(0, len(index), batch_size):
            batch = data.batch(index[start:start + batch_size])
            loss = model.loss(batch.graphs, batch.position_after, batch.rotation_after,
                              huber_delta)
            total += float(loss) * batch.graphs.x.shape[0]
            count += batch.graphs.x.shape[0]
    return total / max(count, 1)


@dataclass(frozen=True)
class TrainResult:
    model: PushGNN
    history: list[EpochRecord]
    best_epoch: int
    stopped: str
    """"early stopping", "epochs" or "time budget"."""
    splits: dict[str, np.ndarray]


def train(
    config: TrainConfig, checkpoint: Path, max_minutes: float | None = None,
    on_batch: Callable[[int, int], None] | None = None,
    on_epoch: Callable[[EpochRecord, bool], None] | None = None,
    data: PushData | None = None,
) -> TrainResult:
    """Trains a push model, resuming from `checkpoint` if it exists.

    `max_minutes` bounds this call's training time (it stops after the epoch that
    crosses it; rerunning continues). `on_batch(done, total)` and `on_epoch(record,
    improved)` report progress.
    """
    # Long by design: one resumable training loop (restore, epochs, validation,
    # checkpoint, early stop), whose steps share the optimizer and schedule state.
    data = PushData.load(Path(config.data), config.objects) if data is None else data
    splits = split_by_scene(data.scene_index, config.seed)
    if config.max_pushes is not None:
        splits = {name: index[:config.max_pushes] for name, index in splits.items()}
    if len(splits["train"]) < 2 or len(splits["val"]) < 1:
        raise InputError(f"{config.data}: too few scenes to split 70/20/10 "
                         f"({len(np.unique(data.scene_index))} scenes)")
    val_index = splits["val"]
    if len(val_index) > config.val_pushes:
        val_index = np.sort(np.random.default_rng(config.seed).choice(
            val_index, config.val_pushes, replace=False))

    torch.manual_seed(config.seed)
    state = _load_checkpoint(checkpoint, config)
    if state is None:
        normalization = normalization_of(data, splits["train"], config.model)
        model = PushGNN(config.model, normalization)
    else:
        model = PushGNN(config.model)
        model.load_state_dict(state["model"])
    optimizer = torch.optim.Adam(model.parameters(), lr=config.lr)
    scheduler = torch.optim.lr_scheduler.ReduceLROnPlateau(
        optimizer, factor=0.5, patience=max(config.lr_patience, 1))
    history: list[EpochRecord] = []
    best_state, best_loss, best_epoch, elapsed_s = copy.deepcopy(model.state_dict()), \
        float("inf"), -1, 0.0
    if state is not None:
        optimizer.load_state_dict(state["optimizer"])
        scheduler.load_state_dict(state["scheduler"])
        torch.set_rng_state(state["torch_rng"])
        history = [EpochRecord(**record) for record in state["history"]]
        best_state, best_loss, best_epoch = state["best_model"], state["best_loss"], \
            state["best_epoch"]
        elapsed_s = state["elapsed_s"]

    started = time.monotonic()
    stopped = "epochs"
    train_index = splits["train"]
    batches = -(-len(train_index) // config.batch)
    for epoch in range(len(history), config.epochs):
        if history and epoch - 1 - best_epoch >= config.patience:
            stopped = "early stopping"
            break
        epoch_start = time.monotonic()
        model.train()
        rng = np.random.default_rng([config.seed, epoch])
        order = rng.permutation(train_index)
        total, count = 0.0, 0
        for number, start in enumerate(range(0, len(order), config.batch)):
            chunk = order[start:start + config.batch]
            if len(chunk) < 2:
                continue
            flip = rng.random(len(chunk)) < 0.5 if config.mirror else None
            batch = data.batch(chunk, flip)
            loss = model.loss(batch.graphs, batch.position_after, batch.rotation_after,
                              config.huber_delta)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            total += loss.item() * len(chunk)
            count += len(chunk)
            if on_batch:
                on_batch(number + 1, batches)
        val_loss = _val_loss(model, data, val_index, config.huber_delta)
        val = evaluate(model, data, val_index).summary()
        if config.lr_patience:
            scheduler.step(val_loss)
        elapsed_s += time.monotonic() - epoch_start
        record = EpochRecord(epoch, total / max(count, 1), val_loss, val["position_cm_mean"],
                             val["orientation_deg_mean"], optimizer.param_groups[0]["lr"],
                             elapsed_s)
        history.append(record)
        improved = val_loss < best_loss
        if improved:
            best_loss, best_epoch = val_loss, epoch
            best_state = copy.deepcopy(model.state_dict())
        atomic_save({
            "format": CHECKPOINT_FORMAT, "config": config.to_dict(), "model": model.state_dict(),
            "optimizer": optimizer.state_dict(), "scheduler": scheduler.state_dict(),
            "torch_rng": torch.get_rng_state(), "history": [dataclasses.asdict(r)
                                                            for r in history],
            "best_model": best_state, "best_loss": best_loss, "best_epoch": best_epoch,
            "elapsed_s": elapsed_s,
        }, checkpoint)
        if on_epoch:
            on_epoch(record, improved)
        if epoch + 1 < config.epochs and max_minutes is not None and \
                time.monotonic() - started >= 60 * max_minutes:
            stopped = "time budget"
            break
    else:
        if history and len(history) - 1 - best_epoch >= config.patience:
            stopped = "early stopping"
    model.load_state_dict(best_state)
    model.eval()
    return TrainResult(model, history, best_epoch, stopped, splits)


def _load_checkpoint(path: Path, config: TrainConfig) -> dict | None:
    if not path.exists():
        return None
    try:
        state = torch.load(path, weights_only=True)
    except Exception as error:  # noqa: BLE001 - any unreadable file is reported the same way
        raise InputError(f"{path}: unreadable checkpoint ({error}); delete it to start over") \
            from None
    if state.get("format") != CHECKPOINT_FORMAT:
        raise InputError(f"{path}: not a push training checkpoint")
    saved = dict(state["config"])
    # Model options added since the checkpoint was written take their defaults.
    saved["model"] = PushModelConfig.from_dict(saved["model"]).to_dict()
    if saved != config.to_dict():
        raise InputError(f"{path}: checkpoint of a run with other parameters "
                         f"{state['config']}; asked for {config.to_dict()}. Delete it or "
                         "use another --checkpoint.")
    return state


def save_weights(path: Path, model: PushGNN, metadata: dict) -> None:
    """The model, its configuration and normalization, and `metadata`, written atomically."""
    save_model(path, model, metadata, WEIGHTS_FORMAT)


def load_weights(path: Path) -> tuple[PushGNN, dict]:
    """The model in evaluation mode and the metadata saved with it."""
    return load_model(path, WEIGHTS_FORMAT,
                      lambda config: PushGNN(PushModelConfig.from_dict(config)), "push")


def today() -> str:
    return datetime.date.today().isoformat()
