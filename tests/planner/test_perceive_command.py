"""`stacktamp perceive` and `stacktamp eval perception`: JSON schema, files, bad input."""

import json

import numpy as np
import pytest

from perception.errors import InputError
from perception.pcd import read_pcd
from planner.cli import main
from planner.execution.perception_pipeline import perceive
from planner.scenario.loading import SCENARIOS_DIR, load_scenario
from robot.settle import build_and_settle

SCENARIO = SCENARIOS_DIR / "default.yaml"
MEAN_KEYS = {"box": {"pos", "quat", "size"}, "cylinder": {"pos", "axis", "radius", "height"},
             "sphere": {"pos", "radius"}}


def run_json(capsys: pytest.CaptureFixture, *args: str) -> dict:
    assert main(["perceive", str(SCENARIO), *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def check_schema(document: dict) -> None:
    assert document["objects"]
    for entry in document["objects"]:
        assert {"id", "points", "p_type", "mean", "cov"} <= set(entry)
        assert entry["points"] > 0
        assert set(entry["p_type"]) == set(MEAN_KEYS)
        assert sum(entry["p_type"].values()) == pytest.approx(1.0, abs=1e-4)
        for shape, mean in entry["mean"].items():
            if mean is not None:
                assert set(mean) == MEAN_KEYS[shape]
                covariance = np.array(entry["cov"][shape]["matrix"])
                size = len(entry["cov"][shape]["state"])
                assert covariance.shape == (size, size)


def test_oracle_json(capsys: pytest.CaptureFixture) -> None:
    document = run_json(capsys, "--noise", "none")
    check_schema(document)
    assert document["segmentation"] == "oracle"
    assert {entry["id"] for entry in document["objects"]} == {"large_box", "small_box",
                                                              "sponge"}
    for entry in document["objects"]:
        assert max(entry["p_type"], key=entry["p_type"].get) == "box"


def test_auto_json_picture_and_cloud(capsys: pytest.CaptureFixture, tmp_path) -> None:
    picture, cloud = tmp_path / "cloud.png", tmp_path / "cloud.pcd"
    document = run_json(capsys, "--segmentation", "auto", "-o", str(picture),
                        "--save-pcd", str(cloud))
    check_schema(document)
    ids = [entry["id"] for entry in document["objects"]]
    assert ids[0] == "segment_0" and all(i.startswith("segment_") for i in ids)
    assert {entry["match"] for entry in document["objects"]} == {"large_box", "small_box",
                                                                 "sponge"}
    assert picture.stat().st_size > 10_000
    saved = read_pcd(cloud)
    counts = np.bincount(saved.labels)
    by_id = {entry["id"]: entry["points"] for entry in document["objects"]}
    assert counts[1] == by_id["segment_0"]


@pytest.mark.parametrize("args, message", [
    (["perceive", "missing.yaml"], "missing.yaml"),
    (["perceive", str(SCENARIO), "-o", "/no/such/dir/p.png"], "-o/--output"),
    (["perceive", str(SCENARIO), "--save-pcd", "/no/such/dir/c.pcd"], "--save-pcd"),
    (["eval", "perception", "--scenes", "0"], "--scenes"),
])
def test_bad_input_exits_2(capsys: pytest.CaptureFixture, args, message) -> None:
    assert main(args) == 2
    assert message in capsys.readouterr().err


def test_bad_choice_exits_2() -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["perceive", str(SCENARIO), "--segmentation", "magic"])
    assert exit_info.value.code == 2


def test_unknown_segmentation_mode_is_an_input_error() -> None:
    world, data, _ = build_and_settle(load_scenario(SCENARIO).scene)
    with pytest.raises(InputError, match="oracle"):
        perceive(world, data, np.random.default_rng(0), segmentation="magic")


def test_eval_perception_json(capsys: pytest.CaptureFixture) -> None:
    assert main(["eval", "perception", "--scenes", "2", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)["summary"]
    assert summary["scenes"] == 2 and summary["objects"] == 3  # 1 + 2 objects
    assert summary["type_accuracy"]["n"] == summary["scored_objects"]
    assert {"statistic", "p_value", "rejected_at_0.05"} <= set(summary["henze_zirkler"])
