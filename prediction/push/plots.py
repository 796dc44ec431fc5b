"""Loss curves of a push training run as a PNG."""

from collections.abc import Sequence
from pathlib import Path


def plot_history(history: Sequence, path: Path, title: str = "push GNN") -> None:
    """Train/val loss (log scale) and validation errors per epoch of `EpochRecord`s."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    epochs = [r.epoch + 1 for r in history]
    figure, (loss_axis, error_axis) = plt.subplots(1, 2, figsize=(10, 4))
    loss_axis.semilogy(epochs, [r.train_loss for r in history], label="train")
    loss_axis.semilogy(epochs, [r.val_loss for r in history], label="validation")
    loss_axis.set_xlabel("epoch")
    loss_axis.set_ylabel("training loss (standardized units)")
    loss_axis.legend()
    loss_axis.grid(alpha=0.3)
    error_axis.plot(epochs, [r.val_position_cm for r in history], color="tab:blue")
    error_axis.set_xlabel("epoch")
    error_axis.set_ylabel("validation position error [cm]", color="tab:blue")
    twin = error_axis.twinx()
    twin.plot(epochs, [r.val_orientation_deg for r in history], color="tab:red")
    twin.set_ylabel("validation orientation error [°]", color="tab:red")
    error_axis.grid(alpha=0.3)
    figure.suptitle(title)
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=80)
    plt.close(figure)
