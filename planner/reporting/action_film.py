"""Films of what the robot did: one video per executed action, for the person who reads
the report.

The world (`planner.execution.sim_world`) records while the body acts: an observer of the world's
`MjData` (`robot.step_observers`, told after every control period of the skills and of
settling) keeps the world's joint positions every 1/`fps` simulated seconds (the robot's
arms and the objects; nothing is rendered meanwhile, and no other simulation, the
robot's own model of the scene or a dry run, is watched). After the run the
report renders each action's frames from one observer camera, beside the table facing
the robot, and writes them as H.264 MP4 (`imageio-ffmpeg`). This reads the true world,
like the scorer, and decides nothing.
"""

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from perception.atomic_files import atomic_path
from robot.renderers import shared_renderer
from robot.step_observers import observing

__all__ = ["FILM", "Film", "FilmOptions", "Recorder", "Take", "write_video"]


@dataclass(frozen=True)
class FilmOptions:
    fps: float = 12.0
    """Frames per simulated second (the video plays at this rate: real time)."""
    width_px: int = 480
    height_px: int = 360
    azimuth_deg: float = 215.0
    """The observer camera looks from the table's far left corner back at the robot."""
    elevation_deg: float = -28.0
    distance_m: float = 2.1
    lookat_above_table_m: float = 0.15
    max_frames: int = 1800
    """A take stops recording past this (2.5 min at 12 fps): a bounded file per action."""


FILM = FilmOptions()


@dataclass(frozen=True)
class Take:
    """The world's joint positions during one action, every 1/fps simulated seconds."""

    qpos: np.ndarray
    """Shape (F, nq)."""
    fps: float

    @property
    def frames(self) -> int:
        return int(self.qpos.shape[0])


@dataclass(frozen=True)
class Film:
    """A run's takes and what rendering them needs."""

    model: mujoco.MjModel
    takes: tuple[Take | None, ...]
    """`takes[k]`: the action whose end the world recorded as its k-th true scene (the
    scorer's `trace[k]`; the execution record of step k)."""
    table_top_z_m: float
    table_xy_m: tuple[float, float]

    def take(self, step: int) -> Take | None:
        return self.takes[step] if 0 <= step < len(self.takes) else None


class Recorder:
    """Keeps the joint positions of one `MjData` while `recording()` is active."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData,
                 options: FilmOptions = FILM) -> None:
        self.model, self.data, self.options = model, data, options
        self._frames: list[np.ndarray] = []
        self._next_s = 0.0

    def _on_step(self, data: mujoco.MjData) -> None:
        if data.time < self._next_s:
            return
        if len(self._frames) < self.options.max_frames:
            self._frames.append(data.qpos.copy())
        self._next_s = data.time + 1.0 / self.options.fps

    @contextmanager
    def recording(self) -> Iterator[None]:
        """Records `data` after every control period inside the block
        (`robot.step_observers`)."""
        self._frames.append(self.data.qpos.copy())
        self._next_s = self.data.time + 1.0 / self.options.fps
        try:
            with observing(self.data, self._on_step):
                yield
        finally:
            self._frames.append(self.data.qpos.copy())

    def take(self) -> Take | None:
        """What was recorded since the last take (None when nothing moved)."""
        frames, self._frames = self._frames, []
        if len(frames) < 2:
            return None
        return Take(np.array(frames), self.options.fps)


def _observer(table_top_z_m: float, table_xy_m: Sequence[float],
              options: FilmOptions) -> mujoco.MjvCamera:
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = [table_xy_m[0] - 0.25, table_xy_m[1], table_top_z_m
                        + options.lookat_above_table_m]
    camera.azimuth, camera.elevation = options.azimuth_deg, options.elevation_deg
    camera.distance = options.distance_m
    return camera


def write_video(film: Film, take: Take, path: Path, options: FilmOptions = FILM) -> Path:
    """Renders `take` from the observer camera and writes it to `path` (MP4, H.264)."""
    import imageio_ffmpeg

    model = film.model
    data = mujoco.MjData(model)
    camera = _observer(film.table_top_z_m, film.table_xy_m, options)
    size = (options.width_px, options.height_px)
    with atomic_path(path, suffix=".mp4") as tmp:
        writer = imageio_ffmpeg.write_frames(str(tmp), size, fps=take.fps, codec="libx264",
                                             pix_fmt_out="yuv420p", quality=6,
                                             macro_block_size=8, ffmpeg_log_level="error")
        writer.send(None)
        try:
            renderer = shared_renderer(model, options.height_px, options.width_px)
            # shadows and reflections cost 75 of 95 ms a frame in software GL (the scene
            # keeps its flags across update_scene)
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
            for qpos in take.qpos:
                data.qpos[:] = qpos
                mujoco.mj_kinematics(model, data)
                mujoco.mj_camlight(model, data)
                renderer.update_scene(data, camera=camera)
                writer.send(np.ascontiguousarray(renderer.render()))
        finally:
            writer.close()
    return path
