"""Executing one refined action in the simulated world (`stacktamp run`, issue 7, item 5).

A push goes to the robot's push skill when a dry run of it in a world built from the
perceived scene reaches the whole trajectory and keeps the candidate valid, and nothing
topples in dry runs in scenes drawn from the perception's uncertainty
(`planner.drawn_scenes`): the chosen candidate, then the next-best. Else it goes to
the floating hand, unless the robot could reach a candidate that toppled something in a
drawn scene: then nothing is done (`ActionRefused`), and the executive forbids the action
there and replans. Lifts go to the grasp skill and the secured actions to Algorithm 5; a
lift whose grasp or arm motion cannot be found is refused the same way (the plan may take
the other hand, or hand a load over first). A hand-over gives the held object away. A
secured push none of whose candidates the skill can start stops the run (`RunStopped`)
with the skill's reason.
"""

import time

import numpy as np

from perception.scene import Scene
from perception.support_graph import SupportGraph
from planner.candidate_judging import judge_candidate
from planner.drawn_scenes import sampled_dry_runs
from planner.lift_refinement import SECURED_ACTIONS, UNSAMPLED_ACTIONS
from planner.refinement import RefinedAction, RefinementContext
from planner.run_records import (
    ActionRefused,
    PerceptionRecord,
    PushExecution,
    RunOptions,
    RunStatus,
)
from planner.run_records import RunStopped as _Stop
from planner.sim_world import SimWorld
from planner.symbolic import GroundAction


def execute_action(world: SimWorld, refined: RefinedAction, perception: PerceptionRecord,
                   drawn: tuple[Scene, ...], rest: tuple[GroundAction, ...],
                   context: RefinementContext, options: RunOptions) -> PushExecution:
    """Pushes with the robot when dry runs of its push skill, in the perceived scene and in
    the `drawn` scenes (`planner.drawn_scenes`), reach and keep the candidate valid (the
    chosen one, then the next-best); else with the floating hand."""
    perceived, support = perception.scene, perception.support
    if refined.action.name in UNSAMPLED_ACTIONS + SECURED_ACTIONS:
        return _execute_with_robot_hands(world, refined, perceived, support, options)
    t0 = time.perf_counter()
    if world.robot is not None:
        from robot.skills.push import PushStatus

        attempt = refined.attempt
        ranked = [attempt.evaluations[i] for i in attempt.ranked]
        start = ranked.index(refined.chosen)
        misses, fragile = [], []
        for evaluation in ranked[start:start + 1 + options.robot_alternatives]:
            number = f"#{evaluation.candidate.index}"
            outcome, dry_scene = world.dry_run(evaluation.candidate, perceived)
            if outcome.status is PushStatus.NO_TRAJECTORY:
                misses.append(f"{number}: no arm reaches the whole trajectory")
                continue
            dry = judge_candidate(evaluation.candidate, dry_scene, perceived,
                                  refined.action, rest, context, support)
            if not dry.valid:
                misses.append(f"{number}: in a dry run of the robot's push, "
                              f"{dry.detail}")
                continue
            tried = sampled_dry_runs(world, evaluation.candidate, perceived, drawn,
                                     refined.action, rest, context, support)
            if not tried.robust:
                fragile.append(number)
                misses.append(f"{number}: valid in a dry run in the perceived scene, but "
                              f"{tried.describe()}")
                continue
            real = world.push_with_robot(evaluation.candidate, perceived)
            if real.status is PushStatus.NO_TRAJECTORY:
                # the real world (the arm's true posture, the objects' true poses) is
                # not the dry run's: nothing moved, so the next candidate may be tried
                misses.append(f"{number}: the dry run reached it, the real arm does not")
                continue
            which = ("the chosen candidate" if evaluation is refined.chosen else
                     f"candidate {number}, the best the robot's dry runs kept valid")
            detail = (f"{world.robot} {real.arm} arm, hand yaw "
                      f"{np.degrees(real.yaw_rad or 0.0):.0f}° relative to the push, "
                      f"{which}; {real.status.value}")
            if not real.success:
                detail += f" ({real.reason})"
            if tried.scenes:
                detail += f"; before it, {tried.describe()}"
            return PushExecution("robot", detail, evaluation, real.success,
                                 time.perf_counter() - t0, dry, tuple(misses))
        if fragile:
            raise ActionRefused(f"no push the robot can do for {refined.action} keeps "
                                "everything standing in the scenes drawn from the "
                                f"perception's uncertainty ({'; '.join(misses)})")
        if options.executor == "robot":
            raise _Stop(RunStatus.EXECUTION_DIVERGED,
                        f"{world.robot} can do none of the valid pushes for "
                        f"{refined.action}: {'; '.join(misses)}", refined.index)
        note = f"floating hand: {world.robot} cannot do it ({'; '.join(misses)})"
    else:
        note = f"floating hand ({world.note})"
        misses = []
    warning = world.push_with_hand(refined.chosen.candidate)
    return PushExecution("hand", note + (f"; {warning}" if warning else ""),
                         refined.chosen, True, time.perf_counter() - t0, None,
                         tuple(misses))

