"""Push data generation: scene sampling, HDF5 layout, loss-free resume."""

import dataclasses
import json
from pathlib import Path

import h5py
import numpy as np
import pytest

from perception.physics_priors import PHYSICS_PRIORS
from perception.primitives import Cylinder
from planner.cli import main
from prediction.push.datagen import (
    DATAGEN,
    MIXED,
    sample_push,
    sample_scene,
    scene_broken,
    scene_pushes,
)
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
              "shape_kind": (m, k),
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


@pytest.mark.parametrize("profile", ["boxes", "mixed"])
def test_resume_after_interruption_gives_identical_data(tmp_path: Path, profile: str) -> None:
    spec = dataclasses.replace(SPEC, profile=profile)
    complete, resumed = tmp_path / "complete", tmp_path / "resumed"
    generate(complete, spec)
    generate(resumed, spec)
    shard_path(resumed, 1).unlink()
    stray = resumed / "push-00000.h5.tmp-999"
    stray.write_bytes(b"half a shard")
    made = generate(resumed, spec)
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


def test_mixed_scenes_hold_lying_cylinders_and_piles_without_overlap() -> None:
    rng = np.random.default_rng(1)
    lying = stacked = cylinders = 0
    for _ in range(40):
        scene = sample_scene(rng, MIXED)
        assert not scene_broken(scene, MIXED)
        for i, obj in enumerate(scene.objects):
            upright = abs(obj.pose.rotation[2, 2]) > 0.99
            cylinders += isinstance(obj.primitive, Cylinder)
            lying += not upright
            assert upright or isinstance(obj.primitive, Cylinder)
            supports = [o for o in scene.objects if o is not obj
                        and abs(o.top_z_m - obj.bottom_z_m) < 1e-9]
            on_table = abs(obj.bottom_z_m - MIXED.table_top_z_m) < 1e-9
            assert on_table or any(o.footprint().contains(_point(obj.pose.position_m))
                                   for o in supports)
            stacked += not on_table
            assert not (not upright and not on_table), "lying cylinders lie on the table"
            for other in scene.objects[i + 1:]:
                apart_in_height = other.bottom_z_m >= obj.top_z_m - 1e-9 \
                    or obj.bottom_z_m >= other.top_z_m - 1e-9
                assert apart_in_height or \
                    obj.footprint().distance(other.footprint()) >= MIXED.min_gap_m
            density = obj.mass_kg / obj.primitive.volume_m3
            assert obj.mass_kg == PHYSICS_PRIORS.mass_min_kg or 10 < density < 10_000
            assert abs(obj.friction - PHYSICS_PRIORS.friction_mean) \
                <= PHYSICS_PRIORS.friction_half_range
    assert cylinders > 10 and lying > 3 and stacked > 5


def test_mixed_pushes_end_beyond_the_target_and_move_objects_far() -> None:
    records = list(scene_pushes(seed=2, scene_index=0, pushes=30, config=MIXED))
    motion = np.concatenate([np.linalg.norm(r.qpos_after[:, :3] - r.qpos_before[:, :3], axis=1)
                             for r in records])
    # The boxes profile moves objects about 3 cm on average, the thesis's data 8.45 cm.
    assert motion.mean() > 0.05
    assert {int(k) for r in records for k in r.shape_kind} <= {0, 1}


def test_shards_without_shape_kinds_read_as_boxes(tmp_path: Path) -> None:
    generate(tmp_path, SPEC)
    with h5py.File(shard_path(tmp_path, 0), "a") as shard:
        del shard["shape_kind"]
    data = read_dataset(tmp_path)
    assert data["shape_kind"].shape == data["mask"].shape
    assert not data["shape_kind"].any()
