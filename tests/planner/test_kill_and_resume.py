"""Long commands killed with SIGKILL at a random moment and rerun end with the data of a run
that was never interrupted (issue 23): byte-identical shards and scene files, the same
weights for the same seed and epochs, the same run records apart from timings."""

import json
from pathlib import Path

import pytest
import torch

from tests.interruption import files_of, killed_then_resumed, run_cli

ONE_PUSH = Path(__file__).parent / "scenarios" / "one-push.yaml"
PUSH_DATAGEN = ["datagen", "push", "--scenes", "8", "--pushes-per-scene", "15",
                "--scenes-per-shard", "1", "--objects", "2-3", "--seed", "2", "--quiet"]


def _same_folders_after_a_kill(tmp_path: Path, arguments: list[str], seed: int,
                               progress: str, kills: int = 2) -> None:
    """A straight run into `straight/` and a killed and resumed one into `resumed/`, killed
    first once a file matching `resumed/PROGRESS` shows that part of the work is saved."""
    straight, resumed = tmp_path / "straight", tmp_path / "resumed"
    full_s = run_cli([*arguments, "--out", str(straight)], tmp_path)
    moments = killed_then_resumed([*arguments, "--out", str(resumed)], tmp_path, full_s, seed,
                                  kills, progress=f"resumed/{progress}")
    expected, found = files_of(straight), files_of(resumed)
    assert sorted(found) == sorted(expected), moments
    for name, content in expected.items():
        assert found[name] == content, (name, moments)


@pytest.mark.slow
def test_datagen_push_resumes_to_identical_shards(tmp_path: Path) -> None:
    _same_folders_after_a_kill(tmp_path, PUSH_DATAGEN, seed=1, progress="push-*.h5")


@pytest.mark.long
@pytest.mark.slow
def test_datagen_support_resumes_to_identical_scenes(tmp_path: Path) -> None:
    _same_folders_after_a_kill(tmp_path, ["datagen", "support", "--per-group", "1", "--osd",
                                          "1", "--quiet"], seed=2, progress="*/*/support.csv")


@pytest.mark.long
@pytest.mark.slow
def test_datagen_bag_resumes_to_identical_files(tmp_path: Path) -> None:
    _same_folders_after_a_kill(tmp_path, ["datagen", "bag", "--trajectories", "3", "--tasks",
                                          "1,9", "--per-part", "1", "--quiet"], seed=3,
                               progress="*.parts/part-*.h5")


@pytest.mark.long  # about a minute: `make test-long` (CI stays under 15 min)
def test_train_push_resumes_to_the_same_weights(tmp_path: Path) -> None:
    from prediction.push.training import load_weights

    data = tmp_path / "data"
    run_cli([*PUSH_DATAGEN, "--out", str(data)], tmp_path)
    arguments = ["train", "push", "--data", str(data), "--config", "small", "--epochs", "6",
                 "--batch", "32", "--patience", "10", "--seed", "4", "--threads", "1",
                 "--quiet"]
    straight, resumed = tmp_path / "straight.pt", tmp_path / "resumed.pt"
    full_s = run_cli([*arguments, "--out", str(straight)], tmp_path)
    moments = killed_then_resumed([*arguments, "--out", str(resumed)], tmp_path, full_s, 4,
                                  kills=2, progress="resumed.pt.ckpt")
    (expected, expected_meta), (found, found_meta) = load_weights(straight), load_weights(resumed)
    assert found_meta["epochs"] == expected_meta["epochs"], moments
    for key, value in expected.state_dict().items():
        torch.testing.assert_close(found.state_dict()[key], value, rtol=0, atol=0)
    assert found_meta["metrics"] == expected_meta["metrics"]


_TIMINGS = {"time_s", "planning_s", "refinement_per_action_s", "process"}


def _records(path: Path) -> list[dict]:
    return [{k: v for k, v in json.loads(line).items() if k not in _TIMINGS}
            for line in path.read_text(encoding="utf-8").splitlines()]


@pytest.mark.long
@pytest.mark.slow
def test_bench_run_resumes_to_the_same_records(tmp_path: Path) -> None:
    arguments = ["bench", "run", str(ONE_PUSH), "--seeds", "2", "--json"]
    straight, resumed = tmp_path / "straight.jsonl", tmp_path / "resumed.jsonl"
    full_s = run_cli([*arguments, "--out", str(straight)], tmp_path)
    moments = killed_then_resumed([*arguments, "--out", str(resumed)], tmp_path, full_s, 5,
                                  kills=2, progress="resumed.jsonl")
    assert _records(resumed) == _records(straight), moments
    assert not list(tmp_path.glob("*.tmp-*"))


def test_bench_run_refuses_a_torn_record_file(tmp_path: Path, capsys) -> None:
    from planner.cli import main

    out = tmp_path / "bench.jsonl"
    out.write_text('{"scenario_file": "one-push", "seed": 0}\n{"scenario_file": "one-p')
    assert main(["bench", "run", str(ONE_PUSH), "--seeds", "1", "--out", str(out)]) == 2
    assert f"{out}:2: not a run record" in capsys.readouterr().err
