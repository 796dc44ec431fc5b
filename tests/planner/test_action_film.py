"""Films of the robot's actions (planner.reporting.action_film): what is recorded, and the video."""

import mujoco
import numpy as np
import pytest

from planner.reporting.action_film import Film, FilmOptions, Recorder, write_video
from robot.step_observers import notify

BALL = """<mujoco><worldbody><light pos="0 0 3"/><geom type="plane" size="1 1 .1"/>
<body pos="0 0 1"><freejoint/><geom size=".05" rgba="1 0 0 1"/></body></worldbody></mujoco>"""


def test_a_take_holds_the_recorded_data_at_the_frame_rate_and_nothing_else():
    model = mujoco.MjModel.from_xml_string(BALL)
    data, other = mujoco.MjData(model), mujoco.MjData(model)
    recorder = Recorder(model, data, FilmOptions(fps=10.0))
    with recorder.recording():
        for _ in range(100):  # 1 s, told every 10 ms as the skills' control loops do
            mujoco.mj_step(model, data, nstep=5)
            notify(data)
            mujoco.mj_step(model, other, nstep=5)
            notify(other)  # another simulation: not filmed
    notify(data)  # nor after the action
    take = recorder.take()
    assert 10 <= take.frames <= 13  # start, 10 frames a second, end
    heights = take.qpos[:, 2]
    assert heights[0] == pytest.approx(1.0) and np.all(np.diff(heights[:5]) < 0)  # it falls
    assert heights[-1] == pytest.approx(data.qpos[2]) and heights[-1] < 0.1  # and lands
    assert recorder.take() is None  # taken: the next action starts afresh


def test_a_video_has_one_frame_per_recorded_pose(tmp_path):
    import imageio_ffmpeg

    model = mujoco.MjModel.from_xml_string(BALL)
    data = mujoco.MjData(model)
    recorder = Recorder(model, data, FilmOptions(fps=24.0))
    with recorder.recording():
        for _ in range(50):
            mujoco.mj_step(model, data, nstep=5)
            notify(data)
    take = recorder.take()
    options = FilmOptions(width_px=160, height_px=120)
    path = write_video(Film(model, (None, take), 0.0, (0.0, 0.0)), take, tmp_path / "a.mp4",
                       options)
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    assert tuple(meta["size"]) == (160, 120) and meta["fps"] == pytest.approx(24.0)
    assert sum(1 for _ in reader) == take.frames
    assert not list(tmp_path.glob("*.part*"))  # written whole, then renamed
