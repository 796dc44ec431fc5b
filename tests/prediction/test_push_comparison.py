"""The learned model against physics: cases read back, estimates, oracles, perturbations."""

import json
from pathlib import Path

import numpy as np
import pytest

from perception.physics_priors import PHYSICS_PRIORS
from planner.cli import main
from prediction.push.comparison import (
    compare_predictors,
    estimated,
    held_out_cases,
    simulated_outcomes,
)
from prediction.push.robustness import PERTURBATIONS, robustness
from prediction.push.shards import DatasetSpec, generate
from prediction.shipped import DEFAULT_WEIGHTS


@pytest.fixture(scope="module")
def mixed_data(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("mixed")
    generate(folder, DatasetSpec(seed=4, scenes=3, pushes_per_scene=4, scenes_per_shard=3,
                                 profile="mixed"))
    return folder


def test_a_scenes_first_push_simulated_again_with_true_parameters_is_the_record(
        mixed_data: Path) -> None:
    cases, config = held_out_cases(mixed_data, 12, test_split=False)
    first = [c for c in cases if c.push_index == 0]
    assert len(first) == 3
    result = compare_predictors(mixed_data, DEFAULT_WEIGHTS, 12, test_split=False)
    assert set(result["predictors"]) >= {"learned", "mujoco, estimated", "mujoco, true"}
    outcomes, _ = simulated_outcomes(first, config)
    # The record's push started from the settled state (velocities below the rest
    # threshold), this one from rest at the same poses: a few micrometres apart.
    for case, outcome in zip(first, outcomes, strict=True):
        np.testing.assert_allclose(outcome, case.qpos_after, atol=1e-5)


def test_estimated_scenes_keep_the_geometry_and_take_the_priors(mixed_data: Path) -> None:
    cases, _ = held_out_cases(mixed_data, 4, test_split=False)
    for case in cases:
        guess = estimated(case.scene)
        for true, est in zip(case.scene.objects, guess.objects, strict=True):
            assert est.primitive == true.primitive and est.pose == true.pose
            assert est.mass_kg == PHYSICS_PRIORS.mass_kg(true.primitive)
            assert est.friction == PHYSICS_PRIORS.friction_mean


def test_an_unperturbed_perturbation_changes_nothing(mixed_data: Path) -> None:
    same = {"nominal": PERTURBATIONS["nominal"], "again": PERTURBATIONS["nominal"]}
    result = robustness(mixed_data, DEFAULT_WEIGHTS, 6, test_split=False, perturbations=same)
    rows = result["perturbations"]
    assert rows["again"]["learned"] == rows["nominal"]["learned"]
    assert rows["again"]["learned_position_ratio"] == pytest.approx(1.0)
    assert rows["again"]["mujoco_nominal"]["position_cm_mean"] == pytest.approx(0.0, abs=1e-9)


def test_eval_push_physics_prints_json_and_refuses_a_missing_folder(
        mixed_data: Path, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["eval", "push-physics", "--data", str(mixed_data), "--pushes", "3",
                 "--all-scenes", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["comparison"]["pushes"] == 3
    assert main(["eval", "push-physics", "--data", str(tmp_path / "none")]) == 2
    assert "no such data set folder" in capsys.readouterr().err
