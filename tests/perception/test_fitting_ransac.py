"""Probabilistic RANSAC fitting on synthetic single-view clouds of known shapes."""

import numpy as np
import pytest

from perception.errors import InputError
from perception.fitting import (
    BoxModel,
    FitParameters,
    FittingWarning,
    SphereModel,
    fit_primitive,
    prepare_cloud,
    visible_surface_points,
)
from perception.pose import Pose
from perception.primitives import Box, Cylinder, Sphere
from perception.rotations import exp_so3, quat_from_yaw, quat_wxyz_from_rotation

CAMERA_M = np.array([-0.6, 0.25, 0.6])
BOX = (Box((0.20, 0.12, 0.10)), Pose([0.1, 0.0, 0.05], quat_from_yaw(0.3)))
CYLINDER = (Cylinder(0.04, 0.15), Pose([0.0, 0.1, 0.075], [1.0, 0.0, 0.0, 0.0]))
SPHERE = (Sphere(0.05), Pose([0.0, -0.1, 0.05], [1.0, 0.0, 0.0, 0.0]))
CASES = {"box": BOX, "cylinder": CYLINDER, "sphere": SPHERE}


def _cloud(case, seed=0, camera=CAMERA_M, n=1200, noise=0.002):
    primitive, pose = case
    return visible_surface_points(primitive, pose, camera, n, np.random.default_rng(seed), noise)


@pytest.fixture(scope="module")
def fits():
    """Each shape fitted once with estimated normals and once with true normals."""
    results = {}
    for name, case in CASES.items():
        points, normals = _cloud(case)
        results[name, "estimated"] = fit_primitive(points, rng=np.random.default_rng(1))
        results[name, "given"] = fit_primitive(points, normals, rng=np.random.default_rng(1))
    return results


@pytest.mark.parametrize("normals", ["estimated", "given"])
@pytest.mark.parametrize("shape", ["box", "cylinder", "sphere"])
def test_most_probable_type_is_the_true_one(fits, shape, normals):
    obj = fits[shape, normals].object
    assert obj.most_probable_shape == shape, dict(obj.type_probabilities)
    assert sum(obj.type_probabilities.values()) == pytest.approx(1.0)


@pytest.mark.parametrize("normals", ["estimated", "given"])
@pytest.mark.parametrize("shape", ["box", "cylinder", "sphere"])
def test_mean_shape_matches_the_truth(fits, shape, normals):
    true_primitive, true_pose = CASES[shape]
    primitive, pose = fits[shape, normals].object.mean_primitive(shape)
    assert np.linalg.norm(pose.position_m - true_pose.position_m) < 0.01
    if shape == "box":
        # All three extents are visible (three faces); compare as sets of axis lines.
        rotation = pose.rotation
        for k, size in enumerate(true_primitive.size_m):
            axis = true_pose.rotation[:, k]
            match = int(np.argmax(np.abs(rotation.T @ axis)))
            assert abs(rotation[:, match] @ axis) > np.cos(np.radians(3.0))
            assert abs(primitive.size_m[match] - size) < 0.015
    elif shape == "cylinder":
        # From one view a wider cylinder set further back fits almost as well: the radius
        # is the least certain parameter with estimated normals.
        tolerance_m = 0.0075 if normals == "estimated" else 0.005
        assert abs(primitive.radius_m - true_primitive.radius_m) < tolerance_m
        assert abs(primitive.height_m - true_primitive.height_m) < 0.015
        assert abs(pose.rotation[:, 2] @ true_pose.rotation[:, 2]) > np.cos(np.radians(3.0))
    else:
        assert abs(primitive.radius_m - true_primitive.radius_m) < 0.005


def test_every_hypothesis_is_kept_with_its_error(fits):
    result = fits["box", "estimated"]
    parameters = FitParameters()
    assert len(result.winners) == parameters.iterations
    for hypotheses in result.hypotheses:
        assert len(hypotheses.errors) == parameters.iterations
        finite = np.isfinite(hypotheses.errors)
        np.testing.assert_array_equal(finite, hypotheses.valid)
        assert np.all((hypotheses.errors[finite] >= 0.0) & (hypotheses.errors[finite] <= 1.0))
        if hypotheses.valid.any():
            assert hypotheses.weights.sum() == pytest.approx(1.0)
            assert np.all(hypotheses.weights[~hypotheses.valid] == 0.0)


def test_type_probabilities_count_iteration_winners(fits):
    result = fits["cylinder", "estimated"]
    errors = np.stack([h.errors for h in result.hypotheses])
    winners = np.argmin(errors, axis=0)
    for k, hypotheses in enumerate(result.hypotheses):
        expected = np.mean(winners == k)
        assert result.object.type_probabilities[hypotheses.shape] == pytest.approx(expected)


