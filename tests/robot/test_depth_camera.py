"""Simulated depth camera and the structured-light noise model."""

import numpy as np
import pytest

from perception.depth_noise import (
    KINECT,
    CameraIntrinsics,
    apply_depth_noise,
    noise_model,
)
from perception.errors import InputError
from perception.pose import Pose
from perception.primitives import Box
from perception.rotations import quat_from_yaw
from perception.scene import TABLE, Scene, SceneObject, Table
from robot.depth_camera import FreeCamera, NamedCamera, head_camera, render_depth
from robot.world import OVERVIEW_CAMERA, build_world

BOX_SIZE_M = (0.16, 0.10, 0.12)
TOP_Z_M = 0.85


def box_scene() -> Scene:
    table = Table(size_m=(1.2, 1.6, 0.04), top_z_m=TOP_Z_M, center_xy_m=(0.75, 0.0))
    pose = Pose(np.array([0.7, 0.05, TOP_Z_M + BOX_SIZE_M[2] / 2]), quat_from_yaw(0.4))
    return Scene(table, (SceneObject("box", Box(size_m=BOX_SIZE_M), pose, mass_kg=0.3),))


def distance_to_box_m(points_m: np.ndarray, pose: Pose, size_m: tuple) -> np.ndarray:
    """Distance (N,) of world points (N, 3) to the surface of a box."""
    local = (points_m - pose.position_m) @ pose.rotation
    excess = np.abs(local) - np.asarray(size_m) / 2
    outside = np.linalg.norm(np.maximum(excess, 0.0), axis=1)
    return np.abs(outside + np.minimum(excess.max(axis=1), 0.0))


@pytest.fixture(scope="module")
def world_and_data():
    world = build_world(box_scene())
    return world, world.new_data()


@pytest.mark.parametrize("view", ["head", "overview"])
def test_clean_points_lie_on_the_box(world_and_data, view: str) -> None:
    world, data = world_and_data
    camera = head_camera(world) if view == "head" else NamedCamera(OVERVIEW_CAMERA)
    image = render_depth(world, data, camera, 320, 240)
    assert image.depth_m.shape == image.labels.shape == (240, 320)
    cloud = image.point_cloud()
    box = world.scene.object("box")
    points = cloud.of("box")
    assert len(points) > 500
    assert distance_to_box_m(points, box.pose, BOX_SIZE_M).max() < 0.003
    table = cloud.of(TABLE)
    on_top = np.all(np.abs(table[:, :2] - [0.75, 0.0]) < [0.59, 0.79], axis=1)
    on_top &= table[:, 2] > TOP_Z_M - 0.01
    assert on_top.sum() > 1000
    assert np.abs(table[on_top, 2] - TOP_Z_M).max() < 0.003
    assert np.allclose(cloud.viewpoint_m, image.position_m)
    assert len(image.point_cloud(keep_table=False).of(TABLE)) == 0


def test_free_camera_at_a_named_cameras_pose_sees_the_same(world_and_data) -> None:
    world, data = world_and_data
    cam = world.model.camera(OVERVIEW_CAMERA).id
    eye = data.cam_xpos[cam]
    target = eye - data.cam_xmat[cam].reshape(3, 3)[:, 2]
    free = render_depth(world, data, FreeCamera(tuple(eye), tuple(target), 45.0), 160, 120)
    named = render_depth(world, data, NamedCamera(OVERVIEW_CAMERA), 160, 120)
    both = np.isfinite(free.depth_m) & np.isfinite(named.depth_m)
    assert both.mean() > 0.5  # the rest is sky
    assert np.array_equal(np.isfinite(free.depth_m), np.isfinite(named.depth_m))
    assert np.abs(free.depth_m[both] - named.depth_m[both]).max() < 1e-3
    assert np.mean(free.labels == named.labels) > 0.999


def test_unknown_camera_lists_the_available_ones(world_and_data) -> None:
    world, data = world_and_data
    with pytest.raises(InputError, match="overview"):
        render_depth(world, data, NamedCamera("head"))


def test_same_seed_same_noisy_cloud(world_and_data) -> None:
    world, data = world_and_data
    clouds = [
        render_depth(world, data, head_camera(world), 160, 120, KINECT,
                     np.random.default_rng(seed)).point_cloud()
        for seed in (3, 3, 4)
    ]
    assert np.array_equal(clouds[0].points_m, clouds[1].points_m)
    assert np.array_equal(clouds[0].labels, clouds[1].labels)
    assert not np.array_equal(clouds[0].points_m, clouds[2].points_m)


def test_noisy_box_points_stay_near_the_box(world_and_data) -> None:
    world, data = world_and_data
    image = render_depth(world, data, head_camera(world), 320, 240, KINECT,
                         np.random.default_rng(0))
    distance = distance_to_box_m(image.point_cloud().of("box"),
                                 world.scene.object("box").pose, BOX_SIZE_M)
    assert np.median(distance) < 0.005


def plane_depth(intrinsics: CameraIntrinsics, depth_m: float) -> np.ndarray:
    return np.full((intrinsics.height_px, intrinsics.width_px), depth_m)


