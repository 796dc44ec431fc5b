"""A second look (issue 21): registered clouds of two views, the view the robot chooses, and
a supporter hidden from the first view fitted after the second."""

import warnings
from dataclasses import replace

import numpy as np
import pytest

from perception.fitting.parameters import DEFAULT_FIT_PARAMETERS
from perception.fitting.ransac import prepare_cloud
from perception.parameters import SUPPORT
from perception.pose import Pose
from perception.primitives import Box
from perception.scene import Scene, SceneObject, Table
from perception.support import ExtractionStrategy, probabilistic_support
from perception.support.doubt import Doubt, doubtful_region_points
from planner.execution.perception_pipeline import (
    MIN_POINTS,
    PerceptionWarning,
    fused_oracle_segments,
    perceive,
    perceive_again,
)
from planner.execution.second_look import look_again_if_in_doubt
from planner.scenario.loading import SCENARIOS_DIR, load_scenario
from robot.depth_camera import FreeCamera, head_camera
from robot.settle import build_and_settle
from robot.viewpoints import candidate_views, choose_view, visible_share
from robot.world import build_world

TABLE = Table((1.2, 1.6, 0.04), 0.85, (0.75, 0.0))
IDENTITY = (1.0, 0.0, 0.0, 0.0)


def _box(name: str, size, x: float, y: float, z_bottom: float = 0.85) -> SceneObject:
    return SceneObject(name, Box(tuple(size)), Pose((x, y, z_bottom + size[2] / 2), IDENTITY), 0.3)


def _surface_distance_m(points: np.ndarray, obj: SceneObject) -> np.ndarray:
    """Distance of each point (N, 3) to the surface of the (axis-aligned) box `obj`."""
    half = np.asarray(obj.primitive.size_m) / 2
    local = np.abs(points - obj.pose.position_m)
    outside = np.linalg.norm(np.maximum(local - half, 0.0), axis=1)
    inside = np.min(half - local, axis=1)
    return np.where(outside > 0.0, outside, inside)


# A wall near the camera hides a small box behind it from the head camera; a plank lies on
# the small box and on a second support, and shows above the wall.
HIDDEN_SCENE = Scene(TABLE, (
    _box("wall", (0.05, 0.4, 0.2), 0.42, 0.0),
    _box("hidden", (0.08, 0.08, 0.08), 0.58, 0.10),
    _box("pillar", (0.08, 0.08, 0.08), 0.58, -0.10),
    _box("plank", (0.12, 0.36, 0.02), 0.58, 0.0, 0.93),
))


PLANK = (0.58, 0.0, 0.94)


@pytest.fixture(scope="module")
def hidden_world():
    world, data, _ = build_and_settle(HIDDEN_SCENE)
    return world, data


def test_views_are_registered_in_one_frame(hidden_world) -> None:
    world, data = hidden_world
    first = head_camera(world)
    leaning = [candidate for candidate in candidate_views("armar3", first, np.array(PLANK))
               if candidate.motion == (("Hip Pitch", -0.3), ("Hip Roll", 0.0))]
    second = leaning[0].camera
    truth = {obj.name: obj for obj in world.current_scene(data).objects}
    for noise, quantile in (("none", 0.99), ("kinect", 0.5)):
        perception = perceive(world, data, np.random.default_rng(0), noise, first)
        again = perceive_again(world, data, np.random.default_rng(1), perception, second, noise)
        assert len(again.images) == 2
        for image in again.images:
            cloud = image.point_cloud(keep_table=False)
            for name in ("wall", "plank"):
                distance = _surface_distance_m(cloud.of(name), truth[name])
                assert np.quantile(distance, quantile) <= 0.005, (noise, name)
        fused, viewpoints = fused_oracle_segments(again.images)
        counts = [len(image.point_cloud(keep_table=False).of("plank"))
                  for image in again.images]
        assert len(fused["plank"]) == sum(counts)
        np.testing.assert_array_equal(
            viewpoints["plank"], np.repeat([image.position_m for image in again.images],
                                           counts, axis=0))


def test_normals_point_toward_the_camera_that_saw_them(hidden_world) -> None:
    world, data = hidden_world
    first = head_camera(world)
    side = FreeCamera((0.6, 0.9, 1.3), (0.58, 0.0, 0.9))
    perception = perceive(world, data, np.random.default_rng(0), "none", first)
    again = perceive_again(world, data, np.random.default_rng(1), perception, side, "none")
    points, viewpoints = fused_oracle_segments(again.images)
    every_point = replace(DEFAULT_FIT_PARAMETERS, max_points=10**6)  # no subsample
    cloud = prepare_cloud(points["wall"], None, np.random.default_rng(0), every_point,
                          viewpoints["wall"])
    facing = np.einsum("ij,ij->i", cloud.normals, viewpoints["wall"] - cloud.points_m)
    assert np.all(facing > 0.0)
    one_camera = prepare_cloud(points["wall"], None, np.random.default_rng(0), every_point,
                               again.images[0].position_m)
    assert np.any(np.einsum("ij,ij->i", one_camera.normals,
                            viewpoints["wall"] - one_camera.points_m) < 0.0)


