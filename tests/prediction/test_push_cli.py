"""`stacktamp simulate`: JSONL round trip and rejected inputs (exit 2, line and field named)."""

import json
from pathlib import Path

import pytest

from planner.cli import main

BOX = {"name": "a", "shape": "box", "size": [0.1, 0.1, 0.1], "pos": [0.6, 0.0, 0.9],
       "quat": [1, 0, 0, 0], "mass": 0.3}
PUSH = {"direction": [1, 0, 0], "end": [0.62, 0.0, 0.9]}


def write(path: Path, lines: list) -> Path:
    path.write_text("".join((line if isinstance(line, str) else json.dumps(line)) + "\n"
                            for line in lines))
    return path


def test_round_trip(tmp_path: Path) -> None:
    far = dict(BOX, name="far", pos=[0.6, 0.4, 0.9], yaw=0.5, size=[0.1, 0.1, 0.1])
    del far["quat"]
    pushes = write(tmp_path / "in.jsonl", [
        {"objects": [BOX], "push": PUSH},
        "",
        {"objects": [far, BOX], "push": PUSH, "table": {"top_z": 0.85}},
    ])
    assert main(["simulate", str(pushes), "-o", str(tmp_path / "out.jsonl")]) == 0
    lines = [json.loads(line) for line in (tmp_path / "out.jsonl").read_text().splitlines()]
    assert len(lines) == 2
    assert [o["name"] for o in lines[1]["objects"]] == ["far", "a"]
    for line in lines:
        for obj in line["objects"]:
            assert set(obj) == {"name", "pos", "quat"}
            assert len(obj["pos"]) == 3 and len(obj["quat"]) == 4
    assert lines[0]["objects"][0]["pos"][0] == pytest.approx(0.67, abs=0.01)
    assert lines[1]["objects"][0]["pos"] == pytest.approx([0.6, 0.4, 0.9], abs=2e-3)


def _bad(**changes: object) -> dict:
    line = {"objects": [dict(BOX)], "push": dict(PUSH)}
    for key, value in changes.items():
        if key.startswith("obj_"):
            line["objects"][0][key[4:]] = value
        elif key in ("direction", "end"):
            line["push"][key] = value
        else:
            line[key] = value
    return line


@pytest.mark.parametrize(("line", "field"), [
    (_bad(objects=[]), "objects"),
    (_bad(direction=[0, 0, 0]), "push.direction"),
    (_bad(direction=[0, 0, 1]), "push.direction"),
    ('{"objects": [], "push": ', "malformed JSON"),
    (_bad(obj_shape="cone"), "objects[0].shape"),
    (_bad(obj_size=[0.1, -0.1, 0.1]), "objects[0].size[1]"),
    (_bad(obj_mass=0), "objects[0].mass"),
    (_bad(end=[0.6, 0.0]), "push.end"),
    (_bad(obj_colour=[1, 0, 0]), "objects[0]"),
    (_bad(table={"top": 0.8}), "table"),
])
def test_bad_input_exits_2_naming_line_and_field(
    tmp_path: Path, capsys: pytest.CaptureFixture, line: object, field: str
) -> None:
    pushes = write(tmp_path / "in.jsonl", [{"objects": [BOX], "push": PUSH}, line])
    assert main(["simulate", str(pushes)]) == 2
    error = capsys.readouterr().err
    assert f"in.jsonl:2: {field}" in error


def test_nan_pose_is_rejected(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    pushes = tmp_path / "in.jsonl"
    pushes.write_text(json.dumps({"objects": [BOX], "push": PUSH}).replace("0.9]", "NaN]", 1))
    assert main(["simulate", str(pushes)]) == 2
    assert "in.jsonl:1: objects[0].pos[2]: expected a finite number" in capsys.readouterr().err


def test_missing_file_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["simulate", str(tmp_path / "none.jsonl")]) == 2
    assert "cannot read" in capsys.readouterr().err