@pytest.mark.parametrize("near_m, far_m", [(0.6, 1.2), (1.2, 2.0), (2.0, 3.5)])
def test_noise_std_grows_with_depth(near_m: float, far_m: float) -> None:
    intrinsics = CameraIntrinsics()  # 640 x 480, 45 degrees: Kinect's 580 px focal length
    errors = {}
    for depth_m in (near_m, far_m):
        noisy = apply_depth_noise(plane_depth(intrinsics, depth_m), intrinsics,
                                  np.random.default_rng(1)).depth_m[5:-5, 5:-5]
        errors[depth_m] = np.nanstd(noisy - depth_m)
    assert errors[far_m] > errors[near_m]
    # no more than the model's σ_z plus the quantization step's uniform error
    step_m = far_m**2 / (KINECT.baseline_m * intrinsics.focal_px * 8)
    assert errors[far_m] < 1.5 * np.hypot(KINECT.axial_std_m(far_m), step_m / np.sqrt(12))


def test_none_returns_the_clean_image_and_kinect_drops_grazing_pixels() -> None:
    intrinsics = CameraIntrinsics(120, 90)
    depth = plane_depth(intrinsics, 1.0)
    assert noise_model("none") is None
    assert np.array_equal(apply_depth_noise(depth, intrinsics, np.random.default_rng(0),
                                            None).depth_m, depth)
    # a plane seen at ~85 degrees: depth grows steeply with the row
    rows = np.arange(intrinsics.height_px)[:, None] * np.ones((1, intrinsics.width_px))
    grazing = 1.0 + 0.5 * rows / intrinsics.focal_px * np.tan(np.deg2rad(85.0))
    noisy = apply_depth_noise(grazing, intrinsics, np.random.default_rng(0), KINECT).depth_m
    assert np.isnan(noisy).mean() > np.isnan(
        apply_depth_noise(depth, intrinsics, np.random.default_rng(0), KINECT).depth_m).mean()
    with pytest.raises(InputError, match="kinect"):
        noise_model("xtion")


def _random_boxes(table: Table, rng: np.random.Generator, n: int = 40) -> list[SceneObject]:
    """`n` 8 x 6 x 6 cm boxes on `table`'s plane at random places and yaws, many off it."""
    return [SceneObject(f"box_{k}", Box((0.08, 0.06, 0.06)),
                        Pose([rng.uniform(0.1, 1.4), rng.uniform(-0.7, 0.7), table.top_z_m + 0.03],
                             quat_from_yaw(rng.uniform(-np.pi, np.pi))), 0.2)
            for k in range(n)]


def test_seeing_objects_whole_in_one_batch_is_seeing_each() -> None:
    """`sees_each_whole` gives each object's `sees_whole`; the head camera sees a box on
    the table's middle whole, and none nearer the robot than its view's near edge."""
    from robot.depth_camera import head_camera_over

    table = Table((1.2, 1.6, 0.04), 0.85, (0.75, 0.0))
    camera = head_camera_over(table)
    boxes = _random_boxes(table, np.random.default_rng(0))
    batch = camera.sees_each_whole(boxes, 0.95)
    assert batch.tolist() == [camera.sees_whole(box, 0.95) for box in boxes]
    assert 0 < batch.sum() < len(boxes)
    middle, near = (SceneObject(name, Box((0.08, 0.06, 0.06)),
                                Pose([x, 0.0, table.top_z_m + 0.03], quat_from_yaw(0.0)), 0.2)
                    for name, x in (("middle", 0.7), ("near", 0.3)))
    assert camera.sees_whole(middle, 0.95) and not camera.sees_whole(near, 0.95)


def test_the_footprint_share_seen_falls_as_a_box_leaves_the_view() -> None:
    """A box seen whole has all of its footprint in view at its bottom and its top; moved
    toward the robot, past the view's near edge, the share seen falls to 0, never rising
    on the way; it is 1 while only a corner has left the image (the lattice between the
    corners is all in), and the bottom leaves first."""
    from robot.depth_camera import head_camera_over

    table = Table((1.2, 1.6, 0.04), 0.85, (0.75, 0.0))
    camera = head_camera_over(table)
    boxes = _random_boxes(table, np.random.default_rng(1))
    share = camera.footprint_share_seen(boxes, 0.95)
    assert share.shape == (40,) and np.all((share >= 0) & (share <= 1))
    whole = camera.sees_each_whole(boxes, 0.95)
    assert np.all(share[whole] == 1.0)  # the image's footprint on a plane is convex

    def red_box(x_m: float, z_m: float = table.top_z_m + 0.0555) -> SceneObject:
        return SceneObject("red_box", Box((0.158, 0.113, 0.111)),  # turned 45°
                           Pose([x_m, 0.0, z_m], quat_from_yaw(np.pi / 4)), 0.5)

    xs = np.linspace(0.6, 0.2, 21)
    shares = camera.footprint_share_seen([red_box(x) for x in xs], 0.95)
    assert shares[0] == 1.0 and shares[-1] == 0.0
    assert np.all(np.diff(shares) <= 1e-12)
    assert not camera.sees_whole(red_box(0.46), 0.95)
    assert camera.footprint_share_seen([red_box(0.46)], 0.95)[0] == 1.0
    # lifted by its height, the box's bottom is where its top was: the share can only grow
    lifted = camera.footprint_share_seen([red_box(x, table.top_z_m + 0.1665) for x in xs], 0.95)
    assert np.all(lifted >= shares) and np.any(lifted > shares)
