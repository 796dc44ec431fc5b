"""Each refined action counted once, however many episodes kept it: times and judgements."""

from types import SimpleNamespace as Record

from planner.reporting.refined_attempts import refinement_times_s


def _refined(*attempts):
    return [Record(attempt=a) for a in attempts]


def test_an_attempt_kept_by_later_episodes_counts_once_and_failures_count() -> None:
    first, second, failed, again = (Record(time_s=t) for t in (1.0, 2.0, 7.0, 3.0))
    # episode 1 refines action 1 and fails at action 2; episode 2 keeps action 1
    episodes = (Record(refinement=Record(actions=_refined(first), failing_attempt=failed)),
                Record(refinement=Record(actions=_refined(first, second),
                                         failing_attempt=None)))
    task = Record(episodes=episodes, refinement=episodes[-1].refinement)
    later = Record(episodes=(Record(refinement=Record(actions=_refined(second, again),
                                                      failing_attempt=None)),),
                   refinement=None)
    assert refinement_times_s([task]) == [1.0, 7.0, 2.0]
    assert refinement_times_s([task, later]) == [1.0, 7.0, 2.0, 3.0]


def test_a_task_without_episodes_falls_back_to_its_refinement() -> None:
    only = Record(time_s=0.5)
    task = Record(episodes=(), refinement=Record(actions=_refined(only),
                                                 failing_attempt=None))
    assert refinement_times_s([task]) == [0.5]


def test_candidates_judged_counts_each_attempt_once_and_the_checks() -> None:
    from planner.reporting.refined_attempts import candidates_judged

    search = Record(first_strokes=5, continuations=40, checked=3)
    checked = Record(time_s=1.0, evaluations=(1,) * 256, checked=8, stroke_search=None)
    physics = Record(time_s=2.0, evaluations=(1,) * 256, checked=256, stroke_search=search)
    episodes = (Record(refinement=Record(actions=_refined(checked), failing_attempt=physics)),
                Record(refinement=Record(actions=_refined(checked), failing_attempt=None)))
    task = Record(episodes=episodes, refinement=episodes[-1].refinement)
    assert candidates_judged([task], "learned") == {
        "effects_model": "learned", "attempts": 2, "predicted": 512 + 40,
        "checked_in_mujoco": 8 + 256 + 3, "attempts_judged_by_mujoco": 1}
    assert candidates_judged([task], "simulated")["attempts_judged_by_mujoco"] == 2
