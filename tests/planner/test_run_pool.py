"""`bench run --workers`: runs side by side give the records of runs one after another."""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.interruption import run_cli

ROOT = Path(__file__).resolve().parents[2]
ONE_PUSH = Path(__file__).parent / "scenarios" / "one-push.yaml"
_TIMINGS = {"time_s", "planning_s", "refinement_per_action_s", "process"}


def _records(path: Path) -> list[dict]:
    """The records without timings, in seed order (workers land them as runs end)."""
    rows = [{k: v for k, v in json.loads(line).items() if k not in _TIMINGS}
            for line in path.read_text(encoding="utf-8").splitlines()]
    return sorted(rows, key=lambda row: (row["scenario_file"], row["seed"]))


@pytest.mark.long  # about a minute: `make test-long` (CI stays under 15 min)
def test_two_workers_give_the_records_of_one(tmp_path: Path) -> None:
    arguments = ["bench", "run", str(ONE_PUSH), "--seeds", "2", "--json",
                 "--executor", "hand", "--perception", "oracle"]
    alone, side_by_side = tmp_path / "alone.jsonl", tmp_path / "pool.jsonl"
    run_cli([*arguments, "--out", str(alone)], tmp_path)
    run_cli([*arguments, "--workers", "2", "--out", str(side_by_side)], tmp_path)
    assert _records(side_by_side) == _records(alone)
    assert len(_records(alone)) == 2


@pytest.mark.slow
def test_a_soak_repeats_each_run_in_one_process_and_resumes(tmp_path: Path) -> None:
    from planner.cli import main

    out = tmp_path / "soak.jsonl"
    arguments = ["bench", "run", str(ONE_PUSH), "--seeds", "1", "--repeat", "2", "--json",
                 "--executor", "hand", "--perception", "oracle", "--out", str(out)]
    assert main(arguments) == 0
    lines = [json.loads(line) for line in out.read_text().splitlines()]
    assert [line["repeat"] for line in lines] == [0, 1]
    assert len({line["process"]["pid"] for line in lines}) == 1
    first, again = ({k: v for k, v in line.items() if k not in _TIMINGS | {"repeat"}}
                    for line in lines)
    assert first == again  # the same run twice
    assert main(arguments) == 0  # resumed: nothing left to run
    assert len(out.read_text().splitlines()) == 2


def test_a_soak_runs_in_one_process(capsys) -> None:
    from planner.cli import main

    assert main(["bench", "run", str(ONE_PUSH), "--repeat", "3", "--workers", "2"]) == 2
    assert "--workers 1" in capsys.readouterr().err


def test_workers_must_be_positive(capsys) -> None:
    from planner.cli import main

    with pytest.raises(SystemExit) as stopped:
        main(["bench", "run", str(ONE_PUSH), "--workers", "0"])
    assert stopped.value.code == 2
    assert "--workers" in capsys.readouterr().err


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="prctl is Linux's")
def test_workers_end_when_the_bench_is_killed(tmp_path: Path) -> None:
    """A killed parent leaves no worker running its runs on."""
    script = tmp_path / "parent.py"
    script.write_text(
        "import multiprocessing, os, time\n"
        "from concurrent.futures import ProcessPoolExecutor\n"
        "from planner.execution.run_pool import _share_cpus\n"
        "if __name__ == '__main__':\n"
        "    pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context('spawn'),\n"
        "                               initializer=_share_cpus, initargs=(1,))\n"
        "    print(pool.submit(os.getpid).result(), flush=True)\n"
        "    pool.submit(time.sleep, 60)\n"
        "    time.sleep(60)\n")
    parent = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE,
                              text=True, cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)})
    worker = int(parent.stdout.readline())
    parent.kill()
    parent.wait()
    for _ in range(100):
        if not _alive(worker):
            break
        time.sleep(0.05)
    assert not _alive(worker)


def _alive(pid: int) -> bool:
    """Whether `pid` runs (a zombie, reaped by nobody yet, has ended)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(") ")[1][0] != "Z"
    except (FileNotFoundError, IndexError):
        return False


def test_missing_weights_are_refused_before_any_run(tmp_path, capsys) -> None:
    from planner.cli import main

    out = tmp_path / "runs.jsonl"
    missing = tmp_path / "none.pt"
    assert main(["bench", "run", str(ONE_PUSH), "--model", str(missing), "--out", str(out)]) == 2
    assert str(missing) in capsys.readouterr().err and not out.exists()
