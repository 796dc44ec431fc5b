"""Primitive types the camera contradicts get probability 0
(`perception.support.type_consistency`)."""

import numpy as np
import pytest

from perception.fitting import BoxModel, ProbabilisticObject, SphereModel, StateGaussian
from perception.pose import Pose
from perception.primitives import Box, Sphere
from perception.support import RESTING
from perception.support.type_consistency import (
    FreeSpaceTest,
    consistent_types,
    contradicted,
    interior_points_m,
)
from tests.perception.test_support_resting import TABLE, _rendered

TEST = FreeSpaceTest(RESTING.free_space_depth_m, RESTING.max_free_fraction)
BOX = (np.array([0.65, -0.05, 0.85]), np.array([0.75, 0.05, 0.94]))
BOX_MEAN = np.array([0.7, 0.0, 0.895, 0, 0, 0, 0.1, 0.1, 0.09])
# A half-metre sphere through the box's top face: the plane fits it almost as well.
SPHERE_MEAN = np.array([0.7, 0.0, 0.94 - 0.5, 0.5])


def _object(probabilities: dict[str, float]) -> ProbabilisticObject:
    gaussians = {"box": StateGaussian(BoxModel(), BOX_MEAN, 1e-6 * np.eye(9), np.eye(3), 50.0),
                 "sphere": StateGaussian(SphereModel(), SPHERE_MEAN, 1e-6 * np.eye(4),
                                         np.eye(3), 50.0)}
    return ProbabilisticObject(probabilities, gaussians)


def test_a_huge_sphere_on_a_box_face_is_contradicted_and_the_box_is_not() -> None:
    view = _rendered([BOX])
    fitted = _object({"box": 0.3, "sphere": 0.7})
    assert contradicted(*fitted.mean_primitive("sphere"), TABLE, view, TEST)
    assert not contradicted(*fitted.mean_primitive("box"), TABLE, view, TEST)
    checked = consistent_types(fitted, TABLE, view, TEST)
    assert checked.type_probabilities == {"box": 1.0, "sphere": 0.0}
    assert checked.most_probable_shape == "box"


def test_a_primitive_inside_the_table_is_contradicted() -> None:
    sunk = Pose(np.array([0.7, 0.0, 0.85]), np.array([1.0, 0.0, 0.0, 0.0]))  # half below
    assert contradicted(Box((0.1, 0.1, 0.09)), sunk, TABLE, _rendered([BOX]), TEST)


def test_all_types_contradicted_keeps_the_least_contradicted() -> None:
    view = _rendered([])  # nothing there: every type fills seen free space
    fitted = _object({"box": 0.3, "sphere": 0.7})
    checked = consistent_types(fitted, TABLE, view, TEST)
    assert checked.type_probabilities == {"box": 1.0, "sphere": 0.0}  # the sphere: also table


def test_nothing_contradicted_leaves_the_fit_as_it_was() -> None:
    fitted = _object({"box": 1.0, "sphere": 0.0})
    assert consistent_types(fitted, TABLE, _rendered([BOX]), TEST) is fitted


@pytest.mark.parametrize("radius", [0.02, 0.1, 0.4])
def test_interior_points_lie_inside(radius: float) -> None:
    pose = Pose(np.array([0.3, -0.2, 1.0]), np.array([0.9, 0.1, 0.3, 0.3]) / np.linalg.norm(
        [0.9, 0.1, 0.3, 0.3]))
    points = interior_points_m(Sphere(radius), pose)
    assert len(points) > 0
    assert np.all(np.linalg.norm(points - pose.position_m, axis=1) <= 0.45 * 2 * radius + 1e-12)
