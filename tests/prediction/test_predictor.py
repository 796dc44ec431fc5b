"""The planner's push predictor: batching, frames, bad input, the shipped weights, the CLI."""

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import torch

from perception.errors import InputError
from perception.pose import Pose
from perception.primitives import Box, Cylinder
from perception.rotations import quat_from_yaw
from perception.scene import Scene, SceneObject, Table
from planner.cli import main
from prediction.push.data import PushData
from prediction.push.model import PushGNN, PushModelConfig
from prediction.push.predictor import DEFAULT_WEIGHTS, PushPredictor
from prediction.push.shards import DatasetSpec, generate
from prediction.push.training import evaluate, save_weights

SMALL = PushModelConfig(encoder_mlp=(16,), decoder_mlp=(16,), edge_mlp=(16,), node_mlp=(16,),
                        global_mlp=(8,), steps=2)


def _scene(yaw: float = 0.0, shift=(0.0, 0.0)) -> Scene:
    rotation = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
    objects = []
    for i, (xy, size, object_yaw) in enumerate([((0.6, 0.0), (0.1, 0.12, 0.1), 0.2),
                                                 ((0.75, 0.05), (0.08, 0.08, 0.15), -0.4),
                                                 ((0.6, 0.25), (0.2, 0.06, 0.05), 1.0)]):
        x, y = rotation @ np.array(xy) + shift
        objects.append(SceneObject(f"box_{i}", Box(size), Pose([x, y, 0.85 + size[2] / 2],
                                                               quat_from_yaw(object_yaw + yaw)),
                                   mass_kg=0.3))
    return Scene(Table((1.6, 1.6, 0.04), 0.85, (0.75, 0.0)), tuple(objects))


def _pushes(yaw: float = 0.0, shift=(0.0, 0.0), n: int = 7):
    rng = np.random.default_rng(0)
    rotation = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0],
                         [0, 0, 1]])
    pushes = []
    for angle in rng.uniform(-np.pi, np.pi, n):
        end = np.array([0.6, 0.0, 0.9]) + rng.uniform(-0.05, 0.05, 3)
        pushes.append((rotation @ [math.cos(angle), math.sin(angle), 0.0],
                       rotation @ end + [*shift, 0.0]))
    return pushes


@pytest.fixture(scope="module")
def predictor() -> PushPredictor:
    """An untrained small model whose batch-norm statistics have seen inputs."""
    torch.manual_seed(0)
    model = PushGNN(SMALL)
    model.train()
    with torch.no_grad():
        for p in model.modules():
            if isinstance(p, torch.nn.BatchNorm1d):
                p.running_mean.normal_(0, 0.1)
                p.running_var.uniform_(0.5, 2.0)
    return PushPredictor(model.eval(), chunk=3)


def test_one_predicted_scene_per_push_in_order(predictor: PushPredictor) -> None:
    scene, pushes = _scene(), _pushes()
    results = predictor.predict(scene, pushes)
    assert len(results) == len(pushes)
    for result in results:
        assert result.names == scene.names
        assert result.table == scene.table
    one_by_one = [predictor.predict(scene, [push])[0] for push in pushes]
    for batched, single in zip(results, one_by_one, strict=True):
        for a, b in zip(batched.objects, single.objects, strict=True):
            np.testing.assert_allclose(a.pose.position_m, b.pose.position_m, atol=1e-5)
            np.testing.assert_allclose(a.pose.rotation, b.pose.rotation, atol=1e-5)
    assert predictor.predict(scene, []) == []


def test_pushes_in_scenes_of_different_sizes_are_predicted_as_one_by_one(
        predictor: PushPredictor) -> None:
    full = _scene()
    scenes = [Scene(full.table, full.objects[:k]) for k in (3, 1, 2, 3, 1, 2, 2)]
    scenes[3] = _scene(yaw=0.7, shift=(0.1, -0.05))  # same size, other poses, same batch
    pushes = _pushes()
    poses = predictor.predict_each(scenes, pushes)
    assert [len(positions) for positions, _ in poses] == [len(s.objects) for s in scenes]
    for scene, push, (positions, quats) in zip(scenes, pushes, poses, strict=True):
        (single,) = predictor.predict(scene, [push])
        for obj, position, quat in zip(single.objects, positions, quats, strict=True):
            np.testing.assert_allclose(position, obj.pose.position_m, atol=1e-5)
            np.testing.assert_allclose(Pose(position, quat).rotation, obj.pose.rotation,
                                       atol=1e-5)
    assert predictor.predict_each([], []) == []
    with pytest.raises(InputError, match="one push per scene"):
        predictor.predict_each(scenes, pushes[:2])


