"""Scenario files: valid ones load; each kind of bad input gets its own clear message."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from perception.errors import InputError
from planner.cli import main
from planner.scenario.loading import SCENARIOS_DIR, load_scenario

VALID = """\
name: test
robot: armar6
table: {size: [1.2, 1.6, 0.04], top_z: 0.85, pos: [0.75, 0.0]}
objects:
  - name: a
    shape: box
    size: [0.1, 0.1, 0.1]
    pos: [0.6, 0.0]
    mass: 0.3
  - name: b
    shape: cylinder
    size: [0.04, 0.1]
    pos: [0.6, 0.3]
    mass: 0.2
task:
  domain: push-planning
  goal: "(on-side a b right)"
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "scene.yaml"
    path.write_text(text)
    return path


def error_of(tmp_path: Path, text: str) -> str:
    with pytest.raises(InputError) as caught:
        load_scenario(write(tmp_path, text))
    return str(caught.value)


def test_valid_scenario_places_objects_on_the_table(tmp_path: Path) -> None:
    scenario = load_scenario(write(tmp_path, VALID))
    a, b = scenario.scene.objects
    assert a.bottom_z_m == pytest.approx(0.85)
    assert b.bottom_z_m == pytest.approx(0.85)
    np.testing.assert_allclose(a.pose.position_m, [0.6, 0.0, 0.9])
    assert scenario.task is not None and scenario.task.domain_path.name == "push-planning.pddl"


@pytest.mark.parametrize("path", sorted(SCENARIOS_DIR.rglob("*.yaml")), ids=lambda p: p.name)
def test_every_shipped_scenario_loads(path: Path) -> None:
    scenario = load_scenario(path)
    assert scenario.scene.objects


@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [
        ("    mass: 0.3\n", "    mass: 0.3\n    colour: [1, 0, 0]\n",
         ["objects[0].colour", "unknown key 'colour'", "expected one of: name, shape"]),
        ("    mass: 0.3\n", "", ["objects[0]", "missing required key 'mass'"]),
        ("    mass: 0.3\n", "    mass: heavy\n", ["objects[0].mass", "'heavy'", "a number"]),
        ("shape: box", "shape: cube", ["objects[0].shape", "'cube'", "'box', 'cylinder'"]),
        ("[0.1, 0.1, 0.1]", "[0.1, -0.1, 0.1]", ["objects[0].size", "3 numbers in [0.002, 2]"]),
        ("[0.1, 0.1, 0.1]", "[0.1, 0.0, 0.1]", ["objects[0].size", "expected 3 numbers in"]),
        ("[0.04, 0.1]", "[0.04, 0.1, 0.3]", ["objects[1].size", "2 numbers in", "radius"]),
        ("    mass: 0.3\n", "    mass: 0\n", ["objects[0].mass", "found 0", ">= 0.001"]),
        ("    mass: 0.2\n", "    mass: -1.5\n", ["objects[1].mass", "found -1.5", ">= 0.001"]),
        ("name: b", "name: a", ["objects[1].name", "'a'", "objects[0] already uses", "unique"]),
        ("pos: [0.6, 0.3]", "pos: [0.62, 0.02]", ["objects[1].pos", "overlapping 'a'", "mm"]),
        ("pos: [0.6, 0.3]", "pos: [2.6, 0.3]", ["objects[1].pos", "off the table", "x in"]),
        ("(on-side a b right)", "(on-side a zebra right)",
         ["task.goal", "unknown object 'zebra'", "a, b"]),
        ("(on-side a b right)", "(on-side a b", ["task.goal", "unclosed"]),
        ("(on-side a b right)", "(stacked a b)", ["task.goal", "predicate 'stacked'",
                                                  "on-side"]),
        ("domain: push-planning", "domain: nowhere", ["task.domain", "'nowhere'",
                                                      "push-planning"]),
        ("robot: armar6", "robot: armar7", ["robot", "'armar7'", "'armar6'"]),
        ("top_z: 0.85", "top_z: -1", ["table.top_z", ">= 0.1"]),
        ("[0.1, 0.1, 0.1]", "[.nan, 0.1, 0.1]", ["objects[0].size[0]", "nan", "finite"]),
        ("mass: 0.3", "mass: .inf", ["objects[0].mass", "inf", "finite"]),
        ("[1.2, 1.6, 0.04]", "[1.2, 1.6, 004]", ["table.size[2]", "found 4", "thickness"]),
        ("[1.2, 1.6, 0.04], top_z: 0.85", "[1.2, 1.6, 0.08], top_z: 0.12",
         ["table.size[2]", "legs of 0.040", "top_z - 0.05"]),
        ("[1.2, 1.6, 0.04]", "[12000, 1.6, 0.04]", ["table.size[0]", "found 12000", "[0.3, 5]"]),
        ("pos: [0.6, 0.0]", "pos: [0.6, 0.0]\n    quat: [2, 0, 0, 0]",
         ["objects[0].quat", "<= 1.01"]),
        ("pos: [0.6, 0.0]", "pos: [0.6, 0.0]\n    quat: [0.5, 0, 0, 0]",
         ["objects[0].quat", "norm 0.5", "unit quaternion"]),
        ("mass: 0.3", "mass: 0.3\n    com_offset: [0, 0, 0.4]",
         ["objects[0].com_offset", "inside the object", "0.05"]),
        ("mass: 0.3", "mass: 0.3\n    color: [1, 0, 2]", ["objects[0].color[2]", "<= 1"]),
        ("mass: 0.3", "mass: 300", ["objects[0].mass", "found 300", "<= 100"]),
        ("pos: [0.6, 0.0]", "pos: [0.6, 0.0]\n    yaw: 45", ["objects[0].yaw", "<= 6.28"]),
        ("pos: [0.6, 0.0]", "pos: [0.6, 0.0, 9.0]", ["objects[0].pos", "above the table"]),
        ("size: [0.1, 0.1, 0.1]", "size: &s [0.1, 0.1, 0.1]",
         [":7: objects[0].size", "anchor &s", "aliases"]),
        ("objects:\n", "loop: &a [*a]\nobjects:\n", ["loop: found the anchor &a", "aliases"]),
        ("robot: armar6\n", "robot: armar6\nseed: -3\n", ["seed", "found -3", ">= 0"]),
    ],
    ids=[
        "unknown-key", "missing-key", "wrong-type", "unknown-shape", "negative-size",
        "zero-size", "size-count", "zero-mass", "negative-mass", "duplicate-name", "overlap",
        "off-table", "goal-unknown-object", "goal-syntax", "goal-unknown-predicate",
        "unknown-domain", "unknown-robot", "table-negative", "negative-seed", "nan-size",
        "infinite-mass", "table-4m-thick", "table-short-legs", "table-huge",
        "quat-entry", "quat-norm", "com-outside", "colour-range", "mass-huge", "yaw-degrees",
        "pos-high", "anchor", "self-alias",
    ],
)
def test_bad_input_names_file_key_and_expectation(
    tmp_path: Path, old: str, new: str, expected: list[str]
) -> None:
    assert old in VALID
    message = error_of(tmp_path, VALID.replace(old, new, 1))
    assert str(tmp_path / "scene.yaml") in message
    for fragment in expected:
        assert fragment in message, message


