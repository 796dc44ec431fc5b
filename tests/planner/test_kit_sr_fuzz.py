"""Fuzzed KIT-SR folders through `stacktamp eval support --kit-sr`: a report, or exit status
2 naming the file, never a traceback (issue 23)."""

import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from perception.fitting.synthetic import visible_surface_points
from perception.pcd import write_pcd
from perception.pose import Pose
from perception.primitives import Box
from perception.rotations import quat_from_yaw
from planner.cli import main
from tests.fuzzing import Outcomes, mutated_text, slow


def _scene(folder: Path, binary: bool) -> None:
    """A table (label 0) and a box on it (1), in millimetres as KIT-SR stores them."""
    rng = np.random.default_rng(0)
    grid = np.stack(np.meshgrid(np.linspace(0.5, 0.9, 20), np.linspace(-0.3, 0.3, 25)),
                    axis=-1).reshape(-1, 2)
    table = np.column_stack([grid, np.full(len(grid), 0.85)])
    box, pose = Box((0.16, 0.12, 0.10)), Pose(np.array([0.70, 0.0, 0.90]), quat_from_yaw(0.3))
    points, _ = visible_surface_points(box, pose, np.array([0.1, 0.0, 1.55]), 300, rng,
                                       noise_std_m=0.001)
    folder.mkdir(parents=True)
    write_pcd(folder / "labeled.pcd", 1000.0 * np.vstack([table, points]),
              labels=np.concatenate([np.zeros(len(table)), np.ones(len(points))]).astype(int),
              binary=binary)
    (folder / "support.csv").write_text("source,target\n0,1\n")


def _header_and_data(raw: bytes) -> tuple[str, bytes]:
    """The text up to the DATA line (all of an ascii file: its rows are text too)."""
    end = raw.find(b"\n", raw.find(b"DATA")) + 1
    if b"DATA binary" not in raw or end <= 0:
        return raw.decode("utf-8", "replace"), b""
    return raw[:end].decode("utf-8", "replace"), raw[end:]


@st.composite
def mutation(draw: st.DrawFn) -> tuple[str, str, object]:
    """(file, kind, argument): what to break in the scene folder."""
    target = draw(st.sampled_from(["labeled.pcd", "support.csv", "folder"]))
    kind = draw(st.sampled_from(["text", "text", "truncate", "remove", "bytes"]))
    return target, kind, draw(st.integers(0, 2**31))


def _apply(folder: Path, change: tuple[str, str, int], draw_text) -> None:
    target, kind, number = change
    if target == "folder":
        if kind == "remove":
            shutil.rmtree(folder)
        else:
            (folder.parent / f"{number % 100:02d}").mkdir(exist_ok=True)
            (folder.parent / f"{number % 100:02d}" / "support.csv").write_text("source,target\n")
        return
    path = folder / target
    if not path.is_file():
        return
    raw = path.read_bytes()
    if kind == "remove":
        path.unlink()
    elif kind == "truncate":
        path.write_bytes(raw[: number % (len(raw) + 1)])
    elif kind == "bytes":
        data = bytearray(raw or b"\0")
        for shift in range(1 + number % 8):
            data[(number * 7919 + shift * 104729) % len(data)] = (number >> shift) & 0xFF
        path.write_bytes(bytes(data))
    elif target == "labeled.pcd":
        header, data = _header_and_data(raw)
        path.write_bytes(draw_text(mutated_text(header)).encode("utf-8", "replace") + data)
    else:
        text = raw.decode("utf-8", "replace")
        path.write_text(draw_text(mutated_text(text)), encoding="utf-8")


def _fuzz(tmp_path: Path, cases, capsys) -> Outcomes:
    outcomes = Outcomes()
    clean = {binary: tmp_path / f"clean-{binary}" / "20" for binary in (False, True)}
    for binary, folder in clean.items():
        _scene(folder, binary)
    root = tmp_path / "kit"

    @cases
    @given(st.booleans(), st.lists(mutation(), max_size=3), st.data())
    def check(binary: bool, changes: list, data: st.DataObject) -> None:
        shutil.rmtree(root, ignore_errors=True)
        shutil.copytree(clean[binary].parent, root)
        for change in changes:
            if (root / "20").is_dir():
                _apply(root / "20", change, data.draw)
        status = main(["eval", "support", "--kit-sr", str(root), "--strategies", "a10n",
                       "--samples", "5", "--json"])
        capsys.readouterr()
        assert status in (0, 2), changes
        outcomes["accepted" if status == 0 else "refused"] += 1

    check()
    return outcomes


def test_fuzzed_kit_sr_folders_evaluate_or_are_refused(tmp_path: Path, capsys) -> None:
    outcomes = _fuzz(tmp_path, slow(8), capsys)
    assert sum(outcomes.values()) >= 8


@pytest.mark.long
@pytest.mark.slow
def test_many_fuzzed_kit_sr_folders_evaluate_or_are_refused(tmp_path: Path, capsys) -> None:
    outcomes = _fuzz(tmp_path, slow(200), capsys)
    with capsys.disabled():
        outcomes.report("200 fuzzed KIT-SR folders")
    assert outcomes["accepted"] and outcomes["refused"]
