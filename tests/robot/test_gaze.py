"""The head follows the objects: its first aim while that sees them, else turned toward
them within the neck's range."""

import numpy as np
import pytest

from perception.pose import Pose
from perception.primitives import Box
from perception.scene import SceneObject, Table
from robot.depth_camera import head_camera_over
from robot.gaze import FollowingGaze, shares_seen, turn_rad

TABLE = Table((1.2, 1.6, 0.04), 0.85, (0.75, 0.0))
HOME = head_camera_over(TABLE)


def box(name: str, x: float, y: float) -> SceneObject:
    size = (0.10, 0.08, 0.10)
    pose = Pose([x, y, TABLE.top_z_m + size[2] / 2], (1.0, 0.0, 0.0, 0.0))
    return SceneObject(name, Box(size), pose, 0.2)


def turn_of(camera) -> tuple[float, float]:
    """How far `camera` is turned from the home aim (yaw, pitch)."""
    return turn_rad(HOME, np.subtract(camera.target_m, camera.eye_m))


def test_the_first_aim_stays_while_it_sees_every_object():
    gaze = FollowingGaze.of_head("armar6", HOME)
    objects = [box("a", 0.7, 0.1), box("b", 0.6, -0.15)]
    assert gaze.camera_for(objects, 0.95, 0.95) is HOME


@pytest.mark.parametrize("robot", ["armar6", "armar3"])
def test_the_head_turns_toward_objects_its_first_aim_loses(robot):
    """An object far to the left (+y) is out of the first aim; the turned head sees it and
    the one near the middle, and turned left (positive yaw) within the neck's range."""
    gaze = FollowingGaze.of_head(robot, HOME)
    objects = [box("left", 0.55, 0.45), box("middle", 0.65, 0.05)]
    assert (HOME.footprint_share_seen(objects, 0.95) < 0.95).any()
    camera = gaze.camera_for(objects, 0.95, 0.95)
    assert camera is not HOME and camera.eye_m == HOME.eye_m
    assert (camera.footprint_share_seen(objects, 0.95) >= 0.95).all()
    yaw, pitch = turn_of(camera)
    assert 0.0 < yaw <= gaze.max_yaw_rad + 1e-9 and abs(pitch) <= gaze.max_pitch_rad + 1e-9


def test_the_neck_range_limits_the_turn_and_a_fixed_camera_never_turns():
    neck = FollowingGaze(HOME, np.radians(10.0), np.radians(5.0))
    far = neck.aimed_at((0.3, 1.5, TABLE.top_z_m))  # 70° or more to the left
    yaw, pitch = turn_of(far)
    assert yaw == pytest.approx(np.radians(10.0)) and abs(pitch) <= np.radians(5.0) + 1e-9
    objects = [box("left", 0.55, 0.45)]
    assert FollowingGaze(HOME).camera_for(objects, 0.95, 0.95) is HOME


def test_aiming_at_the_home_target_gives_the_home_camera():
    gaze = FollowingGaze.of_head("armar3", HOME)
    camera = gaze.aimed_at(HOME.target_m)
    np.testing.assert_allclose(camera.target_m, HOME.target_m, atol=1e-9)


@pytest.mark.parametrize("robot", ["armar6", "armar3"])
def test_objects_no_single_aim_sees_are_covered_by_several_turned_views(robot):
    """Boxes far to the left and far to the right: the neck's aim at their centre cuts both
    off, and the covering views see each whole in one of them, every view within the
    neck's range; where one view sees all, the look stays one view."""
    gaze = FollowingGaze.of_head(robot, HOME)
    objects = [box("left", 0.55, 0.5), box("middle", 0.8, 0.0), box("right", 0.55, -0.5)]
    assert (gaze.turned_to(objects).footprint_share_seen(objects, 0.95) < 0.95).any()
    cameras = gaze.cameras_for(objects, 0.95, 0.95, 3)
    assert 2 <= len(cameras) <= 3
    assert (shares_seen(cameras, objects, 0.95) >= 0.95).all()
    for camera in cameras:
        yaw, pitch = turn_of(camera)
        assert abs(yaw) <= gaze.max_yaw_rad + 1e-9 and abs(pitch) <= gaze.max_pitch_rad + 1e-9
    assert gaze.cameras_for(objects, 0.95, 0.95, 1) == (gaze.turned_to(objects),)
    near = objects[:2]
    assert gaze.cameras_for(near, 0.95, 0.95, 3) == (gaze.camera_for(near, 0.95, 0.95),)


def test_an_object_beyond_the_neck_is_left_out_of_the_cover():
    gaze = FollowingGaze(HOME, np.radians(10.0), np.radians(10.0))
    objects = [box("far_left", 0.3, 0.7), box("left", 0.55, 0.3), box("right", 0.55, -0.3)]
    cameras = gaze.cameras_for(objects, 0.95, 0.95, 3)
    seen = shares_seen(cameras, objects, 0.95)
    assert seen[0] < 0.95 and (seen[1:] >= 0.95).all()
