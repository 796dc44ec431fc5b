"""Model weights files: one torch dict tagged with a format, written atomically, read back
with a clear message when the file is missing, unreadable or of another kind."""

from collections.abc import Callable
from pathlib import Path

import torch

from perception.atomic_files import atomic_path
from perception.errors import InputError

__all__ = ["atomic_save", "load_model", "save_model"]


def atomic_save(value: dict, path: Path) -> None:
    """`torch.save` to a temporary file beside `path`, then renamed: never a half file."""
    with atomic_path(path) as temporary:
        torch.save(value, temporary)


def save_model(path: Path, model: torch.nn.Module, metadata: dict, format_tag: str) -> None:
    """The model (with its `config.to_dict()`), its weights and `metadata`."""
    atomic_save({"format": format_tag, "config": model.config.to_dict(),
                 "state_dict": model.state_dict(), "metadata": metadata}, path)


def load_model(path: Path, format_tag: str, build: Callable[[dict], torch.nn.Module],
               kind: str) -> tuple[torch.nn.Module, dict]:
    """The model `build(config dict)` with the saved weights, in evaluation mode, and its
    metadata; `kind` names the model in messages (`stacktamp train KIND` makes one)."""
    if not Path(path).exists():
        raise InputError(f"{path}: no such model file; train one with `stacktamp train {kind}`")
    try:
        state = torch.load(path, weights_only=True)
    except OSError as error:  # unreadable: say why
        raise InputError(f"{path}: cannot read the model file ({error})") from None
    except Exception:  # noqa: BLE001
        # torch's own message runs to a page and advises weights_only=False, which would run
        # code from the file: it is not passed on
        raise InputError(f"{path}: not a {kind} model file (torch cannot read it as plain "
                         "weights)") from None
    if not isinstance(state, dict) or state.get("format") != format_tag:
        raise InputError(f"{path}: not a {kind} model file (expected format {format_tag})")
    model = build(state["config"])
    model.load_state_dict(state["state_dict"])
    model.eval()
    return model, state["metadata"]
