"""The bag world: mesh counts, compiling, grasp and release, finite short simulation."""

import numpy as np
import pytest

from robot.bag import SOFT, STIFF, BagMesh, BagMeshConfig, BagScene, BagWorld, Sphere


def test_default_mesh_counts_and_groups() -> None:
    mesh = BagMesh()
    assert mesh.n_vertices == 24 * 9 + 1 + 2 * 3 * 4 == 241
    assert mesh.triangles.shape == (24 * 8 * 2 + 24 + 2 * 4 * 2 * 2, 3)
    assert mesh.triangles.max() == mesh.n_vertices - 1
    # Euler characteristic of a disc-like open pouch with two tabs: V − E + F = 1.
    assert mesh.n_vertices - len(mesh.edges) + len(mesh.triangles) == 1
    left, right = mesh.handle_top("left"), mesh.handle_top("right")
    assert len(set(left) | set(right)) == 6
    assert np.all(mesh.vertices_m[left, 1] > 0) and np.all(mesh.vertices_m[right, 1] < 0)
    assert np.allclose(mesh.vertices_m[left, 2], mesh.vertices_m[:, 2].max())


def test_mesh_config_rejects_bad_resolution() -> None:
    with pytest.raises(ValueError, match="around"):
        BagMeshConfig(around=10)
    with pytest.raises(ValueError, match="side"):
        BagMesh().handle_vertices("middle")


def test_grasp_release_and_held_vertices_follow_the_gripper() -> None:
    world = BagWorld(BagScene(SOFT, spheres=(Sphere((0.3, 0.0, 0.03), 0.03),)))
    assert world.model.nflexvert == 241
    assert world.held("left") and world.held("right")
    top = world.mesh.handle_top("left")
    start = world.cloth_m()[top].copy()
    grip = world.grip_m("left")
    for k in range(1, 31):  # 3 cm up in 0.3 s
        world.set_grip("left", grip + [0.0, 0.0, 0.001 * k])
        world.step()
    world.step(10)
    assert world.stable()
    # The held vertices rise with the gripper (less what the bag's weight stretches the tab).
    assert np.all((world.cloth_m()[top, 2] - start[:, 2] > 0.015)
                  & (world.cloth_m()[top, 2] - start[:, 2] < 0.035))
    world.release("right")
    assert not world.held("right")
    world.grasp("right")
    assert world.held("right")
    assert np.allclose(world.grip_m("right"), world.cloth_m()[world.mesh.handle_top("right")])


def test_stiff_bag_with_sphere_inside_stays_finite() -> None:
    world = BagWorld(BagScene(STIFF, spheres=(Sphere((0.0, 0.0, 0.04), 0.03),)))
    world.step(50)
    assert world.stable()
    sphere = world.spheres_m()[0]
    assert sphere[3] == 0.03 and np.linalg.norm(sphere[:2]) < 0.1  # still in the bag
