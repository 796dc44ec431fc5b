"""Same scenario, same seed, same run (issue 23): two `stacktamp run` processes write the same
report.json apart from wall times."""

import json
import re
from pathlib import Path

import pytest

from tests.interruption import run_cli

ONE_PUSH = Path(__file__).parent / "scenarios" / "one-push.yaml"


def without_timings(data: object) -> object:
    """The report with wall times left out: keys ending in `time_s` or `timings_s`, and the
    durations the decisions quote ("planned with pyperplan in 1.0 s")."""
    if isinstance(data, dict):
        return {k: without_timings(v) for k, v in data.items()
                if not (k.endswith("time_s") or k.endswith("timings_s"))}
    if isinstance(data, list):
        return [without_timings(v) for v in data]
    if isinstance(data, str):
        return re.sub(r"\b\d+(\.\d+)? s\b", "<time> s", data)
    return data


def _first_difference(a: object, b: object, path: str = "") -> str | None:
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            found = _first_difference(a.get(key), b.get(key), f"{path}.{key}")
            if found:
                return found
        return None
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return next((d for i, (x, y) in enumerate(zip(a, b, strict=True))
                     if (d := _first_difference(x, y, f"{path}[{i}]"))), None)
    return None if a == b else f"{path}: {str(a)[:200]} != {str(b)[:200]}"


@pytest.mark.long  # about a minute: `make test-long` (CI stays under 15 min)
def test_two_runs_with_the_same_seed_write_the_same_report(tmp_path: Path) -> None:
    reports = []
    for name in ("first", "second"):
        run_cli(["run", str(ONE_PUSH), "--seed", "3", "--out", str(tmp_path / name)], tmp_path,
                one_thread=False)  # the threads a user's run gets
        reports.append(json.loads((tmp_path / name / "report.json").read_text()))
    first, second = (without_timings(report) for report in reports)
    assert first["status"] == "succeeded" and first["decisions"]
    assert _first_difference(first, second) is None
