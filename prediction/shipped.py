"""Where the shipped model weights lie (a module without torch, for the command line's help)."""

from pathlib import Path

WEIGHTS_DIR = Path(__file__).parent / "weights"
DEFAULT_WEIGHTS = WEIGHTS_DIR / "push_gnn.pt"
"""The push graph network's weights (prediction/weights/README.md)."""
