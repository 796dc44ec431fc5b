"""Fuzzed scenario files: the loader and `stacktamp support-truth` accept a file or refuse it
with an InputError (exit status 2), never a traceback or a hang (issue 23)."""

from pathlib import Path

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from planner.cli import main
from planner.scenario.loading import SCENARIOS_DIR, load_scenario
from tests.fuzzing import (
    FAST,
    FUZZ_CASES,
    Outcomes,
    floats,
    mutated_text,
    mutated_tree,
    slow,
)

ONE_PUSH = Path(__file__).parent / "scenarios" / "one-push.yaml"
# one of the 50 random tasks stands for them all: they are alike, and the hand-made files
# should not be outnumbered as seeds of the mutations
SHIPPED = sorted(path for path in SCENARIOS_DIR.rglob("*.yaml")
                 if "random-tasks" not in path.parts or path.name == "task-000.yaml") + [ONE_PUSH]
TEXTS = [path.read_text(encoding="utf-8") for path in SHIPPED]
TREES = [yaml.safe_load(text) for text in TEXTS]
GOALS = ["(on-side {a} {b} right)", "(and (on-side {a} {b} left) (not (on {b} {a})))",
         "(on {a} {b})", "(lifted {a})", "(on-side {a})", "(zap {a} {b})", "(on-side {a} {b}",
         "(forall (?x) (on ?x {a}))"]


@st.composite
def scenario_documents(draw: st.DrawFn) -> dict:
    """Scenario trees from scratch: plausible fields, sometimes out of range."""
    number = floats(-0.2, 1.5) | st.sampled_from([0.0, 1e-9, 5.0, 1e6])
    objects = []
    for index in range(draw(st.integers(1, 4))):
        shape = draw(st.sampled_from(["box", "cylinder", "sphere"]))
        item = {"name": f"o{index}", "shape": shape,
                "size": draw(st.lists(floats(0.0, 0.4) | number, min_size=1, max_size=3)),
                "pos": [draw(floats(0.2, 1.3)), draw(floats(-0.7, 0.7))]
                + draw(st.lists(floats(0.8, 1.5), max_size=1)),
                "mass": draw(floats(0.01, 2.0) | number)}
        if draw(st.booleans()):
            item["yaw"] = draw(floats(-4, 4) | number)
        if draw(st.booleans()):
            item["quat"] = draw(st.lists(floats(-1.0, 1.0), min_size=4, max_size=4))
        if draw(st.booleans()):
            item["com_offset"] = draw(st.lists(floats(-0.1, 0.1), min_size=3, max_size=3))
        objects.append(item)
    names = [o["name"] for o in objects] + ["table", "ghost"]
    goal = draw(st.sampled_from(GOALS)).format(a=draw(st.sampled_from(names)),
                                                b=draw(st.sampled_from(names)))
    return {"name": "generated", "seed": draw(st.integers(0, 10)),
            "table": {"size": [draw(floats(0.2, 3.0)), draw(floats(0.2, 3.0)),
                               draw(floats(0.0, 1.0))],
                      "top_z": draw(floats(0.0, 1.5)), "pos": [0.75, 0.0]},
            "objects": objects,
            "perception": {"mode": "ground_truth", "noise": "none", "support_samples": 10},
            "task": {"domain": draw(st.sampled_from(["push-planning", "robot-actions", "x"])),
                     "goal": goal}}


def scenario_files() -> st.SearchStrategy[str]:
    """Generated documents, mutated trees and mutated texts of the shipped scenarios."""
    trees = st.sampled_from(TREES).flatmap(mutated_tree) | scenario_documents()
    dumped = trees.map(lambda tree: yaml.safe_dump(tree, sort_keys=False))
    return dumped | st.sampled_from(TEXTS).flatmap(mutated_text)


def _fuzz_loader(tmp_path: Path, cases) -> Outcomes:
    outcomes = Outcomes()
    path = tmp_path / "fuzzed.yaml"

    @cases
    @given(scenario_files())
    def check(text: str) -> None:
        path.write_text(text, encoding="utf-8")
        outcomes.run(lambda: load_scenario(path), names=f"{path}")

    check()
    return outcomes


def test_fuzzed_scenarios_load_or_are_refused(tmp_path: Path) -> None:
    outcomes = _fuzz_loader(tmp_path, FAST)
    assert outcomes["accepted"] and outcomes["refused"]


@pytest.mark.long
@pytest.mark.slow
def test_many_fuzzed_scenarios_load_or_are_refused(tmp_path: Path, capsys) -> None:
    outcomes = _fuzz_loader(tmp_path, slow())
    with capsys.disabled():
        outcomes.report(f"{FUZZ_CASES} fuzzed scenario files")
    assert outcomes["accepted"] and outcomes["refused"]


def _fuzz_support_truth(tmp_path: Path, cases) -> Outcomes:
    outcomes = Outcomes()
    path = tmp_path / "fuzzed.yaml"
    tree = yaml.safe_load(ONE_PUSH.read_text(encoding="utf-8"))

    @cases
    @given(mutated_tree(tree, max_mutations=1))
    def check(mutated: object) -> None:
        path.write_text(yaml.safe_dump(mutated), encoding="utf-8")
        status = main(["support-truth", str(path), "--json"])
        assert status in (0, 2)
        outcomes["accepted" if status == 0 else "refused"] += 1

    check()
    return outcomes


def test_support_truth_on_fuzzed_scenarios_exits_0_or_2(tmp_path: Path, capsys) -> None:
    outcomes = _fuzz_support_truth(tmp_path, slow(4))
    assert sum(outcomes.values()) == 4


@pytest.mark.long
@pytest.mark.slow
def test_support_truth_on_many_fuzzed_scenarios_exits_0_or_2(tmp_path: Path, capsys) -> None:
    outcomes = _fuzz_support_truth(tmp_path, slow(100))
    with capsys.disabled():
        outcomes.report("100 fuzzed scenarios through support-truth")
