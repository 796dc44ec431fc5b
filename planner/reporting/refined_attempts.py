"""The attempts a run refined, each once: their times, and how often each effect model
judged their candidates (issue 20 item 4)."""

__all__ = ["candidates_judged", "refined_attempts", "refinement_times_s"]


def refined_attempts(tasks) -> list:
    """Each action attempt refined over `tasks` (`TaskRefinement`s in order), failed ones
    included; an attempt an episode kept from an earlier one appears once."""
    attempts, seen = [], set()
    for task in tasks:
        for r in [e.refinement for e in task.episodes] or [task.refinement]:
            if r is None:
                continue
            found = [a.attempt for a in r.actions if a.attempt is not None]
            if r.failing_attempt is not None:
                found.append(r.failing_attempt)
            # a replanned episode repeats the attempts of the prefix it kept
            attempts += [a for a in found if id(a) not in seen]
            seen |= {id(a) for a in found}
    return attempts


def refinement_times_s(tasks) -> list[float]:
    """The time of each of `refined_attempts(tasks)`."""
    return [a.time_s for a in refined_attempts(tasks)]


def candidates_judged(tasks, effects_model: str) -> dict[str, int]:
    """Over every attempt refined in `tasks` (`refined_attempts`): candidate pushes and
    further strokes the run's effect model predicted, those MuJoCo simulated to check
    them, and the attempts in which MuJoCo judged every candidate (the model's valid ones
    all failed its check, or it found none)."""
    attempts = refined_attempts(tasks)
    strokes = [a.stroke_search for a in attempts if a.stroke_search is not None]
    predicted = sum(len(a.evaluations) for a in attempts) + \
        sum(s.continuations for s in strokes)
    checked = sum(a.checked for a in attempts) + sum(s.checked for s in strokes)
    return {"effects_model": effects_model, "attempts": len(attempts),
            "predicted": predicted,
            "checked_in_mujoco": checked if effects_model == "learned" else 0,
            "attempts_judged_by_mujoco": sum(
                a.checked >= len(a.evaluations) > 0 for a in attempts)
            if effects_model == "learned" else len(attempts)}
