"""Output paths are checked before any work, and a closed pipe ends a command quietly."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from planner.cli import main
from planner.scenario.loading import SCENARIOS_DIR

DEFAULT = str(SCENARIOS_DIR / "default.yaml")


@pytest.mark.parametrize("command", [
    ["run", DEFAULT, "--out", "{file}"],
    ["run", DEFAULT, "--out", "{broken}/report"],
    ["perceive", DEFAULT, "--save-pcd", "{folder}"],
    ["demo", DEFAULT, "--out", "{file}"],
    ["datagen", "support", "--out", "{file}/inside"],
    ["show", DEFAULT, "-o", "{file}/scene.png"],
    ["support", DEFAULT, "-o", "{folder}"],
    ["train", "push", "--data", "{folder}", "--out", "{folder}"],
])
def test_an_output_path_that_cannot_be_written_is_refused_at_once(
        command: list[str], tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    existing_file = tmp_path / "a-file"
    existing_file.write_text("keep me")
    broken_link = tmp_path / "a-link"
    broken_link.symlink_to(tmp_path / "nowhere")
    args = [part.format(file=existing_file, folder=tmp_path, broken=broken_link)
            for part in command]
    with pytest.raises(SystemExit) as stopped:
        main(args)
    assert stopped.value.code == 2
    err = capsys.readouterr().err
    assert "usage: stacktamp" in err  # refused by argparse: before any work is done
    assert ("existing file" in err or "is a folder" in err) and "Traceback" not in err
    assert not (tmp_path / "nowhere").exists()
    assert existing_file.read_text() == "keep me"


def test_a_reader_that_stops_early_gets_no_traceback() -> None:
    environment = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    process = subprocess.Popen(  # buffered stdout, as in a shell pipe: EPIPE on the flush
        [sys.executable, "-c", "import sys; from planner.cli import main; sys.exit(main())",
         "support-truth", str(SCENARIOS_DIR / "coffee-filters-top-down.yaml"), "--json"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=environment)
    process.stdout.close()  # as `| head` does once it has read enough
    err = process.stderr.read().decode()
    assert process.wait() == 1
    assert "Traceback" not in err and "BrokenPipeError" not in err


def test_a_bare_scenario_name_points_to_the_shipped_file(capsys: pytest.CaptureFixture) -> None:
    assert main(["support", "clear-table"]) == 2
    assert "the shipped scenario is scenarios/clear-table.yaml" in capsys.readouterr().err


def test_a_file_that_is_not_weights_gets_a_short_safe_message(
        tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    pushes = tmp_path / "pushes.jsonl"
    pushes.write_text("")
    assert main(["predict", str(pushes), "--model", DEFAULT]) == 2
    err = capsys.readouterr().err
    assert "not a push model file" in err and "weights_only" not in err
    assert main(["predict", str(pushes), "--model", str(tmp_path)]) == 2  # a folder
    assert "cannot read the model file" in capsys.readouterr().err


def test_default_output_paths_are_checked_too(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                              capsys: pytest.CaptureFixture) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "scene.png").mkdir()  # `show`'s default output, taken by a folder
    with pytest.raises(SystemExit) as stopped:
        main(["show", DEFAULT])
    assert stopped.value.code == 2 and "is a folder" in capsys.readouterr().err


def test_bench_refine_takes_several_scenarios_only_for_their_own_plans(
        capsys: pytest.CaptureFixture) -> None:
    assert main(["bench", "refine", DEFAULT, DEFAULT]) == 2
    assert "several only with --plan" in capsys.readouterr().err
    assert main(["bench", "refine", DEFAULT, "--plan", "--repeats", "0"]) == 2
    assert "--repeats" in capsys.readouterr().err
    assert main(["bench", "refine", DEFAULT, "--records", "r.jsonl"]) == 2
    assert "expected --plan as well" in capsys.readouterr().err
