"""Fuzzed push JSONL files through `stacktamp simulate` and `stacktamp predict`: results, or
exit status 2 naming the line and field, never a traceback (issue 23)."""

import json
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from planner.cli import main
from tests.fuzzing import Outcomes, mutated_text, mutated_tree, slow

LINES = [
    {"objects": [{"name": "a", "shape": "box", "size": [0.1, 0.1, 0.1], "pos": [0.6, 0.0, 0.9],
                  "quat": [1, 0, 0, 0], "mass": 0.3},
                 {"name": "b", "shape": "cylinder", "size": [0.04, 0.12], "pos": [0.75, 0.0, 0.91],
                  "yaw": 0.4, "mass": 0.2, "friction": 0.7, "com_offset": [0.0, 0.0, -0.02]}],
     "push": {"direction": [1, 0, 0], "end": [0.66, 0.0, 0.9]}},
    {"objects": [{"name": "s", "shape": "sphere", "size": [0.05], "pos": [0.6, 0.2, 0.9],
                  "mass": 0.1}],
     "push": {"direction": [0, 1, 0], "end": [0.6, 0.22, 0.9]}, "table": {"top_z": 0.85}},
]


def jsonl_files() -> st.SearchStrategy[str]:
    """One or two lines, each a mutated tree or a mutated text of a valid line."""
    def line(value: dict) -> st.SearchStrategy[str]:
        text = json.dumps(value)
        return mutated_tree(value).map(json.dumps) | mutated_text(text) | st.just(text)

    one = st.sampled_from(LINES).flatmap(line)
    return st.lists(one, min_size=1, max_size=2).map(lambda lines: "\n".join(lines) + "\n")


def _fuzz(tmp_path: Path, cases, commands: tuple[str, ...]) -> Outcomes:
    outcomes = Outcomes()
    pushes, results = tmp_path / "pushes.jsonl", tmp_path / "out.jsonl"

    @cases
    @given(jsonl_files())
    def check(text: str) -> None:
        pushes.write_text(text, encoding="utf-8")
        statuses = {main([command, str(pushes), "-o", str(results)]) for command in commands}
        assert statuses in ({0}, {2}), (statuses, text)  # both read the file the same way
        outcomes["accepted" if statuses == {0} else "refused"] += 1

    check()
    return outcomes


def test_fuzzed_pushes_simulate_predict_or_are_refused(tmp_path: Path) -> None:
    outcomes = _fuzz(tmp_path, slow(15), ("simulate", "predict"))
    assert outcomes["accepted"] and outcomes["refused"]


@pytest.mark.long
@pytest.mark.slow
def test_many_fuzzed_pushes_simulate_predict_or_are_refused(tmp_path: Path, capsys) -> None:
    outcomes = _fuzz(tmp_path, slow(2000), ("simulate", "predict"))
    with capsys.disabled():
        outcomes.report("2000 fuzzed push JSONL files (simulate and predict)")
    assert outcomes["accepted"] and outcomes["refused"]

