"""Camera perception (depth image → oracle segmentation → fitting) and `support --perceive`."""

import json

import numpy as np
import pytest

from perception.errors import InputError
from perception.fitting import ProbabilisticObject
from planner.cli import main
from planner.execution.perception_pipeline import PerceptionWarning, fit_objects, perceive
from planner.scenario.loading import SCENARIOS_DIR, load_scenario
from robot.depth_camera import head_camera, render_depth
from robot.settle import build_and_settle

SCENARIO = SCENARIOS_DIR / "coffee-filters-top-down.yaml"


@pytest.fixture(scope="module")
def settled():
    world, data, _ = build_and_settle(load_scenario(SCENARIO).scene)
    return world, data


def support_json(capsys: pytest.CaptureFixture, *args: str) -> dict:
    assert main(["support", str(SCENARIO), "--perceive", *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_perceive_finds_the_filters_on_the_container(capsys: pytest.CaptureFixture) -> None:
    document = support_json(capsys)
    edges = {(e["supporter"], e["supported"]): e["p"] for e in document["support"]}
    assert edges[("table", "base_box")] > 0.5
    assert edges[("container", "coffee_filters")] > 0.5
    assert set(document["objects"]) == {"table", "base_box", "container", "coffee_filters"}


@pytest.mark.parametrize("fits", ["max-inlier", "mean"])
def test_perceive_with_a_deterministic_strategy(capsys: pytest.CaptureFixture, fits: str) -> None:
    document = support_json(capsys, "--strategy", "a10n+spa", "--deterministic-fits", fits)
    edges = {(e["supporter"], e["supported"]) for e in document["support"]}
    assert {("table", "base_box"), ("container", "coffee_filters")} <= edges


def test_max_inlier_fits_are_single_hypotheses_of_the_same_objects(settled) -> None:
    world, data = settled
    perception = perceive(world, data, np.random.default_rng(0), "kinect", max_inlier_fits=True)
    assert set(perception.max_inlier_objects) == set(perception.objects)
    for fitted in perception.max_inlier_objects.values():
        assert list(fitted.type_probabilities.values()) == [1.0]
    scene = world.current_scene(data)
    assert perception.mean_scene(scene, max_inlier=True).names == perception.mean_scene(scene).names
    with pytest.raises(InputError, match="max_inlier_fits"):
        perceive(world, data, np.random.default_rng(0), "kinect").mean_scene(scene, True)


def test_clean_fits_are_close_to_the_true_boxes(settled) -> None:
    world, data = settled
    scene = world.current_scene(data)
    perception = perceive(world, data, np.random.default_rng(0), "none")
    assert set(perception.objects) == set(scene.names) and perception.skipped == ()
    for name, fitted in perception.objects.items():
        assert isinstance(fitted, ProbabilisticObject)
        assert fitted.most_probable_shape == "box"
        _, pose = fitted.mean_primitive()
        # the camera sees the front and top faces; base_box is half hidden by the container
        tolerance_m = 0.04 if name == "base_box" else 0.01
        assert np.linalg.norm(pose.position_m - scene.object(name).pose.position_m) < tolerance_m


def test_same_seed_same_perception(settled) -> None:
    world, data = settled
    first, second = (perceive(world, data, np.random.default_rng(5), "kinect") for _ in range(2))
    for name in first.objects:
        assert np.array_equal(first.objects[name].mean_primitive()[1].position_m,
                              second.objects[name].mean_primitive()[1].position_m)


def test_objects_with_too_few_points_are_skipped_with_a_warning(settled) -> None:
    world, data = settled
    image = render_depth(world, data, head_camera(world))
    counts = image.point_cloud().counts()
    threshold = counts["coffee_filters"] + 1
    with pytest.warns(PerceptionWarning) as caught:
        objects, skipped = fit_objects(image, np.random.default_rng(0), min_points=threshold)
    assert any("coffee_filters" in str(w.message) for w in caught)
    assert "coffee_filters" in skipped and "coffee_filters" not in objects
    assert all(counts[name] >= threshold for name in objects)