def test_a_supporter_hidden_from_the_first_view_is_fitted_after_the_second(hidden_world):
    world, data = hidden_world
    truth = world.current_scene(data)
    first_camera = head_camera(world)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PerceptionWarning)
        first = perceive(world, data, np.random.default_rng(0), "kinect", first_camera)
        for name in ("hidden", "pillar"):
            assert len(first.image.point_cloud(keep_table=False).of(name)) < MIN_POINTS
            assert name not in first.objects
        graph = _graph(first)
        look = look_again_if_in_doubt(world, data, np.random.default_rng(1), first, graph,
                                      "armar3", first_camera, "kinect")
    assert "plank" in [doubt.name for doubt in look.doubts if doubt.score == 1.0]
    assert look.looked and look.choice.best_share > look.choice.first_share
    found = [name for name in ("hidden", "pillar") if name in look.perception.objects]
    assert found
    after = _graph(look.perception)
    for name in found:
        # seen from one side only: its centre inside the true footprint (its top, and so
        # its support of the plank, is not recovered here: docs/benchmarks.md, issue 21)
        _, pose = look.perception.objects[name].mean_primitive()
        true = truth.objects[truth.names.index(name)].pose.position_m
        assert np.all(np.abs(pose.position_m[:2] - true[:2]) <= 0.04 + 0.01)
        assert name in after.objects
    assert look.to_json()["looked_again"] is True


def _graph(perception):
    return probabilistic_support(TABLE, dict(perception.objects), np.random.default_rng(0), 50,
                                 ExtractionStrategy.from_name("a10n+spa"), SUPPORT).graph()


def test_the_chosen_view_sees_more_of_the_doubtful_space(hidden_world) -> None:
    world, data = hidden_world
    belief = Scene(TABLE, tuple(obj for obj in world.current_scene(data).objects
                                if obj.name not in ("hidden", "pillar")))
    first = head_camera(world)
    region = doubtful_region_points(belief, Doubt("plank", 1.0, ("test",), below=True))
    choice = choose_view(belief, "armar3", first, [(region, 1.0)], min_gain=0.02)
    assert choice.candidate is not None
    assert choice.best_share >= choice.first_share + 0.02
    belief_world = build_world(belief)
    seen = visible_share(belief_world, belief_world.new_data(), choice.candidate.camera, region)
    assert seen.mean() == pytest.approx(choice.best_share)
    nothing = choose_view(belief, "armar3", first, [], min_gain=0.02)
    assert nothing.candidate is None and nothing.candidates == 0


def test_candidate_views_follow_the_robots_kinematics() -> None:
    first = head_camera_over_table()
    target = np.asarray(first.target_m)
    armar6 = candidate_views("armar6", first, target)
    heights = [candidate.camera.eye_m[2] for candidate in armar6]
    assert armar6[0].motion == (("torso_joint", 0.0),)
    assert np.allclose(armar6[0].camera.eye_m, first.eye_m)  # no motion, the same eye
    assert heights == sorted(heights, reverse=True) and heights[-1] < heights[0] - 0.3
    armar3 = candidate_views("armar3", first, target)
    lateral = [candidate.camera.eye_m[1] for candidate in armar3]
    assert max(lateral) - min(lateral) > 0.5  # the hip's roll moves the head sideways


def head_camera_over_table() -> FreeCamera:
    from robot.depth_camera import head_camera_over

    return head_camera_over(TABLE)


HIDDEN_SCENARIO = SCENARIOS_DIR / "experiments" / "hidden-supporters.yaml"


@pytest.mark.parametrize("views", [1, 2])
def test_the_robot_looks_again_in_the_run_where_support_is_in_doubt(views, tmp_path) -> None:
    from planner.execution.perceiving import perceive_world
    from planner.execution.robot_body import RobotBody
    from planner.execution.sim_world import SimWorld
    from planner.scenario.object_descriptions import describe_objects

    scenario = load_scenario(HIDDEN_SCENARIO)
    body = RobotBody(SimWorld(scenario, "robot"))
    record = perceive_world(body, None, scenario, scenario.scene.table,
                            describe_objects(scenario), np.random.default_rng(0), 0, None,
                            views=views)
    look = record.second_look
    seen = {obj.name for obj in record.scene.objects}
    if views == 1:
        assert look is None and not {"hidden", "pillar"} & seen
        return
    assert "plank" in [doubt["object"] for doubt in look["doubts"]], look
    assert look["looked_again"], look
    assert {"hidden", "pillar"} & seen
    assert look["view"] and any("looked again" in w for w in record.warnings)
    # the report shows both views and the edges that changed
    from planner.reporting.report import _second_looks_html
    from planner.reporting.report_pictures import _draw_views

    assert [image.shape[2] for image in record.second_look_views] == [3, 3]
    _draw_views(record, tmp_path / "views.png")
    assert (tmp_path / "views.png").stat().st_size > 10_000
    html = "".join(_second_looks_html([{"step": 0, "second_look": dict(look)}],
                                      {0: "views.png"}))
    assert "looked again" in html and "views.png" in html and "edges changed" in html


def test_bench_look_times_one_view_against_the_second_look(capsys, tmp_path) -> None:
    import json

    from planner.cli import main

    assert main(["bench", "look", str(HIDDEN_SCENARIO), "--repeats", "1", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["looked_again"] == 1 and result["second_look_median_s"] > 0.0
    assert result["two_views_median_s"] > result["one_view_median_s"] > 0.0
    assert main(["bench", "look", str(tmp_path / "missing.yaml")]) == 2
