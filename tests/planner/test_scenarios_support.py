"""Every shipped scenario is stable at rest and has the support its comment describes."""

import json
from pathlib import Path

import pytest

from planner.cli import main
from planner.scenario.loading import SCENARIOS_DIR

DIRECT = {
    "default": {("table", "large_box"), ("table", "small_box"), ("table", "sponge")},
    "coffee-filters-top-down": {
        ("table", "base_box"), ("base_box", "container"), ("container", "coffee_filters"),
        ("coffee_filters", "container"),
    },
    "coffee-filters-no-support": {
        ("table", "base_box"), ("base_box", "container"), ("container", "coffee_filters"),
    },
    "experiments/coffee-filters-hidden-mass": {
        ("table", "base_box"), ("base_box", "container"), ("container", "coffee_filters"),
    },
    "experiments/hidden-supporters": {
        ("table", "wall"), ("table", "hidden"), ("table", "pillar"), ("hidden", "plank"),
        ("pillar", "plank"),
    },
    "cereal-push-top-down": {
        ("table", "cereal_box"), ("cereal_box", "tray"), ("tray", "small_box"),
        ("small_box", "tray"),
    },
    "cereal-push-supported": {
        ("table", "cereal_box"), ("cereal_box", "tray"), ("tray", "small_box"),
    },
    "chips-can": {
        ("table", "cracker_box"), ("cracker_box", "sugar_box"), ("sugar_box", "chips_can"),
        ("chips_can", "sugar_box"),
    },
    "clear-table": {
        ("table", "base_box"), ("table", "can"), ("base_box", "left_block"),
        ("base_box", "right_block"), ("left_block", "board"), ("right_block", "board"),
        ("board", "cup"),
    },
}


def test_every_scenario_has_expected_edges() -> None:
    # the random tasks (`stacktamp datagen tasks`) are checked in test_task_generator.py
    shipped = {path.relative_to(SCENARIOS_DIR).with_suffix("").as_posix()
               for path in SCENARIOS_DIR.rglob("*.yaml") if "random-tasks" not in path.parts}
    assert shipped == set(DIRECT)


@pytest.mark.parametrize("name", sorted(DIRECT))
def test_support_truth_cli_on_scenario(name: str, capsys: pytest.CaptureFixture) -> None:
    assert main(["support-truth", str(SCENARIOS_DIR / f"{name}.yaml"), "--json"]) == 0
    document = json.loads(capsys.readouterr().out)
    direct = {(e["supporter"], e["supported"]) for e in document["support"]
              if e.get("direct", True)}
    assert direct == DIRECT[name]
    assert set(document["order"]) == set(document["objects"]) - {"table"}


def test_show_writes_a_picture(tmp_path: Path) -> None:
    output = tmp_path / "scene.png"
    assert main(["show", str(SCENARIOS_DIR / "default.yaml"), "-o", str(output)]) == 0
    assert output.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_demo_prints_summary_and_writes_picture(tmp_path: Path,
                                                capsys: pytest.CaptureFixture) -> None:
    assert main(["demo", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "large_box" in out and "support relations" in out
    assert (tmp_path / "scene.png").stat().st_size > 10_000


def test_show_with_robot_renders_from_the_side(tmp_path: Path) -> None:
    output = tmp_path / "robot.png"
    assert main(["show", str(SCENARIOS_DIR / "chips-can.yaml"), "--robot", "-o",
                 str(output)]) == 0
    assert output.stat().st_size > 10_000


def test_show_unknown_camera_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["show", str(SCENARIOS_DIR / "default.yaml"), "--camera", "nope", "-o",
                 str(tmp_path / "x.png")]) == 2
    assert "--camera" in capsys.readouterr().err