def test_error_points_at_the_line(tmp_path: Path) -> None:
    message = error_of(tmp_path, VALID.replace("mass: 0.2", "mass: -1"))
    line = VALID.splitlines().index("    mass: 0.2") + 1
    assert f"scene.yaml:{line}: objects[1].mass" in message


def test_yaml_syntax_error_gives_line(tmp_path: Path) -> None:
    message = error_of(tmp_path, VALID.replace("pos: [0.6, 0.0]", "pos: [0.6, 0.0"))
    assert "YAML syntax error" in message
    assert "scene.yaml:" in message


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="file not found"):
        load_scenario(tmp_path / "absent.yaml")


def test_stack_below_overlap_tolerance_is_accepted(tmp_path: Path) -> None:
    stacked = VALID.replace("pos: [0.6, 0.3]", "pos: [0.6, 0.0, 1.0005]")
    scenario = load_scenario(write(tmp_path, stacked))
    assert scenario.scene.objects[1].bottom_z_m == pytest.approx(0.9505)


def test_cli_exits_2_without_traceback(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    path = write(tmp_path, VALID.replace("shape: box", "shape: cube"))
    assert main(["support-truth", str(path)]) == 2
    err = capsys.readouterr().err
    assert "objects[0].shape" in err and "Traceback" not in err


def test_cli_subprocess_reports_missing_file(tmp_path: Path) -> None:
    result = subprocess.run(
        [sys.executable, "-m", "planner.cli", "show", str(tmp_path / "nope.yaml")],
        capture_output=True, text=True, timeout=120,
    )
    assert result.returncode == 2
    assert "file not found" in result.stderr and "Traceback" not in result.stderr


def test_perception_camera_pose(tmp_path: Path) -> None:
    camera_yaml = "perception:\n  camera: {eye: [0.2, 0.5, 1.5], target: [0.6, 0.0, 0.85]}\n"
    text = VALID.replace("task:", camera_yaml + "task:")
    camera = load_scenario(write(tmp_path, text)).perception.camera
    assert camera is not None and camera.eye_m == (0.2, 0.5, 1.5) and camera.fovy_deg == 45.0
    bad = text.replace("target: [0.6, 0.0, 0.85]", "target: [0.2, 0.5, 1.5]")
    assert "perception.camera.target" in error_of(tmp_path, bad)


def test_perceive_uses_the_scenario_camera(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    import json

    text = VALID.replace("task:", "perception:\n  camera: {eye: [0.1, 0.6, 1.5], target: [0.6, "
                         "0.1, 0.85]}\ntask:")
    assert main(["perceive", str(write(tmp_path, text)), "--noise", "none", "--json"]) == 0
    objects = json.loads(capsys.readouterr().out)["objects"]
    assert {o["id"] for o in objects} == {"a", "b"}


def test_clear_table_task_loads_with_robot_actions(tmp_path):
    from planner.scenario.loading import task_text

    scenario = load_scenario(SCENARIOS_DIR / "clear-table.yaml")
    assert scenario.task.clear_table and scenario.task.goal is None
    assert scenario.task.domain_path.name == "robot-actions.pddl"
    assert task_text(scenario) == "clear the table"


def test_clear_table_with_a_goal_is_rejected(tmp_path, capsys):
    text = (SCENARIOS_DIR / "clear-table.yaml").read_text(encoding="utf-8")
    path = tmp_path / "both.yaml"
    path.write_text(text.replace("task: {clear_table: true}",
                                 'task: {clear_table: true, goal: "(lifted cup)"}'),
                    encoding="utf-8")
    assert main(["show", str(path), "-o", str(tmp_path / "x.png")]) == 2
    assert "clear_table" in capsys.readouterr().err
