"""Fuzzed PDDL problems through `stacktamp plan`: solved, no plan, or refused with exit
status 2 (malformed s-expressions, unknown predicates, wrong arity), never a traceback."""

from pathlib import Path

import pyparsing
import pytest
from hypothesis import given
from hypothesis import strategies as st

from planner.cli import main
from tests.fuzzing import Outcomes, mutated_text, slow

BENCHMARKS = Path(__file__).parent / "pddl-benchmarks"
PAIRS = [(path.parent / "domain.pddl", path)
         for path in sorted(BENCHMARKS.glob("*/task*.pddl"))
         if len(path.read_text(encoding="utf-8")) < 4000]  # small ones: planning stays quick
WORDS = ["on", "clear", "zap", "?x", "a", "b", "nowhere", ":init", ":goal", "and", "not", "-",
         "block", "(", ")", "", "0", "forall", ":objects", "define"]


def _lists(tree, prefix=()):
    """Key paths of every list in a parsed s-expression."""
    found = [prefix] if isinstance(tree, list) else []
    if isinstance(tree, list):
        for index, item in enumerate(tree):
            found += _lists(item, (*prefix, index))
    return found



def _uncommented(text: str) -> str:
    return " ".join(line.split(";", 1)[0] for line in text.splitlines())


def render(tree) -> str:
    return tree if isinstance(tree, str) else "(" + " ".join(render(t) for t in tree) + ")"


@st.composite
def mutated_sexpr(draw: st.DrawFn, text: str) -> str:
    """The problem with atoms renamed, dropped, duplicated or added (unknown predicates,
    wrong arity, unknown objects), written back as text."""
    tree = pyparsing.nested_expr().parse_string(_uncommented(text)).as_list()[0]
    for _ in range(draw(st.integers(0, 3))):  # none: the problem rewritten, still valid
        path = draw(st.sampled_from(_lists(tree)))
        node = tree
        for part in path:
            node = node[part]
        kind = draw(st.sampled_from(["rename", "drop", "duplicate", "add", "empty"]))
        index = draw(st.integers(0, max(len(node) - 1, 0)))
        if kind == "rename" and node:
            node[index] = draw(st.sampled_from(WORDS))
        elif kind == "drop" and node:
            del node[index]
        elif kind == "duplicate" and node:
            node.insert(index, node[index])
        elif kind == "add":
            node.insert(index, draw(st.sampled_from(WORDS)))
        else:
            node.insert(index, [])
    return render(tree)


def problems() -> st.SearchStrategy[tuple[Path, str]]:
    def variants(pair: tuple[Path, Path]) -> st.SearchStrategy[tuple[Path, str]]:
        text = pair[1].read_text(encoding="utf-8")
        return st.tuples(st.just(pair[0]), mutated_sexpr(text) | mutated_text(text))

    return st.sampled_from(PAIRS).flatmap(variants)


def _fuzz(tmp_path: Path, cases, capsys) -> Outcomes:
    outcomes = Outcomes()
    path = tmp_path / "problem.pddl"

    @cases
    @given(problems())
    def check(case: tuple[Path, str]) -> None:
        domain, text = case
        path.write_text(text, encoding="utf-8")
        status = main(["plan", str(domain), str(path), "--timeout-s", "5"])
        capsys.readouterr()
        assert status in (0, 2, 3), text  # 1 would be the engine failing on what it accepted
        outcomes["refused" if status == 2 else "accepted"] += 1

    check()
    return outcomes


def test_fuzzed_problems_plan_or_are_refused(tmp_path: Path, capsys) -> None:
    outcomes = _fuzz(tmp_path, slow(10), capsys)  # planning takes 0.2-0.5 s per problem
    assert outcomes["accepted"] and outcomes["refused"]


@pytest.mark.long
@pytest.mark.slow
def test_many_fuzzed_problems_plan_or_are_refused(tmp_path: Path, capsys) -> None:
    outcomes = _fuzz(tmp_path, slow(2000), capsys)
    with capsys.disabled():
        outcomes.report("2000 fuzzed PDDL problems")
    assert outcomes["accepted"] and outcomes["refused"]
