"""The executive's replan budget: `planner.max_replans` replans in a row, the count started
again by an executed action whose effects held."""

import dataclasses
from types import SimpleNamespace

import pytest

from planner.execution.executive import _Run, _Stop
from planner.execution.run_records import ExecutionRecord, RunStatus


def _run_following(progress: list[bool], max_replans: int) -> tuple[SimpleNamespace, int]:
    """`_Run.pursue` over rounds whose one executed action's effects held or not, each
    round ending in a replan; the run and the rounds followed before it stopped."""
    # the executed actions stand in for `ExecutionRecord`s: their effects, as it has them
    assert "effects" in {field.name for field in dataclasses.fields(ExecutionRecord)}
    run = _Run.__new__(_Run)
    run.config = SimpleNamespace(max_replans=max_replans)
    run.replans = run.replans_in_a_row = 0
    run.executions, run.perceptions = [], ["the look"]
    rounds = iter(progress)
    followed = []

    def follow(task, perception):
        followed.append(task)
        achieved = next(rounds)
        run.executions.append(SimpleNamespace(effects=SimpleNamespace(achieved=achieved)))
        return None  # replan

    run.believed_done = lambda perception: False
    run.plan = lambda perception: SimpleNamespace(plan=("(push-to-side a b left)",))
    run.follow = follow
    run.replans_used_up = lambda: _Stop(RunStatus.EXECUTION_DIVERGED, "used up")
    with pytest.raises(_Stop):
        run.pursue("the look")
    return run, len(followed)


def test_replans_after_progress_do_not_use_up_the_budget() -> None:
    # three rounds that each got one action done, each then replanning once: with one
    # replan allowed in a row, the run stops at the first round without progress (its
    # replan is the second in a row); counted over the run it would stop at the second
    run, followed = _run_following([True, True, True, False, False], max_replans=1)
    assert followed == 4 and run.replans == 4


def test_replans_without_progress_stop_after_the_budget() -> None:
    for allowed in (0, 1, 3):
        run, followed = _run_following([False] * 10, max_replans=allowed)
        assert followed == allowed + 1 and run.replans == allowed + 1
