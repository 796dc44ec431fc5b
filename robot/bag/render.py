"""Offscreen pictures of the bag world: one frame, or a row of frames as one PNG."""

from pathlib import Path

import mujoco
import numpy as np

from robot.bag.world import CAMERA, BagWorld


class BagRenderer:
    """Renders frames of one bag world from its overview camera (needs MUJOCO_GL=egl
    or osmesa without a display)."""

    def __init__(self, world: BagWorld, width: int = 480, height: int = 360) -> None:
        self.world = world
        self.renderer = mujoco.Renderer(world.model, height=height, width=width)

    def render(self) -> np.ndarray:
        """The current state as RGB, shape (H, W, 3) uint8."""
        self.renderer.update_scene(self.world.data, camera=CAMERA)
        return self.renderer.render().copy()

    def close(self) -> None:
        self.renderer.close()


def save_strip(frames: list[np.ndarray], labels: list[str], path: Path, title: str) -> None:
    """Writes frames side by side with a label under each and a title above."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    height, width, _ = frames[0].shape
    figure, axes = plt.subplots(1, len(frames), figsize=(len(frames) * width / 100,
                                                        height / 100 + 0.6), dpi=100)
    for axis, frame, label in zip(np.atleast_1d(axes), frames, labels, strict=True):
        axis.imshow(frame)
        axis.set_axis_off()
        axis.set_title(label, fontsize=10)
    figure.suptitle(title, fontsize=12)
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=100)
    plt.close(figure)
