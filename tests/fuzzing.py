"""Hypothesis strategies that break valid inputs, for the input-hardening fuzz tests.

Two levels: the parsed tree (a value swapped for a wrong type, NaN, a huge or negative
number; a key removed or added) and the raw text (characters deleted, inserted, changed).
`FUZZ_CASES` sets the number of examples of the slow variants (10,000 by default).
"""

import copy
import functools
import math
import os
from collections import Counter
from collections.abc import Callable

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from perception.errors import InputError

FUZZ_CASES = int(os.environ.get("FUZZ_CASES", "10000"))

# derandomize: CI runs the same cases every time, so a failure there reproduces here.
FAST = settings(max_examples=25, deadline=None, derandomize=True, database=None,
                suppress_health_check=list(HealthCheck))


floats = functools.partial(st.floats, allow_subnormal=False)
"""Hypothesis's floats without subnormals: torch.set_flush_denormal(True), which predict and
train call, leaves none, and hypothesis then fails while drawing one."""


def slow(cases: int = FUZZ_CASES) -> settings:
    return settings(FAST, max_examples=cases)


ODD_VALUES = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, 0, -1, -0.5, 1e300, -1e300, 10**30, 4,
                     1e-300, True, None, "", "x", "nan", [], {}, [1, 2], {"a": 1},
                     [math.nan] * 3, [1e9] * 3, [0.1] * 7, "((", "(on-side a)"]),
    floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**40), max_value=10**40),
    st.text(max_size=12),
    st.lists(floats(allow_nan=True), max_size=5),
).map(copy.deepcopy)  # a later mutation may change a drawn list: never the shared original
"""Values that are wrong somewhere: wrong type, not finite, huge, negative, empty."""


def _paths(tree: object, prefix: tuple = ()) -> list[tuple]:
    """Every key path into `tree` (dicts and lists), the empty one included."""
    paths = [prefix]
    if isinstance(tree, dict):
        for key, value in tree.items():
            paths += _paths(value, (*prefix, key))
    elif isinstance(tree, list):
        for index, value in enumerate(tree):
            paths += _paths(value, (*prefix, index))
    return paths


def _at(tree: object, path: tuple) -> object:
    for part in path:
        tree = tree[part]
    return tree


@st.composite
def mutated_tree(draw: st.DrawFn, tree: object, max_mutations: int = 3) -> object:
    """`tree` with 1 to `max_mutations` values replaced, keys removed or extra keys added."""
    tree = copy.deepcopy(tree)
    for _ in range(draw(st.integers(1, max_mutations))):
        path = draw(st.sampled_from(_paths(tree)))
        kind = draw(st.sampled_from(["replace", "replace", "remove", "add", "scale"]))
        if not path:
            if kind == "replace":
                tree = draw(ODD_VALUES)
            continue
        parent, last = _at(tree, path[:-1]), path[-1]
        if kind == "remove":
            del parent[last]
        elif kind == "add" and isinstance(parent, dict):
            parent[draw(st.sampled_from(["extra", "colour", "Name", "size", "z"]))] = \
                draw(ODD_VALUES)
        elif kind == "add":
            parent.insert(last, draw(ODD_VALUES))
        elif kind == "scale" and isinstance(parent[last], int | float):
            parent[last] = parent[last] * draw(st.sampled_from([-1, 0, 1e-6, 10, 1e6, 1e308]))
        else:
            parent[last] = draw(ODD_VALUES)
    return tree


@st.composite
def mutated_text(draw: st.DrawFn, text: str, max_edits: int = 4) -> str:
    """`text` with 1 to `max_edits` characters deleted, inserted or changed."""
    alphabet = st.one_of(st.sampled_from(list(" \n\t:-[]{}(),&*!#|>'\"0123456789.e?%@`")),
                         st.characters(codec="utf-8"))
    for _ in range(draw(st.integers(1, max_edits))):
        at = draw(st.integers(0, len(text)))
        kind = draw(st.sampled_from(["delete", "insert", "change"]))
        if kind == "delete":
            text = text[:at] + text[at + draw(st.integers(1, 8)):]
        elif kind == "insert":
            text = text[:at] + draw(st.text(alphabet, min_size=1, max_size=4)) + text[at:]
        else:
            text = text[:at] + draw(alphabet) + text[at + 1:]
    return text


class Outcomes(Counter):
    """Counts of accepted and refused inputs; anything else is let through to fail the test."""

    def run(self, function: Callable[[], object], names: str = "") -> None:
        """Calls `function`; a refusal's message must start with `names` (the file)."""
        try:
            function()
        except InputError as error:
            assert str(error).startswith(names), str(error)
            self["refused"] += 1
        else:
            self["accepted"] += 1

    def report(self, what: str) -> str:
        line = f"{what}: {self['accepted']} accepted, {self['refused']} refused"
        print(line)
        return line
