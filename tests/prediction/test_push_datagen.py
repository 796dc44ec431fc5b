"""Push data generation: scene sampling, HDF5 layout, loss-free resume."""

import json
from pathlib import Path

import h5py
import numpy as np
import pytest

from planner.cli import main
from prediction.push.datagen import DATAGEN, sample_push, sample_scene, scene_broken
from prediction.push.shards import (
    DatasetSpec,
    generate,
    read_dataset,
    shard_path,
)

SPEC = DatasetSpec(seed=3, scenes=2, pushes_per_scene=3, scenes_per_shard=1)


def test_sampled_scenes_satisfy_the_ranges() -> None:
    rng = np.random.default_rng(0)
    for _ in range(20):
        scene = sample_scene(rng)
        assert 1 <= len(scene.objects) <= DATAGEN.max_objects
        assert not scene_broken(scene)
        for i, obj in enumerate(scene.objects):
            assert all(0.05 <= s <= 0.20 for s in obj.primitive.size_m)
            assert abs(obj.pose.position_m[0] - 0.75) <= 0.5
            assert abs(obj.pose.position_m[1]) <= 0.5
            assert obj.bottom_z_m == pytest.approx(DATAGEN.table_top_z_m)
            np.testing.assert_allclose(obj.pose.quat_wxyz[1:3], 0.0)
            for other in scene.objects[i + 1:]:
                assert obj.footprint().distance(other.footprint()) >= DATAGEN.min_gap_m
        action = sample_push(rng, scene)
        assert action.direction[2] == 0.0
        assert min(o.footprint().distance(_point(action.end_m)) for o in scene.objects) < 1e-9


def _point(xyz: np.ndarray):
    import shapely

    return shapely.Point(xyz[0], xyz[1])


def test_tiny_data_set_via_cli(tmp_path: Path) -> None:
    out = tmp_path / "push"
    assert main(["datagen", "push", "--out", str(out), "--scenes", "2", "--pushes-per-scene",
                 "3", "--workers", "1", "--seed", "3", "--scenes-per-shard", "1",
                 "--quiet"]) == 0
    data = read_dataset(out)
    m, k = 6, 5
    shapes = {"qpos_before": (m, k, 7), "qpos_after": (m, k, 7), "size_m": (m, k, 3),
              "mass_kg": (m, k), "friction": (m, k), "mask": (m, k), "n_objects": (m,),
              "direction": (m, 3), "end_m": (m, 3), "table_top_z_m": (m,), "scene_index": (m,),
              "push_index": (m,), "settled": (m,), "reset_after": (m,)}
    assert {key: value.shape for key, value in data.items()} == shapes
    np.testing.assert_array_equal(data["mask"].sum(axis=1), data["n_objects"])
    assert np.all(data["qpos_before"][~data["mask"]] == 0.0)
    np.testing.assert_array_equal(data["scene_index"], [0, 0, 0, 1, 1, 1])
    np.testing.assert_allclose(np.linalg.norm(data["direction"], axis=1), 1.0)
    quats = data["qpos_after"][data["mask"]][:, 3:]
    np.testing.assert_allclose(np.linalg.norm(quats, axis=1), 1.0, atol=1e-9)
    with h5py.File(shard_path(out, 0)) as shard:
        assert shard.attrs["seed"] == 3
        assert json.loads(shard.attrs["physics"])["timestep_s"] == 0.002
        assert "+" in shard.attrs["code_version"]
    # A push that continues a scene starts where the previous one ended.
    for i in range(m - 1):
        if data["scene_index"][i] == data["scene_index"][i + 1] and not data["reset_after"][i]:
            np.testing.assert_allclose(data["qpos_before"][i + 1], data["qpos_after"][i],
                                       atol=1e-12)


def test_resume_after_interruption_gives_identical_data(tmp_path: Path) -> None:
    complete, resumed = tmp_path / "complete", tmp_path / "resumed"
    generate(complete, SPEC)
    generate(resumed, SPEC)
    shard_path(resumed, 1).unlink()
    stray = resumed / "push-00000.h5.tmp-999"
    stray.write_bytes(b"half a shard")
    made = generate(resumed, SPEC)
    assert made == [1]
    assert not stray.exists()
    first, second = read_dataset(complete), read_dataset(resumed)
    for key in first:
        np.testing.assert_array_equal(first[key], second[key])


def test_other_parameters_in_the_same_folder_are_refused(tmp_path: Path,
                                                         capsys: pytest.CaptureFixture) -> None:
    generate(tmp_path, DatasetSpec(seed=3, scenes=1, pushes_per_scene=1))
    assert main(["datagen", "push", "--out", str(tmp_path), "--scenes", "1",
                 "--pushes-per-scene", "2", "--quiet"]) == 2
    assert "other parameters" in capsys.readouterr().err


@pytest.mark.slow
def test_workers_do_not_change_the_data(tmp_path: Path) -> None:
    spec = DatasetSpec(seed=5, scenes=4, pushes_per_scene=2, scenes_per_shard=1)
    generate(tmp_path / "one", spec, workers=1)
    generate(tmp_path / "two", spec, workers=2)
    first, second = read_dataset(tmp_path / "one"), read_dataset(tmp_path / "two")
    for key in first:
        np.testing.assert_array_equal(first[key], second[key])