def _execute_with_robot_hands(world: SimWorld, refined: RefinedAction, perceived: Scene,
                              support: SupportGraph, options: RunOptions) -> PushExecution:
    """Lifts (`robot.skills.grasp`), hand-overs and the secured actions of Algorithm 5."""
    t0 = time.perf_counter()
    action = refined.action
    if world.robot is None:
        raise _Stop(RunStatus.UNSUPPORTED_ACTION, f"{action} needs the robot's hands "
                    f"({world.note})", refined.index)
    if refined.lift is not None and refined.lift.handed_over:
        name = world.held_name(refined.lift.lifted)
        hand = world.held[name]
        world.put_away(name)
        return PushExecution("robot", f"{world.robot}: the {hand.replace('_', ' ')} hands "
                             f"{name} over", None, True, time.perf_counter() - t0,
                             expected_scene=refined.predicted)
    if refined.lift is not None and refined.lift.secured is None:
        outcome = world.lift(refined.lift.lifted)
        if outcome.status.value in _NOTHING_MOVED:
            raise ActionRefused(f"{world.robot} cannot {action}: {outcome.reason}")
        return PushExecution("robot", f"{world.robot}: {outcome.reason}", None,
                             outcome.success, time.perf_counter() - t0,
                             expected_scene=refined.predicted)
    if refined.lift is not None:
        outcome = world.lift_secured(refined.lift.lifted, refined.lift.secured, support)
        if outcome.status.value in _NOTHING_MOVED:
            raise ActionRefused(f"{world.robot} cannot {action}: {outcome.reason}")
        success = outcome.grasp is not None and outcome.grasp.success
        return PushExecution("robot", f"{world.robot}, Algorithm 5: {outcome.reason}",
                             None, success, time.perf_counter() - t0,
                             expected_scene=refined.predicted,
                             fall=_fall_note(outcome, refined.lift.secured))
    names = {obj.name.lower(): obj.name for obj in perceived.objects}
    secured = names.get(action.args[1], action.args[1])
    attempt = refined.attempt
    ranked = [attempt.evaluations[i] for i in attempt.ranked]
    start = ranked.index(refined.chosen)
    misses = []
    for evaluation in ranked[start:start + 1 + options.secured_alternatives]:
        outcome = world.push_secured(evaluation.candidate, perceived, secured, support)
        if outcome.detection is None:  # nothing moved: try the next candidate
            misses.append(f"#{evaluation.candidate.index}: {outcome.reason}")
            continue
        return PushExecution("robot", f"{world.robot}, Algorithm 5: {outcome.reason}",
                             evaluation, outcome.status.value == "executed",
                             time.perf_counter() - t0, None, tuple(misses),
                             fall=_fall_note(outcome, secured))
    raise _Stop(RunStatus.EXECUTION_DIVERGED, f"{world.robot} can do none of the valid "
                f"pushes for {action} with a secured {secured}: {'; '.join(misses)}",
                refined.index)


# skill outcomes of a lift that leave the world untouched: looking again would find the
# same plan, so the action is refused (forbidden there) and the run replans
_NOTHING_MOVED = frozenset({"no-grasp", "no-trajectory", "no-secure-pose", "no-bimanual-ik"})


def _fall_note(outcome, secured: str) -> str:
    """Algorithm 5's verdict in plain language."""
    if outcome.detection is None:
        return f"the action did not run: {outcome.reason}"
    if outcome.detection.fired:
        return (f"{secured} fell into the {outcome.securing_hand} hand (peak filtered force "
                f"{outcome.detection.peak_n:.2f} N): the top-down support was real")
    return (f"{secured} stayed (peak filtered force {outcome.detection.peak_n:.2f} N): the "
            "suspected top-down support did not exist; the edge is removed")
