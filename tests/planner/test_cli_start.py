"""The command line starts without the heavy libraries, and its help and errors speak plainly."""

import argparse
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from planner.cli import COMMANDS, build_parser, command_named, default_gl_backend, main
from planner.scenario.loading import SCENARIOS_DIR

HEAVY = ("torch", "mujoco", "open3d", "unified_planning")


def _imported_after(code: str) -> set[str]:
    """The HEAVY libraries a fresh interpreter has imported after running `code`."""
    probe = (f"import sys\n{code}\nimport json\n"
             f"print(json.dumps([m for m in {list(HEAVY)!r} if m in sys.modules]))")
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                            check=True)
    return set(json.loads(result.stdout.splitlines()[-1]))


def test_the_top_level_help_imports_no_heavy_library() -> None:
    assert _imported_after("import planner.cli") == set()
    assert _imported_after("from planner.cli import build_parser\nbuild_parser([])") == set()
    assert _imported_after("from planner.cli import main\ntry:\n    main(['--help'])\n"
                           "except SystemExit:\n    pass") == set()


def test_production_code_needs_no_test_only_dependency() -> None:
    """Pinocchio, open3d and torch-geometric are dev extras (docs/DESIGN.md §1.1): the run,
    refinement, prediction and evaluations import none of them."""
    probe = ("import sys\nimport planner.execution.executive, planner.commands.bench\n"
             "import planner.evaluation.support_benchmark\n"
             "import planner.evaluation.perception_benchmark\n"
             "import prediction.push.predictor, prediction.push.training, prediction.bag.model\n"
             "print([m for m in ('pinocchio', 'open3d', 'torch_geometric') if m in sys.modules])")
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                            check=True)
    assert result.stdout.strip().splitlines()[-1] == "[]"


def test_no_command_imports_torch_to_build_its_parser() -> None:
    """`stacktamp COMMAND --help` for every command: torch only once a command runs."""
    assert "torch" not in _imported_after("from planner.cli import build_parser\nbuild_parser()")


def test_the_listed_help_is_each_commands_own() -> None:
    subparsers = next(a for a in build_parser()._actions
                      if isinstance(a, argparse._SubParsersAction))
    assert {a.dest: a.help for a in subparsers._choices_actions} == {
        name: help_line for name, (_, help_line) in COMMANDS.items()}


def _help_texts(parser: argparse.ArgumentParser) -> list[str]:
    texts = [parser.description or ""]
    for action in parser._actions:
        texts.append(str(action.help or ""))
        if isinstance(action, argparse._SubParsersAction):
            texts += [str(a.help or "") for a in action._choices_actions]
            for sub in action.choices.values():
                texts += _help_texts(sub)
    return texts


def test_help_speaks_of_the_project_not_of_issues() -> None:
    texts = _help_texts(build_parser())
    assert len(texts) > 100  # every command and sub-command was walked
    assert [t for t in texts if re.search(r"\bissues?\b", t, re.IGNORECASE)] == []


@pytest.mark.parametrize("argv, command", [
    (["run", "--seed", "3"], "run"), (["--debug", "eval", "perception"], "eval"),
    (["--help"], None), ([], None),
])
def test_the_command_is_the_first_word_that_is_not_an_option(argv, command) -> None:
    assert command_named(argv) == command


def test_an_unknown_command_is_refused_with_the_list_of_commands(
        capsys: pytest.CaptureFixture) -> None:
    with pytest.raises(SystemExit) as stopped:
        main(["rnu"])
    assert stopped.value.code == 2
    assert "invalid choice: 'rnu'" in capsys.readouterr().err


@pytest.mark.parametrize("environ, platform, backend", [
    ({}, "linux", "egl"),
    ({"DISPLAY": ":0"}, "linux", None),
    ({"WAYLAND_DISPLAY": "wayland-0"}, "linux", None),
    ({"MUJOCO_GL": "osmesa"}, "linux", None),
    ({}, "darwin", None),
])
def test_a_headless_linux_machine_renders_with_egl(environ, platform, backend) -> None:
    assert default_gl_backend(environ, platform) == backend


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="EGL is the Linux default")
def test_a_picture_renders_without_a_display_and_without_mujoco_gl(tmp_path: Path) -> None:
    environ = {k: v for k, v in os.environ.items()
               if k not in ("MUJOCO_GL", "DISPLAY", "WAYLAND_DISPLAY")}
    result = subprocess.run(
        [sys.executable, "-m", "planner.cli", "show", str(SCENARIOS_DIR / "default.yaml"),
         "-o", str(tmp_path / "scene.png"), "--width", "64", "--height", "48"],
        capture_output=True, text=True, env=environ)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "scene.png").stat().st_size > 0


def _failing_run(args: argparse.Namespace) -> int:
    raise ZeroDivisionError("a bug")


@pytest.mark.parametrize("debug", [False, True])
def test_an_internal_error_is_one_line_and_its_traceback_is_behind_debug(
        debug: bool, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture) -> None:
    import planner.commands.predict

    monkeypatch.setattr(planner.commands.predict, "run", _failing_run)
    assert main([*(["--debug"] if debug else []), "predict", "pushes.jsonl"]) == 1
    err = capsys.readouterr().err
    assert "stacktamp: internal error: ZeroDivisionError: a bug" in err
    assert ("Traceback" in err) is debug
    if not debug:
        assert len(err.splitlines()) == 1
        assert "stacktamp --debug predict pushes.jsonl" in err
