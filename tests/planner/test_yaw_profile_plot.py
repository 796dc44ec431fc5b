"""The Fig. 5.8 picture of a run's report (`planner.reporting.yaw_profile_plot`)."""

import numpy as np

from planner.reporting.yaw_profile_plot import draw_yaw_profile
from robot.skills.push_yaw_profile import YawProfile


def test_the_picture_is_written_with_gaps_and_marks(tmp_path) -> None:
    yaws = np.linspace(-np.pi / 2, np.pi / 2, 37)
    left = np.where(yaws < 0.3, 0.2 + 0.1 * np.cos(yaws), np.nan)  # infeasible beyond 17°
    right = np.full(37, np.nan)  # the right arm reaches no yaw
    profile = YawProfile(yaws, {"left": left, "right": right}, None, 1.0)
    path = tmp_path / "pictures" / "yaw_profile_1.png"
    draw_yaw_profile(profile, path, "push 1", executed=("left", float(yaws[10])))
    assert path.stat().st_size > 5000
    # an executed yaw the fine samples found no plan for is drawn as a line, not refused
    draw_yaw_profile(profile, tmp_path / "other.png", "push 1", executed=("right", 0.0))
    assert (tmp_path / "other.png").stat().st_size > 5000
    assert not profile.yaws_rad.flags.writeable
