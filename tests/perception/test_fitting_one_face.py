"""Box hypotheses from one visible face (`perception.fitting.box_one_face`)."""

from dataclasses import replace

import numpy as np
import pytest

from perception.fitting import fit_primitive
from perception.fitting.parameters import DEFAULT_FIT_PARAMETERS
from perception.fitting.synthetic import visible_surface_points
from perception.pose import Pose
from perception.primitives import Box
from perception.rotations import quat_from_yaw

CAMERA = np.array([0.1, 0.0, 1.55])


def _top_face(yaw: float, rng: np.random.Generator) -> np.ndarray:
    """Points on the top face only of a flat 18 x 10 cm package, as when its sides are hidden
    by its neighbours."""
    pose = Pose(np.array([0.75, 0.05, 0.87]), quat_from_yaw(yaw))
    points, _ = visible_surface_points(Box((0.18, 0.10, 0.04)), pose, CAMERA, 4000, rng, 0.001)
    return points[points[:, 2] > 0.889]


@pytest.mark.parametrize("seed", range(4))
def test_a_box_seen_from_one_face_is_a_thin_box_on_that_face(seed: int) -> None:
    rng = np.random.default_rng(seed)
    yaw = float(rng.uniform(-1.5, 1.5))
    points = _top_face(yaw, rng)
    result = fit_primitive(points, rng=rng, viewpoint_m=CAMERA)
    assert "box" in result.object.gaussians
    box, pose = result.object.mean_primitive("box")
    sizes = sorted(box.size_m)
    assert sizes[0] == pytest.approx(2 * DEFAULT_FIT_PARAMETERS.inlier_threshold_m, abs=1e-3)
    assert sizes[1] == pytest.approx(0.10, abs=0.01) and sizes[2] == pytest.approx(0.18, abs=0.01)
    top = pose.position_m[2] + box.half_height_m(pose.rotation)
    assert top == pytest.approx(0.89, abs=0.003)  # the face is the box's top, the rest below
    assert pose.position_m[:2] == pytest.approx([0.75, 0.05], abs=0.01)
    off = fit_primitive(points, rng=np.random.default_rng(seed), viewpoint_m=CAMERA,
                        parameters=replace(DEFAULT_FIT_PARAMETERS, one_face_boxes=False))
    assert "box" not in off.object.gaussians  # the two-face construction has nothing


def test_two_visible_faces_are_fitted_as_before() -> None:
    pose = Pose(np.array([0.75, 0.05, 0.90]), quat_from_yaw(0.4))
    points, _ = visible_surface_points(Box((0.12, 0.10, 0.10)), pose, CAMERA, 600,
                                       np.random.default_rng(7), 0.001)
    on = fit_primitive(points, rng=np.random.default_rng(1), viewpoint_m=CAMERA)
    off = fit_primitive(points, rng=np.random.default_rng(1), viewpoint_m=CAMERA,
                        parameters=replace(DEFAULT_FIT_PARAMETERS, one_face_boxes=False))
    assert on.object.type_probabilities == off.object.type_probabilities
    assert np.array_equal(on.object.gaussians["box"].mean, off.object.gaussians["box"].mean)
