"""Judging a run after it ended, in the true simulated world: the one reader of the truth.

The executive decides from what the robot senses (`planner.execution.robot_body`). Only here, after
the run, is the world's true state read: the scene after settling, after every executed
action and at the end, and whether the goal really holds. The run's result keeps both,
what the robot believed and what was true, so that "believed done, but the goal does not
hold" is counted on its own.

Facts a camera cannot show (`(lifted a)`, `(pushed a)`, which hand is busy) are judged as
the robot's record of its own actions, except `lifted`, which the world shows (the object
is in a hand or was handed over).
"""

import dataclasses

from planner.abstraction.grounding import HiddenState
from planner.execution.run_records import RunResult, RunScore
from planner.execution.sim_world import SimWorld
from planner.refinement.plan_refinement import goal_holds
from planner.refinement.refinement_context import RefinementContext
from planner.scenario.place_regions import in_place_region

__all__ = ["RunScore", "score_run"]


def _true_hidden(world: SimWorld, believed: HiddenState) -> HiddenState:
    """The robot's record of unobservable facts, `lifted` as the world has it."""
    lifted = {("lifted", name.lower()) for name in (*world.held, *world.put_away_names)}
    facts = {atom for atom in believed.facts if atom[0] != "lifted"} | lifted
    return HiddenState(frozenset(facts), believed.busy_hands)


def _cleared(world: SimWorld, final, regions) -> RunScore:
    """Clear-table: every object put down at rest in a place region, none in a hand, none
    taken out of the world, none resting on another (support by removal, in a world built
    from the final scene)."""
    from robot.settle import build_and_settle
    from robot.support_truth import support_by_removal

    problems = [f"{name} still in a hand" for name in world.held]
    problems += [f"{name} handed over, not put down" for name in world.put_away_names]
    problems += [f"{o.name} not in a place region" for o in final.objects
                 if not in_place_region(o, regions)]
    if final.objects:
        built, data, rest = build_and_settle(final)
        if not rest.at_rest:
            problems.append(f"{', '.join(rest.moving)} not at rest")
        graph = support_by_removal(built, data.qpos.copy())
        problems += [f"{edge.supported} rests on {edge.supporter}" for edge in graph.edges
                     if edge.supporter != "table" and edge.probability > 0.5]
    return RunScore(not problems, "; ".join(problems))


def score_run(world: SimWorld, result: RunResult, context: RefinementContext | None,
              hidden: HiddenState) -> RunResult:
    """`result` with the true scenes filled in (initial, after each action, final), each
    action's true goal verdict, and the run's `RunScore`."""
    final = world.visible_scene()  # what is left on the table
    trace = world.trace
    executions = []
    for record in result.executions:
        after = trace[min(record.step, len(trace) - 1)]
        before = trace[min(record.step - 1, len(trace) - 1)]
        holds = context is not None and goal_holds(
            context, after, hidden=_true_hidden(world, record.hidden))
        executions.append(dataclasses.replace(record, before=before, after=after,
                                              goal_holds=holds))
    if result.scenario.task is not None and result.scenario.task.clear_table:
        score = _cleared(world, final, result.scenario.task.place_regions)
    elif context is None:
        score = RunScore(False, "the run ended before it planned")
    else:
        holds = goal_holds(context, final, hidden=_true_hidden(world, hidden))
        score = RunScore(holds, "" if holds else "the final scene does not satisfy it")
    return dataclasses.replace(result, initial_scene=trace[0], final_scene=world.scene(),
                               executions=tuple(executions), score=score, film=world.film())