def test_predictions_follow_the_scene_when_it_is_rotated_and_moved(
        predictor: PushPredictor) -> None:
    yaw, shift = 1.1, (-0.3, 0.4)
    original = predictor.predict(_scene(), _pushes())
    moved = predictor.predict(_scene(yaw, shift), _pushes(yaw, shift))
    rotation = Pose([0, 0, 0], quat_from_yaw(yaw)).rotation
    for a_scene, b_scene in zip(original, moved, strict=True):
        for a, b in zip(a_scene.objects, b_scene.objects, strict=True):
            np.testing.assert_allclose(b.pose.position_m,
                                       rotation @ a.pose.position_m + [*shift, 0.0], atol=1e-4)
            np.testing.assert_allclose(b.pose.rotation, rotation @ a.pose.rotation, atol=1e-4)


@dataclass(frozen=True)
class _Cone:
    """A shape the predictor does not know (not a box, cylinder or sphere)."""

    radius_m: float = 0.05


@pytest.mark.parametrize("case, message", [
    ("empty", "at least one object"),
    ("zero direction", "non-zero horizontal"),
    ("vertical direction", "non-zero horizontal"),
    ("nan pose", "pose must be finite"),
    ("nan end", "must be finite"),
    ("unknown shape", "unknown shape _Cone"),
    ("malformed push", "expected \\(direction"),
])
def test_bad_input_is_refused_with_a_clear_error(predictor: PushPredictor, case: str,
                                                 message: str) -> None:
    scene, pushes = _scene(), _pushes(n=2)
    if case == "empty":
        scene = Scene(scene.table, ())
    elif case == "zero direction":
        pushes[1] = ([0.0, 0.0, 0.0], pushes[1][1])
    elif case == "vertical direction":
        pushes[0] = ([0.0, 0.0, 1.0], pushes[0][1])
    elif case == "nan pose":
        obj = scene.objects[1]
        scene = scene.with_poses({obj.name: Pose([np.nan, 0.0, 0.9], obj.pose.quat_wxyz)})
    elif case == "nan end":
        pushes[0] = (pushes[0][0], [0.6, np.nan, 0.9])
    elif case == "unknown shape":
        cone = SceneObject("cone", _Cone(), Pose([0.9, 0.3, 0.9], [1, 0, 0, 0]), 0.3)
        scene = Scene(scene.table, (*scene.objects, cone))
    elif case == "malformed push":
        pushes[0] = ([1.0, 0.0, 0.0],)
    with pytest.raises(InputError, match=message):
        predictor.predict(scene, pushes)


def test_cylinders_are_predicted_as_their_bounding_boxes(predictor: PushPredictor) -> None:
    scene = _scene()
    can = SceneObject("can", Cylinder(0.04, 0.12), Pose([0.8, -0.2, 0.91], [1, 0, 0, 0]), 0.2)
    (result,) = predictor.predict(Scene(scene.table, (*scene.objects, can)), _pushes(n=1))
    assert result.names[-1] == "can"


def _push_line(direction=(1, 0, 0), shape="box") -> str:
    return json.dumps({"objects": [{"name": "a", "shape": shape, "size": [0.1, 0.1, 0.1],
                                    "pos": [0.6, 0.0, 0.9], "quat": [1, 0, 0, 0], "mass": 0.3}],
                       "push": {"direction": list(direction), "end": [0.62, 0.0, 0.9]}})