@pytest.mark.parametrize("shape", ["box", "cylinder"])
def test_mean_is_a_valid_shape_and_covariance_is_psd(fits, shape):
    gaussian = fits[shape, "estimated"].object.gaussians[shape]
    rotation = gaussian.mean_rotation
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-9)
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    # Orientation states are tangent vectors at the mean rotation: their mean is ~0.
    tangent = slice(3, 6) if shape == "box" else slice(3, 5)
    assert np.all(np.abs(gaussian.mean[tangent]) < 1e-3)
    sizes = gaussian.mean[6:] if shape == "box" else gaussian.mean[5:]
    assert np.all(sizes > 0.0)
    assert np.all(np.linalg.eigvalsh(gaussian.covariance) > -1e-12)
    assert gaussian.effective_sample_size > 2.0


def test_hidden_extent_is_more_uncertain_than_visible_ones():
    """Seen low from the front, the depth of a box shows only on the grazing top face."""
    box = (Box((0.20, 0.15, 0.10)), Pose([0.0, 0.0, 0.05], [1.0, 0.0, 0.0, 0.0]))
    points, _ = _cloud(box, seed=3, camera=np.array([-0.8, 0.0, 0.25]), n=1500)
    result = fit_primitive(points, rng=np.random.default_rng(0))
    gaussian = result.object.gaussians["box"]
    assert abs(gaussian.mean_rotation[:, 0] @ [1.0, 0.0, 0.0]) > 0.99  # local x = depth
    std = gaussian.standard_deviations
    assert std["e_x"] > std["e_y"]
    assert std["e_x"] > std["e_z"]


def _transform(points, rotation, translation):
    return points @ rotation.T + translation


@pytest.mark.parametrize("shape", ["box", "cylinder", "sphere"])
def test_fit_is_equivariant_under_rigid_transforms(shape):
    points, _ = _cloud(CASES[shape], seed=5, n=800)
    rotation = exp_so3(np.array([0.0, 0.0, 0.7]))
    if shape != "box":  # canonical box labels follow world up; keep z up for boxes
        rotation = rotation @ exp_so3(np.array([0.3, -0.2, 0.0]))
    translation = np.array([0.4, -0.3, 0.2])
    base = fit_primitive(points, rng=np.random.default_rng(2)).object
    moved = fit_primitive(
        _transform(points, rotation, translation), rng=np.random.default_rng(2)
    ).object
    for name, p in base.type_probabilities.items():
        assert moved.type_probabilities[name] == pytest.approx(p, abs=0.02)
    primitive, pose = base.mean_primitive(shape)
    moved_primitive, moved_pose = moved.mean_primitive(shape)
    np.testing.assert_allclose(
        moved_pose.position_m, rotation @ pose.position_m + translation, atol=1e-4
    )
    if shape == "box":
        np.testing.assert_allclose(
            np.sort(moved_primitive.size_m), np.sort(primitive.size_m), atol=1e-4
        )
        alignment = np.abs((rotation @ pose.rotation).T @ moved_pose.rotation)
        np.testing.assert_allclose(np.sort(alignment.max(axis=0)), 1.0, atol=1e-4)
    elif shape == "cylinder":
        assert moved_primitive.radius_m == pytest.approx(primitive.radius_m, abs=1e-4)
        assert moved_primitive.height_m == pytest.approx(primitive.height_m, abs=1e-4)
        axis = rotation @ pose.rotation[:, 2]
        assert abs(axis @ moved_pose.rotation[:, 2]) == pytest.approx(1.0, abs=1e-6)
    else:
        assert moved_primitive.radius_m == pytest.approx(primitive.radius_m, abs=1e-4)


def test_same_seed_same_result_other_seed_other_samples():
    points, _ = _cloud(BOX, seed=7, n=600)
    first = fit_primitive(points, rng=np.random.default_rng(11))
    again = fit_primitive(points, rng=np.random.default_rng(11))
    other = fit_primitive(points, rng=np.random.default_rng(12))
    np.testing.assert_array_equal(first.winners, again.winners)
    for a, b in zip(first.hypotheses, again.hypotheses, strict=True):
        np.testing.assert_array_equal(a.errors, b.errors)
    gaussian = first.object.gaussians["box"]
    np.testing.assert_array_equal(gaussian.mean, again.object.gaussians["box"].mean)
    assert not np.array_equal(gaussian.mean, other.object.gaussians["box"].mean)
    samples = first.object.sample(np.random.default_rng(3), 5)
    repeat = first.object.sample(np.random.default_rng(3), 5)
    for (p, pose), (q, pose_q) in zip(samples, repeat, strict=True):
        assert p == q
        np.testing.assert_array_equal(pose.position_m, pose_q.position_m)


