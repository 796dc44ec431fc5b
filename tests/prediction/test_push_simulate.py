"""Push simulation: direction of motion, no-contact pushes, mirror symmetry, determinism."""

import numpy as np
import pytest

from perception.pose import Pose
from perception.primitives import Box
from perception.rotations import quat_from_yaw
from perception.scene import Scene, SceneObject, Table
from prediction.push import PushAction, PushSimulator, simulate_push
from prediction.push.trajectory import contact_distance_m

TABLE = Table((1.6, 1.6, 0.04), 0.85, (0.75, 0.0))


def box(name: str, size, x: float, y: float, yaw: float = 0.0, mass: float = 0.3) -> SceneObject:
    return SceneObject(name, Box(size), Pose([x, y, 0.85 + size[2] / 2], quat_from_yaw(yaw)), mass)


def two_boxes(sign: float = 1.0) -> Scene:
    return Scene(TABLE, (box("a", (0.10, 0.08, 0.10), 0.60, sign * 0.03, sign * 0.3),
                         box("b", (0.06, 0.12, 0.08), 0.74, sign * 0.07, sign * -0.2, 0.2)))


def test_push_along_x_moves_box_along_x() -> None:
    scene = Scene(TABLE, (box("a", (0.1, 0.1, 0.1), 0.6, 0.0),))
    outcome = simulate_push(scene, PushAction([1, 0, 0], [0.62, 0.0, 0.90]))
    dx, dy, dz = outcome.qpos_after[0, :3] - scene.objects[0].pose.position_m
    assert outcome.settled
    assert dx == pytest.approx(0.07, abs=0.01)  # front face at 0.55 pushed to 0.62
    assert abs(dy) < 0.005 and abs(dz) < 0.002


def test_push_ending_before_object_moves_nothing() -> None:
    scene = Scene(TABLE, (box("a", (0.1, 0.1, 0.1), 0.6, 0.0),))
    outcome = simulate_push(scene, PushAction([1, 0, 0], [0.53, 0.0, 0.90]))
    np.testing.assert_allclose(outcome.qpos_after[0, :3], scene.objects[0].pose.position_m,
                               atol=1e-3)


def test_hand_starts_ten_cm_before_the_first_object() -> None:
    scene = Scene(TABLE, (box("a", (0.1, 0.1, 0.1), 0.6, 0.0),))
    assert contact_distance_m(scene, PushAction([1, 0, 0], [0.62, 0, 0.9])) == \
        pytest.approx(0.07)
    assert contact_distance_m(scene, PushAction([1, 0, 0], [0.62, 0.2, 0.9])) is None
    assert contact_distance_m(scene, PushAction([1, 0, 0], [0.62, 0, 1.2])) is None  # above


def test_mirrored_push_gives_mirrored_result() -> None:
    action = PushAction([np.cos(0.2), np.sin(0.2), 0.0], [0.66, 0.04, 0.89])
    mirrored = PushAction([np.cos(0.2), -np.sin(0.2), 0.0], [0.66, -0.04, 0.89])
    after = simulate_push(two_boxes(), action).qpos_after
    after_mirrored = simulate_push(two_boxes(-1.0), mirrored).qpos_after
    moved = np.linalg.norm(after[:, :3] - two_boxes().positions_m(), axis=1)
    assert moved.max() > 0.02
    # Reflection y -> -y maps position (x, y, z) to (x, -y, z) and yaw to -yaw.
    np.testing.assert_allclose(after_mirrored[:, :3], after[:, :3] * [1, -1, 1], atol=0.004)
    yaw = 2 * np.arctan2(after[:, 6], after[:, 3])
    yaw_mirrored = 2 * np.arctan2(after_mirrored[:, 6], after_mirrored[:, 3])
    np.testing.assert_allclose(yaw_mirrored, -yaw, atol=0.05)


def test_simulation_is_deterministic() -> None:
    action = PushAction([1.0, 0.3, 0.0], [0.68, 0.06, 0.89])
    first = simulate_push(two_boxes(), action).qpos_after
    second = simulate_push(two_boxes(), action).qpos_after
    np.testing.assert_array_equal(first, second)
    simulator = PushSimulator(two_boxes())
    simulator.push(action)
    simulator.reset()
    np.testing.assert_array_equal(simulator.push(action).qpos_after, first)


def test_scene_height_does_not_matter() -> None:
    low = Scene(Table((1.6, 1.6, 0.04), 0.0, (0.75, 0.0)), tuple(
        o.with_pose(o.pose.with_position(o.pose.position_m - [0, 0, 0.85]))
        for o in two_boxes().objects))
    action = PushAction([1.0, 0.0, 0.0], [0.64, 0.03, 0.89])
    high_after = simulate_push(two_boxes(), action).qpos_after
    low_after = simulate_push(low, PushAction(action.direction, action.end_m - [0, 0, 0.85]))
    np.testing.assert_allclose(low_after.qpos_after + [0, 0, 0.85, 0, 0, 0, 0], high_after,
                               atol=1e-6)


def test_pushes_on_threads_give_the_scenes_of_pushes_one_after_another() -> None:
    from prediction.push.datagen import DATAGEN, sample_push, sample_scene

    rng = np.random.default_rng(3)
    scene = sample_scene(rng, DATAGEN, n_objects=3)
    pushes = [sample_push(rng, scene) for _ in range(5)]
    simulator = PushSimulator(scene)
    start = simulator.object_qpos()
    alone = simulator.pushes_from(start, pushes, threads=1)
    threaded = simulator.pushes_from(start, pushes, threads=2)
    for one, other in zip(alone, threaded, strict=True):
        for a, b in zip(one.objects, other.objects, strict=True):
            np.testing.assert_array_equal(a.pose.position_m, b.pose.position_m)
            np.testing.assert_array_equal(a.pose.quat_wxyz, b.pose.quat_wxyz)
    assert any(not np.allclose(s.objects[0].pose.position_m, scene.objects[0].pose.position_m)
               or not np.allclose(s.objects[1].pose.position_m, scene.objects[1].pose.position_m)
               for s in alone)  # some push moved something: the comparison means something
