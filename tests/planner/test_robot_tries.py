"""The robot's alternatives to a push it cannot do (planner.execution.action_execution.robot_tries):
the best first, then spread over push directions, then by rank; after the valid ones, those
the checker left unsimulated."""

import dataclasses

import numpy as np

from perception.scene import Scene
from planner.execution.action_execution import _tries, robot_tries
from planner.execution.run_records import RunOptions
from planner.pddl.symbolic import GroundAction
from planner.refinement.push_sampling import sample_candidates
from planner.refinement.refinement_types import (
    ActionAttempt,
    CandidateEvaluation,
    RefinedAction,
    Rejection,
)
from tests.planner.test_refinement import TABLE, box

ACTION = GroundAction("push-to-side", ("red_box", "blue_box", "left"))


def ranked_with_yaws(yaws_deg: list[float]) -> list[CandidateEvaluation]:
    """Valid evaluations, best first, whose pushes point along `yaws_deg`."""
    scene = Scene(TABLE, (box("red_box", 0.72, 0.30, (0.08, 0.08, 0.06)),
                          box("blue_box", 0.72, -0.15, (0.08, 0.08, 0.06))))
    candidate = sample_candidates(ACTION, scene, {o.name: o.name for o in scene.objects},
                                  np.random.default_rng(0), 1)[0]
    out = []
    for k, yaw in enumerate(np.radians(yaws_deg)):
        push = dataclasses.replace(candidate.push, direction=(np.cos(yaw), np.sin(yaw), 0.0))
        out.append(CandidateEvaluation(dataclasses.replace(candidate, index=k, push=push),
                                       scene, None, "valid", 0.0, float(k)))
    return out


def test_the_best_comes_first_then_other_directions_then_the_rest_by_rank() -> None:
    ranked = ranked_with_yaws([0, 2, 4, 30, 6, -40, 178, -179])
    tries = robot_tries(ranked, 6, np.radians(20))
    assert [e.candidate.index for e in tries] == [0, 3, 5, 6, 1, 2]
    # 178° and -179° are 3° apart across the wrap: one direction
    assert [e.candidate.index for e in robot_tries(ranked, 5, np.radians(20))][3] == 6


def test_tries_are_distinct_bounded_and_a_subset_of_the_ranked() -> None:
    rng = np.random.default_rng(3)
    for _ in range(20):
        ranked = ranked_with_yaws(list(rng.uniform(-180, 180, size=rng.integers(1, 12))))
        count = int(rng.integers(1, 8))
        tries = robot_tries(ranked, count, np.radians(20))
        assert tries[0] is ranked[0]
        assert len(tries) == min(count, len(ranked))
        assert len({id(e) for e in tries}) == len(tries)
        assert all(any(e is r for r in ranked) for e in tries)
    assert robot_tries(ranked, 4, 0.0) == ranked[:4]  # no spread: the rank alone


def test_after_the_valid_pushes_the_robot_tries_those_the_checker_left_unsimulated() -> None:
    """Two valid, three the effect model found valid (unchecked, ranked by cost), two
    rejected: the valid first, then the unchecked cheapest first, within the count."""
    evaluations = ranked_with_yaws([0, 90, 180, -90, 45, 135, -45])
    verdicts = [None, None, Rejection.UNCHECKED, Rejection.EFFECTS, Rejection.UNCHECKED,
                Rejection.DISTURBS, Rejection.UNCHECKED]
    costs = [0.0, 1.0, 5.0, 0.5, 3.0, 0.1, 4.0]
    evaluations = tuple(dataclasses.replace(e, rejection=r, cost=c)
                        for e, r, c in zip(evaluations, verdicts, costs, strict=True))
    attempt = ActionAttempt(0, ACTION, "red_box", evaluations[0].predicted, evaluations,
                            (0, 1), 0.0, 0.0)
    refined = RefinedAction(0, ACTION, attempt, evaluations[0], 0)
    tries = _tries(refined, RunOptions(robot_alternatives=3))
    assert [e.candidate.index for e in tries] == [0, 1, 4, 6]
    assert [e.candidate.index for e in _tries(refined, RunOptions(robot_alternatives=1))] \
        == [0, 1]
    strokes = dataclasses.replace(refined, strokes=(evaluations[0], evaluations[1]))
    assert strokes.unchecked() == []
