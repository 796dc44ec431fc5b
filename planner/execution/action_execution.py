"""Executing one refined action with the robot's body (`planner.execution.robot_body`).

A push: the robot plans its arm motion for the chosen candidate in its model of the
perceived scene, dry-runs that plan there and in scenes drawn from the perception's
uncertainty (`planner.refinement.drawn_scenes`), and follows it in the world when the dry runs reach
the whole trajectory, keep the candidate valid and topple nothing; else the next-best
candidates. Of a push planned in several strokes (`planner.refinement.push_strokes`) the first
stroke is done, its dry run judged as a stroke that leads on (nothing disturbed or toppled,
its object within `STROKE_TOLERANCE_M` of where the stroke's prediction put it); else
the first strokes of the next-best sequences. When it can do none, nothing is done
(`ActionRefused`): the executive forbids the action there and replans. The floating hand
pushes only under `--executor hand` (an ablation), never as a fallback. Lifts go to the
grasp skill and the secured actions to Algorithm 5, planned in the model of the perceived
scene as well; a lift whose grasp or arm motion cannot be found is refused the same way
(the plan may take the other hand, or hand a load over first). A hand-over gives the held
object away. A secured push none of whose candidates the skill can start stops the run
(`RunStopped`) with the skill's reason.
"""

import dataclasses
import time

import numpy as np

from perception.scene import Scene
from perception.support_graph import SupportGraph
from planner.abstraction.grounding import NOTHING_HIDDEN, HiddenState
from planner.action_bindings import bind
from planner.execution.robot_body import RobotBody
from planner.execution.run_records import (
    ActionRefused,
    PerceptionRecord,
    PushExecution,
    RunOptions,
    RunStatus,
)
from planner.execution.run_records import RunStopped as _Stop
from planner.execution.stroke_following import STROKE_TOLERANCE_M, horizontal_offsets_m
from planner.pddl.symbolic import GroundAction
from planner.refinement.candidate_judging import judge_candidate
from planner.refinement.drawn_scenes import sampled_dry_runs
from planner.refinement.lift_refinement import SECURED_ACTIONS, UNSAMPLED_ACTIONS
from planner.refinement.plan_refinement import RefinedAction, RefinementContext
from planner.refinement.refinement_types import CandidateEvaluation, Rejection


def _stroke_strayed(planned: CandidateEvaluation, dry_scene: Scene
                    ) -> CandidateEvaluation | None:
    """The dry run's verdict when it leaves the stroke's object farther than
    `STROKE_TOLERANCE_M` from where the stroke's prediction put it (the rule the executive
    applies after the real stroke), else None."""
    moved = planned.candidate.moved
    off = horizontal_offsets_m(planned.predicted, dry_scene).get(moved, np.inf)
    if off <= STROKE_TOLERANCE_M:
        return None
    return dataclasses.replace(
        planned, predicted=dry_scene, rejection=Rejection.EFFECTS,
        detail=f"{moved} ends {100 * off:.1f} cm from where the stroke should leave it")


def _dry_run_verdict(body: RobotBody, plan, evaluation: CandidateEvaluation, perceived: Scene,
                     refined: RefinedAction, rest: tuple[GroundAction, ...],
                     context: RefinementContext, support: SupportGraph,
                     hidden: HiddenState = NOTHING_HIDDEN) -> tuple[CandidateEvaluation, bool]:
    """The verdict on the robot's dry run of `plan` in the perceived scene, and whether a
    first stroke of several did the whole action there. A first stroke leads on: it must
    disturb and topple nothing, and leave its object where the stroke's prediction put it
    (`_stroke_strayed`), unless it went on to achieve the action's effects itself."""
    _, _, dry_scene = body.dry_run(plan, perceived)
    final = refined.stroke_count == 1
    dry = judge_candidate(evaluation.candidate, dry_scene, perceived, refined.action, rest,
                          context, support, hidden, final=final)
    if final or not dry.valid:
        return dry, False
    strayed = _stroke_strayed(evaluation, dry_scene)
    if strayed is None:
        return dry, False
    whole = judge_candidate(evaluation.candidate, dry_scene, perceived, refined.action, rest,
                            context, support, hidden)
    return (whole, True) if whole.valid else (strayed, False)


