"""Offscreen pictures of a simulated world."""

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from robot.renderers import shared_renderer
from robot.world import OVERVIEW_CAMERA, World


@dataclass(frozen=True)
class Picture:
    """An RGB image and the object labels to draw on it."""

    rgb: np.ndarray
    """Shape (H, W, 3), uint8."""
    labels: tuple[tuple[str, float, float], ...]
    """(object name, pixel column, pixel row) of each object centre in view."""


def project_to_pixels(
    model: mujoco.MjModel, data: mujoco.MjData, camera: str, points_m: np.ndarray,
    width: int, height: int,
) -> np.ndarray:
    """Pixel (column, row) of world points (N, 3) in a named camera; NaN behind the camera."""
    cam = model.camera(camera).id
    position, rotation = data.cam_xpos[cam], data.cam_xmat[cam].reshape(3, 3)
    local = (points_m - position) @ rotation  # camera frame: x right, y up, looks along -z
    focal_px = height / 2 / np.tan(np.deg2rad(model.cam_fovy[cam]) / 2)
    depth = -local[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        columns = width / 2 + focal_px * local[:, 0] / depth
        rows = height / 2 - focal_px * local[:, 1] / depth
    pixels = np.stack([columns, rows], axis=1)
    pixels[depth <= 0] = np.nan
    return pixels


def render_world(
    world: World, data: mujoco.MjData, camera: str = OVERVIEW_CAMERA,
    width: int = 960, height: int = 720,
) -> Picture:
    """Renders the world from a named camera, with the pixel position of each object."""
    renderer = shared_renderer(world.model, height, width)
    renderer.update_scene(data, camera=camera)
    rgb = renderer.render().copy()
    centres = world.object_qpos(data)[:, :3]
    pixels = project_to_pixels(world.model, data, camera, centres, width, height)
    labels = tuple(
        (name, float(u), float(v)) for name, (u, v) in zip(world.scene.names, pixels, strict=True)
        if np.isfinite(u) and 0 <= u < width and 0 <= v < height
    )
    return Picture(rgb, labels)


def save_picture(picture: Picture, path: Path, title: str = "") -> None:
    """Writes the picture as PNG with object names drawn at their centres."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    height, width, _ = picture.rgb.shape
    figure = plt.figure(figsize=(width / 100, height / 100), dpi=100)
    axes = figure.add_axes((0, 0, 1, 1))
    axes.imshow(picture.rgb)
    axes.set_axis_off()
    for name, column, row in picture.labels:
        axes.annotate(
            name, (column, row), xytext=(0, -24), textcoords="offset points", ha="center",
            fontsize=11, color="white",
            bbox={"boxstyle": "round,pad=0.25", "fc": "black", "alpha": 0.6, "lw": 0},
        )
    if title:
        axes.text(12, 24, title, fontsize=13, color="black",
                  bbox={"boxstyle": "round,pad=0.3", "fc": "white", "alpha": 0.8, "lw": 0})
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=100)
    plt.close(figure)
