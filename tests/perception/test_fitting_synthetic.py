"""Synthetic single-view clouds and the rotation helpers behind box averaging."""

import numpy as np
import pytest

from perception.errors import InputError
from perception.fitting import BoxModel, CylinderModel, SphereModel, visible_surface_points
from perception.fitting.base import HypothesisSet
from perception.fitting.box_axes import (
    BOX_SYMMETRY_PERMUTATIONS,
    align_box_axes,
    canonical_box_frame,
)
from perception.pose import Pose
from perception.primitives import Box, Cylinder, Sphere
from perception.rotations import exp_so3, quat_from_yaw

CAMERA_M = np.array([-0.5, 0.3, 0.7])
SHAPES = [
    (Box((0.2, 0.1, 0.08)), BoxModel()),
    (Cylinder(0.05, 0.12), CylinderModel()),
    (Sphere(0.04), SphereModel()),
]


def _as_hypothesis(primitive, pose) -> HypothesisSet:
    if isinstance(primitive, Box):
        sizes = np.array([primitive.size_m])
    elif isinstance(primitive, Cylinder):
        sizes = np.array([[primitive.radius_m, primitive.height_m]])
    else:
        sizes = np.array([[primitive.radius_m]])
    return HypothesisSet(
        shape=primitive.shape,
        sample_indices=np.zeros((1, 1), dtype=int),
        centres_m=pose.position_m[None],
        rotations=pose.rotation[None],
        sizes_m=sizes,
        valid=np.array([True]),
    )


@pytest.mark.parametrize(("primitive", "model"), SHAPES, ids=["box", "cylinder", "sphere"])
def test_points_lie_on_the_surface_and_face_the_camera(primitive, model):
    pose = Pose([0.1, 0.0, 0.1], quat_from_yaw(0.4))
    points, normals = visible_surface_points(
        primitive, pose, CAMERA_M, 500, np.random.default_rng(0)
    )
    assert points.shape == normals.shape == (500, 3)
    distances = model.distances_m(_as_hypothesis(primitive, pose), points)
    assert np.max(distances) < 1e-9
    assert np.all(np.einsum("ni,ni->n", normals, CAMERA_M - points) > 0.0)


def test_noise_moves_points_along_view_rays():
    primitive, pose = Sphere(0.05), Pose([0.0, 0.0, 0.1], [1.0, 0.0, 0.0, 0.0])
    clean, _ = visible_surface_points(primitive, pose, CAMERA_M, 400, np.random.default_rng(1))
    noisy, _ = visible_surface_points(
        primitive, pose, CAMERA_M, 400, np.random.default_rng(1), noise_std_m=0.003
    )
    offsets = noisy - clean
    rays = clean - CAMERA_M
    rays /= np.linalg.norm(rays, axis=1, keepdims=True)
    np.testing.assert_allclose(
        np.abs(np.einsum("ni,ni->n", offsets, rays)), np.linalg.norm(offsets, axis=1), atol=1e-12
    )
    assert np.std(np.einsum("ni,ni->n", offsets, rays)) == pytest.approx(0.003, rel=0.2)


def test_bad_requests_are_input_errors():
    with pytest.raises(InputError):
        visible_surface_points(
            Sphere(0.05), Pose(np.zeros(3), [1, 0, 0, 0]), CAMERA_M, 0, np.random.default_rng(0)
        )


def test_box_symmetries_are_24_proper_rotations():
    assert len(BOX_SYMMETRY_PERMUTATIONS) == 24


def test_aligning_box_axes_keeps_the_box_and_reaches_the_reference():
    rng = np.random.default_rng(2)
    reference = exp_so3(np.array([0.1, -0.2, 0.5]))
    extents = np.array([[0.3, 0.2, 0.1]])
    for _ in range(20):
        # The reference box with its axes relabelled arbitrarily, slightly perturbed.
        perm = rng.permutation(3)
        signs = rng.choice([-1.0, 1.0], size=3)
        if np.linalg.det(reference[:, perm] * signs) < 0:
            signs[2] *= -1.0
        relabelled = reference[:, perm] * signs @ exp_so3(rng.normal(scale=0.05, size=3))
        aligned, aligned_extents = align_box_axes(relabelled[None], extents[:, perm], reference)
        assert np.linalg.det(aligned[0]) == pytest.approx(1.0)
        assert np.all(np.einsum("ik,ik->k", aligned[0], reference) > 0.9)
        np.testing.assert_allclose(aligned_extents[0], extents[0])


def test_canonical_box_frame_points_z_up_and_x_along_the_longer_side():
    rotation = exp_so3(np.array([0.0, 0.0, 2.5])) @ exp_so3(np.array([np.pi / 2, 0.0, 0.0]))
    frame, extents = canonical_box_frame(rotation, np.array([0.1, 0.3, 0.2]))
    assert frame[2, 2] > 0.99
    assert frame[0, 0] >= 0.0
    np.testing.assert_allclose(extents, [0.2, 0.1, 0.3])
    np.testing.assert_allclose(frame.T @ frame, np.eye(3), atol=1e-12)