def execute_action(body: RobotBody, refined: RefinedAction, perception: PerceptionRecord,
                   drawn: tuple[Scene, ...], rest: tuple[GroundAction, ...],
                   context: RefinementContext, options: RunOptions,
                   hidden: HiddenState = NOTHING_HIDDEN) -> PushExecution:
    """Pushes with the robot when dry runs of its planned push, in the perceived scene and
    in the `drawn` scenes (`planner.refinement.drawn_scenes`), reach and keep the candidate valid
    (the chosen one, then the next-best); with the floating hand only under `--executor hand`."""
    perceived, support = perception.scene, perception.support
    if refined.action.name in UNSAMPLED_ACTIONS + SECURED_ACTIONS:
        return _execute_with_robot_hands(body, refined, perceived, support, options)
    t0 = time.perf_counter()
    if options.executor == "hand":
        warning = body.push_with_hand(refined.chosen.candidate)
        return PushExecution("hand", "floating hand (--executor hand, an ablation)"
                             + (f"; {warning}" if warning else ""), refined.chosen, True,
                             time.perf_counter() - t0)
    final = refined.stroke_count == 1
    misses, fragile, swept, swept_regions = [], [], [], []
    for evaluation in _tries(refined, options):
        context.check_time()  # each try plans and dry-runs: minutes when IK struggles
        number = f"#{evaluation.candidate.index}"
        unchecked = evaluation.rejection is Rejection.UNCHECKED
        plan, why_not, sweeps, regions = body.plan_push_why(evaluation.candidate, perceived)
        swept.append(frozenset(name.lower() for name in sweeps))
        swept_regions.append({name.lower(): region for name, region in regions.items()})
        if plan is None:
            misses.append(f"{number}: no arm can do it ({'; '.join(why_not)})")
            continue
        touching = f"its arm touches {', '.join(sorted(sweeps))} in its model" if sweeps else ""
        dry, in_one = _dry_run_verdict(body, plan, evaluation, perceived, refined, rest,
                                       context, support, hidden)
        if not dry.valid:
            misses.append(f"{number}: " + (f"{touching} ({'; '.join(why_not)}), and " if
                                             touching else "")
                          + f"in a dry run of the robot's push, {dry.detail}")
            continue
        tried = sampled_dry_runs(body, plan, evaluation.candidate, drawn, refined.action,
                                 rest, context, support)
        if not tried.robust:
            fragile.append(number)
            misses.append(f"{number}: valid in a dry run in the perceived scene, but "
                          f"{tried.describe()}")
            continue
        real = body.push(plan)
        which = ("the chosen candidate" if evaluation is refined.chosen else
                 f"candidate {number}, the best the robot's dry runs kept valid")
        if unchecked:  # its dry runs were its first simulation: they are what made it valid
            which += (" (valid by the effect model, which the checker had not simulated; "
                      "the robot's dry runs did)")
            evaluation = dataclasses.replace(evaluation, rejection=None,
                                             detail="valid in the robot's dry runs")
        if in_one:
            which = (f"stroke 1 of {refined.stroke_count}, {which}, which did the whole "
                     "action in the robot's dry run")
        elif not final:
            which = f"stroke 1 of {refined.stroke_count}, {which}"
        detail = (f"{body.robot} {real.arm} arm, hand yaw "
                  f"{np.degrees(real.yaw_rad or 0.0):.0f}° relative to the push, "
                  f"{which}; {real.status.value}")
        if not real.success:
            detail += f" ({real.reason})"
        if touching:
            detail += f"; {touching}, and the dry run showed the push valid all the same"
        if tried.scenes:
            detail += f"; before it, {tried.describe()}"
        return PushExecution("robot", detail, evaluation, real.success,
                             time.perf_counter() - t0, dry, tuple(misses),
                             arm=real.arm, yaw_rad=real.yaw_rad)
    if fragile:
        raise ActionRefused(f"no push the robot can do for {refined.action} keeps "
                            "everything standing in the scenes drawn from the "
                            f"perception's uncertainty ({'; '.join(misses)})")
    raise ActionRefused(f"{body.robot} can do none of the valid pushes for "
                        f"{refined.action}: {'; '.join(misses)}", tuple(swept),
                        tuple(swept_regions))


