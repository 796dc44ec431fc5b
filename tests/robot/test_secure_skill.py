"""CalculateSecurePose: overhang polygon, hand poses under it, securing and retreating."""

import numpy as np
import pytest
from shapely.geometry import Point

from perception.scene import Scene
from planner.scenario.loading import SCENARIOS_DIR, load_scenario
from robot.fall_detection import wrist_force_along_gravity_n
from robot.hand_frames import palm_points_m
from robot.scene_world import build_robot_world, new_robot_data
from robot.settle import settle
from robot.skills.motion import hold
from robot.skills.retreat import RetreatStatus, execute_retreat
from robot.skills.secure import (
    SECURE,
    SecureStatus,
    execute_secure,
    face_up_rotations,
    hand_collides,
    hand_points_m,
    overhang_polygon,
    resting_supporters,
    secure_pose_candidates,
)
from tests.robot.scenes import TABLE, two_stack


def _coffee_scene() -> Scene:
    return load_scenario(SCENARIOS_DIR / "coffee-filters-top-down.yaml").scene


def test_overhang_is_the_part_of_the_footprint_beyond_the_supporter() -> None:
    scene = _coffee_scene()
    assert resting_supporters(scene, "container") == ["base_box"]
    overhang = overhang_polygon(scene, "container")
    np.testing.assert_allclose(overhang.bounds, [0.575, -0.17, 0.665, -0.01], atol=1e-9)
    assert overhang.area == pytest.approx(0.09 * 0.16)


def test_objects_carried_whole_have_no_overhang() -> None:
    scene = two_stack()
    assert overhang_polygon(scene, "top").is_empty  # 8 cm box on a 12 cm box
    assert overhang_polygon(scene, "bottom").is_empty  # on the table
    world = build_robot_world(scene, "armar3")
    outcome = execute_secure(world, new_robot_data(world), "armar3", "right", "top")
    assert not outcome.success and outcome.status is SecureStatus.NOT_NEEDED


@pytest.mark.parametrize("robot", ["armar6", "armar3"])
def test_face_up_hands_have_a_flat_top_that_is_their_highest_part(robot) -> None:
    shapes = face_up_rotations(robot, "right")
    assert shapes
    for _, _, rotation, top_face in shapes:
        points = hand_points_m(robot, "right", rotation)
        palm = palm_points_m(robot, "right", rotation)
        assert palm[:, 2].max() == pytest.approx(points[:, 2].max())
        assert top_face.shape[1] == 2 and len(top_face) >= 4
    faces = {face for face, *_ in shapes}
    if robot == "armar3":
        assert {"-x", "+x"} <= faces  # palm up and back of the hand up
    else:
        assert "-y" not in faces  # ARMAR-6's fingers stick up from its palm


def test_secure_poses_lie_under_the_overhang_clear_of_the_scene() -> None:
    scene = _coffee_scene()
    container = scene.object("container")
    overhang = overhang_polygon(scene, "container")
    candidates = secure_pose_candidates("armar3", "right", scene, "container")
    assert candidates
    distances = [c.distance_to_com_m for c in candidates]
    assert distances == sorted(distances)
    for candidate in candidates:
        points = hand_points_m("armar3", "right", candidate.rotation) + candidate.tcp_m
        assert points[:, 2].max() == pytest.approx(container.bottom_z_m - SECURE.gap_m)
        assert overhang.contains(Point(candidate.landing_point_m[:2]))
        assert not hand_collides(scene, points)
        assert not hand_collides(scene, points - SECURE.approach_m * candidate.approach)
        assert abs(candidate.approach[2]) < 1e-12


def test_armar3_secures_the_container_holds_still_and_retreats() -> None:
    world = build_robot_world(_coffee_scene(), "armar3")
    data = new_robot_data(world)
    settle(world, data)
    before = world.object_poses(data)
    outcome = execute_secure(world, data, "armar3", "right", "container")
    assert outcome.success and outcome.status is SecureStatus.SECURED, outcome.reason
    assert np.linalg.norm(data.site("tcp_right").xpos - outcome.pose.tcp_m) < 0.01
    force = []
    hold(world, data, 1.0, on_step=lambda d: force.append(
        wrist_force_along_gravity_n(world.model, d, "right")))
    assert np.ptp(force[50:]) < 0.05  # the hand holds still, nothing rests on it
    model = world.model
    robot_bodies = {model.body(n).id for n in ("Hand R Base", "finger_right_a", "finger_right_b")}
    objects = {model.body(n).id for n in ("base_box", "container", "coffee_filters")}
    for contact in data.contact[:data.ncon]:
        bodies = {model.geom_bodyid[contact.geom1], model.geom_bodyid[contact.geom2]}
        assert not (bodies & robot_bodies and bodies & objects)
    retreat = execute_retreat(world, data, "armar3", ("right",), {"right": -outcome.pose.approach})
    assert retreat.success and retreat.status is RetreatStatus.RETREATED, retreat.reason
    assert retreat.max_joint_error_rad < 0.01
    after = world.object_poses(data)
    for name, pose in before.items():  # the securing hand touched nothing
        np.testing.assert_allclose(after[name].position_m, pose.position_m, atol=2e-3)


def test_table_is_a_collision_for_the_hand() -> None:
    scene = Scene(TABLE, ())
    assert hand_collides(scene, np.array([[0.5, 0.0, TABLE.top_z_m + 0.005]]))
    assert not hand_collides(scene, np.array([[0.5, 0.0, TABLE.top_z_m + 0.05]]))