def test_sample_draws_types_by_probability_and_valid_shapes(fits):
    obj = fits["cylinder", "estimated"].object
    samples = obj.sample(np.random.default_rng(0), 400)
    assert len(samples) == 400
    fraction = np.mean([p.shape == "cylinder" for p, _ in samples])
    assert fraction == pytest.approx(obj.type_probabilities["cylinder"], abs=0.08)
    for primitive, pose in samples:
        assert primitive.volume_m3 > 0.0
        np.testing.assert_allclose(np.linalg.norm(pose.quat_wxyz), 1.0)
    assert obj.sample(np.random.default_rng(0), 0) == []


# --- robustness ------------------------------------------------------------------------


@pytest.mark.parametrize(
    "points",
    [np.zeros((0, 3)), np.zeros((50, 2)), np.full((100, 3), np.nan), np.zeros(30)],
    ids=["empty", "two-columns", "all-nan", "flat-array"],
)
@pytest.mark.filterwarnings("ignore::perception.fitting.ransac.FittingWarning")
def test_malformed_or_empty_input_is_an_input_error(points):
    with pytest.raises(InputError):
        fit_primitive(points, rng=np.random.default_rng(0))


def test_too_few_points_is_an_input_error():
    points, _ = _cloud(SPHERE, n=10)
    with pytest.raises(InputError, match="at least"):
        fit_primitive(points, rng=np.random.default_rng(0))


def test_wrong_normals_shape_is_an_input_error():
    points, normals = _cloud(SPHERE, n=100)
    with pytest.raises(InputError, match="normals"):
        fit_primitive(points, normals[:50], rng=np.random.default_rng(0))


def test_nan_points_are_dropped_with_a_warning():
    points, _ = _cloud(SPHERE, n=600)
    points[::10] = np.nan
    with pytest.warns(FittingWarning, match="dropped 60"):
        result = fit_primitive(points, rng=np.random.default_rng(0))
    assert result.object.most_probable_shape == "sphere"
    assert np.all(np.isfinite(result.cloud.points_m))


@pytest.mark.parametrize("kind", ["colinear", "identical", "planar"])
def test_degenerate_segments_never_crash(kind):
    rng = np.random.default_rng(0)
    if kind == "colinear":
        points = np.outer(rng.random(200), [0.1, 0.2, 0.05])
    elif kind == "identical":
        points = np.tile([0.3, 0.1, 0.9], (200, 1))
    else:
        points = np.column_stack([rng.random((200, 2)) * 0.1, np.zeros(200)])
    try:
        result = fit_primitive(points, rng=rng)
    except InputError as error:
        assert "degenerate" in str(error) or "points" in str(error)
        return
    for gaussian in result.object.gaussians.values():
        assert np.all(np.isfinite(gaussian.mean))
        assert np.all(np.isfinite(gaussian.covariance))


def test_degenerate_minimal_samples_are_skipped():
    points = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [0, 2, 0.0]]) * 0.05
    normals = np.tile([0.0, 0.0, 1.0], (5, 1))
    parameters = FitParameters(min_points=5, max_points=5)
    cloud = prepare_cloud(points, normals, np.random.default_rng(0), parameters)
    colinear = np.array([[0, 1, 2, 3, 4]])  # p1, p2, p3 on a line
    box = BoxModel().propose(cloud, colinear, np.array([True]), parameters)
    assert not box.valid[0]
    coplanar = np.array([[0, 1, 3, 4]])
    sphere = SphereModel().propose(cloud, coplanar, np.array([True]), parameters)
    assert not sphere.valid[0]


def test_parameters_are_validated():
    with pytest.raises(InputError, match="beta"):
        FitParameters(beta=0.0)
    with pytest.raises(InputError, match="iterations"):
        FitParameters(iterations=0)


def test_quaternion_round_trip():
    rotation = exp_so3(np.array([0.3, -1.2, 2.0]))
    quat = quat_wxyz_from_rotation(rotation)
    np.testing.assert_allclose(Pose(np.zeros(3), quat).rotation, rotation, atol=1e-12)


@pytest.mark.parametrize("shape", ["box", "cylinder", "sphere"])
def test_max_inlier_object_is_classic_ransacs_single_best_hypothesis(fits, shape):
    result = fits[shape, "estimated"]
    classic = result.max_inlier_object()
    (chosen,) = classic.type_probabilities
    assert classic.type_probabilities[chosen] == 1.0 and set(classic.gaussians) == {chosen}
    most = max(int(np.max(np.where(h.valid, h.inlier_counts, -1))) for h in result.hypotheses)
    hypotheses = result.hypotheses_of(chosen)
    rows = np.flatnonzero(hypotheses.valid & (hypotheses.inlier_counts == most))
    assert any(np.allclose(classic.gaussians[chosen].mean, hypotheses.states[row])
               for row in rows)
    np.testing.assert_array_equal(classic.gaussians[chosen].covariance,
                                  result.object.gaussians[chosen].covariance)
    true_primitive, true_pose = CASES[shape]
    _, pose = classic.mean_primitive()
    assert np.linalg.norm(pose.position_m - true_pose.position_m) < 0.02  # one hypothesis