def _tries(refined: RefinedAction, options: RunOptions) -> list[CandidateEvaluation]:
    """The pushes the robot tries, `1 + robot_alternatives` at most (`robot_tries`): the
    valid ones, then those the checker left unsimulated (`RefinedAction.unchecked`). The
    checker stops once `check_enough` stay valid; where the robot's arm can do none of
    those, its own dry runs (physics, its arm and all) check the next ones."""
    count, spread = 1 + options.robot_alternatives, options.alternative_spread_rad
    valid = robot_tries(refined.next_best(), count, spread)
    return valid + robot_tries(refined.unchecked(), count - len(valid), spread)


def robot_tries(ranked: list[CandidateEvaluation], count: int, spread_rad: float
                ) -> list[CandidateEvaluation]:
    """Up to `count` of `ranked` (best first) for the robot to try: the best, then the
    best of each push direction at least `spread_rad` from those taken, then the rest by
    rank. The next-best pushes of one direction tend to fail the arm the same way (the same
    sweep, the same reach), so the alternatives spread over directions first."""
    taken: list[CandidateEvaluation] = []
    for evaluation in ranked:
        if len(taken) == count:
            return taken
        if all(abs(_angle_rad(evaluation.candidate.yaw_rad - t.candidate.yaw_rad)) >= spread_rad
               for t in taken):
            taken.append(evaluation)
    rest = [e for e in ranked if all(e is not t for t in taken)]
    return taken + rest[:count - len(taken)]


def _angle_rad(angle: float) -> float:
    """`angle` wrapped to [-pi, pi)."""
    return (angle + np.pi) % (2 * np.pi) - np.pi


def _execute_with_robot_hands(body: RobotBody, refined: RefinedAction, perceived: Scene,
                              support: SupportGraph, options: RunOptions) -> PushExecution:
    """Lifts (`robot.skills.grasp`), hand-overs and the secured actions of Algorithm 5."""
    t0 = time.perf_counter()
    action = refined.action
    if body.robot is None:
        raise _Stop(RunStatus.UNSUPPORTED_ACTION, f"{action} needs the robot's hands "
                    f"({body.note})", refined.index)
    if refined.lift is not None and refined.lift.handed_over:
        name = body.held_name(refined.lift.lifted)
        hand = body.hand_over(name)
        return PushExecution("robot", f"{body.robot}: the {hand.replace('_', ' ')} hands "
                             f"{name} over", None, True, time.perf_counter() - t0,
                             expected_scene=refined.predicted)
    if refined.lift is not None and refined.lift.secured is None:
        outcome = body.lift(refined.lift.lifted, perceived)
        if outcome.status.value in _NOTHING_MOVED:
            raise ActionRefused(f"{body.robot} cannot {action}: {outcome.reason}")
        return PushExecution("robot", f"{body.robot}: {outcome.reason}", None,
                             outcome.success, time.perf_counter() - t0,
                             expected_scene=refined.predicted)
    if refined.lift is not None:
        outcome = body.lift_secured(refined.lift.lifted, refined.lift.secured, support,
                                    perceived)
        if outcome.status.value in _NOTHING_MOVED:
            raise ActionRefused(f"{body.robot} cannot {action}: {outcome.reason}")
        success = outcome.grasp is not None and outcome.grasp.success
        return PushExecution("robot", f"{body.robot}, Algorithm 5: {outcome.reason}",
                             None, success, time.perf_counter() - t0,
                             expected_scene=refined.predicted,
                             fall=_fall_note(outcome, refined.lift.secured))
    names = {obj.name.lower(): obj.name for obj in perceived.objects}
    secured = bind(action).secured
    secured = names.get(secured, secured)
    misses = []
    for evaluation in refined.next_best()[:1 + options.secured_alternatives]:
        outcome = body.push_secured(evaluation.candidate, perceived, secured, support)
        if outcome.detection is None:  # nothing moved: try the next candidate
            misses.append(f"#{evaluation.candidate.index}: {outcome.reason}")
            continue
        return PushExecution("robot", f"{body.robot}, Algorithm 5: {outcome.reason}",
                             evaluation, outcome.status.value == "executed",
                             time.perf_counter() - t0, None, tuple(misses),
                             fall=_fall_note(outcome, secured))
    raise _Stop(RunStatus.EXECUTION_DIVERGED, f"{body.robot} can do none of the valid "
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
