"""Offscreen renderers kept for reuse, one per model and image size on each thread.

    renderer = shared_renderer(world.model, height_px=480, width_px=640)
    renderer.update_scene(data, camera=-1)
    rgb = renderer.render()

Creating a `mujoco.Renderer` makes a GL context and uploads the model's meshes and
textures: 0.4 s in software GL, longer than the three frames a look renders. A renderer
handed out again has its depth and segmentation rendering off and its scene's render
flags (shadows, reflections, ...) back at the defaults, so it draws what a new one would.
"""

import threading
from collections import OrderedDict

import mujoco

__all__ = ["MAX_KEPT", "close_kept_renderers", "shared_renderer"]

MAX_KEPT = 4
"""Renderers kept per thread (each holds a GL context and the model's meshes)."""

_kept = threading.local()  # a GL context is current on one thread at a time


def shared_renderer(model: mujoco.MjModel, height_px: int, width_px: int) -> mujoco.Renderer:
    """A renderer of `model` at `width_px` x `height_px`, reused across calls on this thread
    (the least recently used is closed beyond `MAX_KEPT`)."""
    kept: OrderedDict | None = getattr(_kept, "renderers", None)
    if kept is None:
        kept = _kept.renderers = OrderedDict()
    key = (id(model), height_px, width_px)
    entry = kept.get(key)
    if entry is None:  # an entry holds its model, so no other model can take that id
        renderer = mujoco.Renderer(model, height=height_px, width=width_px)
        entry = (model, renderer, renderer.scene.flags.copy())
        kept[key] = entry
        _close_oldest(kept, MAX_KEPT)
    kept.move_to_end(key)
    _, renderer, default_flags = entry
    renderer.disable_depth_rendering()
    renderer.disable_segmentation_rendering()
    renderer.scene.flags[:] = default_flags
    return renderer


def close_kept_renderers() -> int:
    """Closes the renderers kept on this thread, how many: at the end of a run, whose
    models the next run does not render (each holds about 220 MB of GL context and
    meshes, so a process running runs one after another would keep `MAX_KEPT` of them)."""
    kept: OrderedDict | None = getattr(_kept, "renderers", None)
    return 0 if kept is None else _close_oldest(kept, 0)


def _close_oldest(kept: OrderedDict, keep: int) -> int:
    """Closes the least recently used renderers of `kept` beyond `keep`, how many."""
    closed = max(0, len(kept) - keep)
    for _ in range(closed):
        kept.popitem(last=False)[1][1].close()
    return closed
