"""Training of one APM or PPM on bag trajectories; weights files with their metadata.

Adam on the APM's cross-entropy or the PPM's MSE (thesis §4.2.4) over every
(trajectory, frame) pair of the training split with a frame h later, shuffled with a
seeded generator; after each epoch the mean loss on the validation split decides which
weights are kept (the best) and when to stop (`patience` epochs without improvement, or
the time budget). The test split is never read here.
"""

import datetime
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch

from perception.errors import InputError
from prediction.bag.data import BagTrajectory, graphs_at, samples, targets_at
from prediction.bag.model import BagGNN, BagModelConfig, BagNormalization
from prediction.weights_file import load_model, save_model

WEIGHTS_FORMAT = "stacktamp-bag-gnn-v1"
WEIGHTS_DIR = Path(__file__).resolve().parent.parent / "weights"


def weights_path(kind: str, horizon: int, folder: Path = WEIGHTS_DIR) -> Path:
    return Path(folder) / f"bag_{kind}_h{horizon}.pt"


@dataclass(frozen=True)
class BagTrainConfig:
    """Optimization settings of one module."""

    epochs: int = 30
    batch: int = 64
    lr: float = 1e-3
    seed: int = 0
    patience: int = 5
    max_minutes: float | None = None
    max_samples: int | None = None
    """Use at most this many training samples per epoch (a seeded subset; quick runs)."""


@dataclass(frozen=True)
class EpochRecord:
    epoch: int
    train_loss: float
    val_loss: float
    elapsed_s: float


def _batches(index: np.ndarray, size: int) -> list[np.ndarray]:
    return [index[i:i + size] for i in range(0, len(index), size)]


def _batch_loss(model: BagGNN, trajectories: list[BagTrajectory], pairs: np.ndarray,
                horizon: int) -> torch.Tensor:
    chosen = [trajectories[i] for i in pairs[:, 0]]
    graphs = graphs_at(chosen, pairs[:, 1], horizon)
    after = torch.from_numpy(targets_at(chosen, pairs[:, 1], horizon)).float()
    return model.loss(graphs, after)


def normalization_of(trajectories: list[BagTrajectory], horizon: int, seed: int,
                     count: int = 2000) -> BagNormalization:
    """Feature statistics of a seeded sample of training pairs."""
    pairs = samples(trajectories, horizon)
    pick = np.random.default_rng(seed).permutation(len(pairs))[:count]
    chosen = [trajectories[i] for i in pairs[pick, 0]]
    graphs = graphs_at(chosen, pairs[pick, 1], horizon)
    after = torch.from_numpy(targets_at(chosen, pairs[pick, 1], horizon)).float()
    return BagNormalization.of(graphs, after - graphs.position)


def evaluate_loss(model: BagGNN, trajectories: list[BagTrajectory], batch: int = 256) -> float:
    """Mean loss over every pair of `trajectories` (evaluation mode)."""
    pairs = samples(trajectories, model.config.horizon)
    model.eval()
    total, count = 0.0, 0
    with torch.no_grad():
        for chunk in _batches(pairs, batch):
            total += float(_batch_loss(model, trajectories, chunk, model.config.horizon)) \
                * len(chunk)
            count += len(chunk)
    return total / max(count, 1)


def train(model_config: BagModelConfig, config: BagTrainConfig, train_set: list[BagTrajectory],
          val_set: list[BagTrajectory],
          on_epoch: Callable[[EpochRecord, bool], None] | None = None
          ) -> tuple[BagGNN, list[EpochRecord], int]:
    """Trains one module; returns the best model (evaluation mode), the history and the
    best epoch's index."""
    if not train_set or not val_set:
        raise InputError("bag training needs trajectories in both the train and val splits")
    torch.manual_seed(config.seed)
    rng = np.random.default_rng(config.seed)
    horizon = model_config.horizon
    model = BagGNN(model_config, normalization_of(train_set, horizon, config.seed))
    optimizer = torch.optim.Adam(model.parameters(), lr=config.lr)
    pairs = samples(train_set, horizon)
    history: list[EpochRecord] = []
    best_state, best_loss, best_epoch = None, float("inf"), 0
    start = time.monotonic()
    for epoch in range(config.epochs):
        model.train()
        order = rng.permutation(len(pairs))[:config.max_samples]
        losses = []
        for chunk in _batches(pairs[order], config.batch):
            if len(chunk) < 2:  # batch normalization needs two samples
                continue
            loss = _batch_loss(model, train_set, chunk, horizon)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            losses.append(float(loss.detach()))
        val_loss = evaluate_loss(model, val_set)
        record = EpochRecord(epoch, float(np.mean(losses)), val_loss, time.monotonic() - start)
        history.append(record)
        improved = val_loss < best_loss
        if improved:
            best_loss, best_epoch = val_loss, epoch
            best_state = {k: v.clone() for k, v in model.state_dict().items()}
        if on_epoch:
            on_epoch(record, improved)
        out_of_time = config.max_minutes is not None and \
            record.elapsed_s > 60 * config.max_minutes
        if epoch - best_epoch >= config.patience or out_of_time:
            break
    model.load_state_dict(best_state)
    model.eval()
    return model, history, best_epoch


def save_weights(path: Path, model: BagGNN, metadata: dict) -> None:
    """The module, its configuration and normalization, and `metadata`, written atomically."""
    save_model(path, model, metadata, WEIGHTS_FORMAT)


def load_weights(path: Path) -> tuple[BagGNN, dict]:
    """The module in evaluation mode and its metadata."""
    return load_model(path, WEIGHTS_FORMAT,
                      lambda config: BagGNN(BagModelConfig.from_dict(config)), "bag")


def metadata_of(config: BagTrainConfig, history: list[EpochRecord], best_epoch: int,
                extra: dict) -> dict:
    return {"date": datetime.date.today().isoformat(), "train_config": asdict(config),
            "epochs": len(history), "best_epoch": best_epoch + 1,
            "history": [asdict(r) for r in history], **extra}
