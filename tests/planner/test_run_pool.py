"""`bench run --workers`: runs side by side give the records of runs one after another."""

import json
from pathlib import Path

import pytest

from tests.interruption import run_cli

ONE_PUSH = Path(__file__).parent / "scenarios" / "one-push.yaml"
_TIMINGS = {"time_s", "planning_s", "refinement_per_action_s", "process"}


def _records(path: Path) -> list[dict]:
    """The records without timings, in seed order (workers land them as runs end)."""
    rows = [{k: v for k, v in json.loads(line).items() if k not in _TIMINGS}
            for line in path.read_text(encoding="utf-8").splitlines()]
    return sorted(rows, key=lambda row: (row["scenario_file"], row["seed"]))


@pytest.mark.slow
def test_two_workers_give_the_records_of_one(tmp_path: Path) -> None:
    arguments = ["bench", "run", str(ONE_PUSH), "--seeds", "2", "--json",
                 "--executor", "hand", "--perception", "oracle"]
    alone, side_by_side = tmp_path / "alone.jsonl", tmp_path / "pool.jsonl"
    run_cli([*arguments, "--out", str(alone)], tmp_path)
    run_cli([*arguments, "--workers", "2", "--out", str(side_by_side)], tmp_path)
    assert _records(side_by_side) == _records(alone)
    assert len(_records(alone)) == 2


def test_workers_must_be_positive(capsys) -> None:
    from planner.cli import main

    with pytest.raises(SystemExit) as stopped:
        main(["bench", "run", str(ONE_PUSH), "--workers", "0"])
    assert stopped.value.code == 2
    assert "--workers" in capsys.readouterr().err