def test_predict_command_reads_and_writes_push_jsonl(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture) -> None:
    torch.manual_seed(0)
    model_path = tmp_path / "model.pt"
    save_weights(model_path, PushGNN(SMALL).eval(), {})
    pushes = tmp_path / "pushes.jsonl"
    pushes.write_text(_push_line() + "\n\n" + _push_line((0, -1, 0)) + "\n")
    assert main(["predict", str(pushes), "--model", str(model_path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 2
    for line in lines:
        (obj,) = json.loads(line)["objects"]
        assert obj["name"] == "a" and len(obj["pos"]) == 3
        assert np.linalg.norm(obj["quat"]) == pytest.approx(1.0)


@pytest.mark.parametrize("line, message", [
    (_push_line((0, 0, 0)), "push.direction: expected a non-zero horizontal"),
    (_push_line(shape="cone"), "unknown shape"),
    ('{"objects": [], "push": {"direction": [1, 0, 0], "end": [0, 0, 0]}}', "non-empty list"),
    (_push_line().replace("0.6, 0.0, 0.9", "NaN, 0.0, 0.9"), "finite number"),
])
def test_predict_command_rejects_bad_lines_like_simulate(
        tmp_path: Path, capsys: pytest.CaptureFixture, line: str, message: str) -> None:
    pushes = tmp_path / "bad.jsonl"
    pushes.write_text(line + "\n")
    for command in ("predict", "simulate"):
        assert main([command, str(pushes)]) == 2
        error = capsys.readouterr().err
        assert f"{pushes}:1:" in error and message in error


def test_a_missing_model_file_is_a_clear_error(tmp_path: Path,
                                               capsys: pytest.CaptureFixture) -> None:
    pushes = tmp_path / "pushes.jsonl"
    pushes.write_text(_push_line() + "\n")
    assert main(["predict", str(pushes), "--model", str(tmp_path / "none.pt")]) == 2
    assert "no such model file" in capsys.readouterr().err


@pytest.mark.skipif(not DEFAULT_WEIGHTS.exists(), reason="no shipped weights")
def test_shipped_weights_beat_the_no_motion_baseline(tmp_path: Path) -> None:
    predictor = PushPredictor.load()
    folder = tmp_path / "fresh"
    generate(folder, DatasetSpec(seed=12345, scenes=3, pushes_per_scene=30, scenes_per_shard=3))
    data = PushData.load(folder)
    index = np.arange(len(data))
    model = evaluate(predictor.model, data, index).summary()
    baseline = evaluate(None, data, index).summary()
    assert model["position_cm_mean"] < 0.7 * baseline["position_cm_mean"]
    assert model["orientation_deg_mean"] < baseline["orientation_deg_mean"]


@pytest.mark.parametrize("n_objects", [1, 2, 5])
def test_dense_layout_and_chunking_give_the_same_predictions(predictor: PushPredictor,
                                                             n_objects: int) -> None:
    scene = _scene()
    extra = [SceneObject(f"extra_{i}", Box((0.06, 0.07, 0.08)),
                         Pose([0.9, -0.3 + 0.15 * i, 0.89], quat_from_yaw(0.3 * i)), 0.2)
             for i in range(2)]
    scene = Scene(scene.table, (*scene.objects, *extra)[:n_objects])
    reference = PushPredictor(predictor.model, chunk=None, fold=False)
    expected = reference.predict_poses(scene, *_arrays(_pushes(n=9)))
    for chunk, dense in ((4, True), (None, True), (2, False)):
        variant = PushPredictor(predictor.model, chunk=chunk, dense=dense, fold=False)
        got = variant.predict_poses(scene, *_arrays(_pushes(n=9)))
        np.testing.assert_allclose(got[0], expected[0], atol=1e-5)
        np.testing.assert_allclose(np.abs((got[1] * expected[1]).sum(-1)), 1.0, atol=1e-5)


def _arrays(pushes):
    return np.array([d for d, _ in pushes], dtype=float), np.array([e for _, e in pushes])


def test_benchmark_runs_prediction_and_simulation_side_by_side() -> None:
    from prediction.push.predictor import benchmark_predict

    result = benchmark_predict(None, n_objects=2, n_pushes=20, n_simulated=2, repeats=2,
                               config="small", chunk=8)
    assert result["n_pushes"] == 20 and result["simulated"] == 2
    assert result["predict_s"] > 0 and result["simulate_ms_per_push"] > 0
    assert result["speedup"] == pytest.approx(
        result["simulate_ms_per_push"] / result["predict_ms_per_push"])
