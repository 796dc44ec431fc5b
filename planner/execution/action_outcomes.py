"""After an action: what the robot learned that the camera cannot show, the verdict on
what it sees, a refusal noted for the next planning round (or, for a push the robot could
not make straight, the action refined in strokes instead), and the look that follows.

`ActionOutcomes` is a part of the executive's run (`planner.execution.executive`), as
`planner.execution.clear_table_loop.ClearingTable` is: it uses the run's body, context, hidden
state, perceptions and records.
"""

import dataclasses
from collections.abc import Sequence

import numpy as np

from perception.scene import Scene
from planner.abstraction.grounding import check_effects, ground_scene
from planner.action_bindings import Refinement, bind
from planner.execution.run_records import (
    STROKES_INSTEAD,
    ActionRefused,
    ExecutionRecord,
    PerceptionRecord,
    PlanningRound,
    PushExecution,
    RunOptions,
    RunStatus,
)
from planner.execution.run_records import RunStopped as _Stop
from planner.execution.stroke_following import after_stroke
from planner.pddl.progression import normal_goal, progress
from planner.pddl.symbolic import GroundAction
from planner.refinement.drawn_scenes import scenes_close
from planner.refinement.forbid import action_context
from planner.refinement.lift_refinement import same_attempt
from planner.refinement.obstruction import Obstruction, sweep_obstruction
from planner.refinement.plan_refinement import (
    RefinedAction,
    RefinementStatus,
    TaskRefinement,
    refine_plan,
)
from planner.refinement.push_strokes import STROKE_ACTIONS

__all__ = ["ActionOutcomes"]

_REFINED_AGAIN = {"next stroke": "the action's next stroke", "re-refine": "the rest of the plan"}


def _close(predicted: Scene, observed: Scene, options: RunOptions) -> bool:
    """Whether every observed object is where the prediction put it."""
    return scenes_close(predicted, observed, options.follow_tolerance_m,
                        options.follow_tolerance_rad)


def _shift_m(name: str, before: Scene, seen: Scene) -> float | None:
    """How far `name` moved on the table from `before` to `seen`; None when it is not
    seen in one of them (nothing shows where it went)."""
    try:
        return float(np.linalg.norm(seen.object(name).pose.position_m[:2]
                                    - before.object(name).pose.position_m[:2]))
    except KeyError:
        return None


class ActionOutcomes:
    """The after-action part of the executive's run."""

    def remember(self, refined: RefinedAction, execution: PushExecution,
                 before: Scene, seen: Scene) -> None:
        """Adds what the action did that the camera cannot see, when the robot's senses show
        it was done: a lift whose hand holds the object; a push whose object the camera
        (`seen`, after it) shows moved from where it was (`before`)."""
        action = refined.action
        if not execution.success:
            return
        if refined.lift is None and bind(action).refinement is Refinement.FREE_PUSH:
            shift_m = _shift_m(execution.candidate.candidate.moved, before, seen)
            if shift_m is None or shift_m < self.config.pushed_min_m:
                return  # nothing the camera shows says it moved
        if bind(action).refinement is Refinement.LIFT:
            action = self.body.with_hands_used(action)
        self.hidden = self.hidden.after(self.context.domain, action, self.config.grounding)

    def forbid_if_stuck(self, refined: RefinedAction, execution: PushExecution,
                        before: Scene, perception: PerceptionRecord) -> None:
        """A robot push whose arm could not follow its path (blocked) and left its object
        where it was (under `pushed_min_m`): the scene is as it was, so the next plan would
        choose the same push and fail the same way. The action is forbidden there, as a
        refusal is."""
        candidate = execution.candidate
        if execution.success or execution.executor != "robot" or candidate is None \
                or refined.lift is not None:
            return
        moved = candidate.candidate.moved
        shift_m = _shift_m(moved, before, perception.scene)
        if shift_m is None or shift_m >= self.config.pushed_min_m:
            return
        reason = (f"the robot's push for {refined.action} left {moved} where it was "
                  f"({100 * shift_m:.1f} cm): {execution.detail}")
        self.refuse(refined, ActionRefused(reason), perception)

    def refuse(self, action: RefinedAction, refused: ActionRefused,
               perception: PerceptionRecord) -> None:
        """Notes a refused action for the next planning round: an obstruction when the arm
        would sweep one object in most of its pushes (learned once a run), else a ban there."""
        self.refusals.append((len(self.executions), refused.reason))
        obstruction = sweep_obstruction(action.action, refused.swept, self.context.domain,
                                        refused.swept_regions)
        if obstruction is not None and obstruction.atom not in self.swept_learned:
            self.swept_learned.add(obstruction.atom)
            self.learned.append((len(self.executions), obstruction))  # move it first, not forbid
            return
        state = ground_scene(perception.scene, self.context.domain, perception.support,
                             self.config.grounding, hidden=self.hidden)
        self.refused += [action_context(self.context.domain, state, banned, refused.reason)
                         for banned in same_attempt(action.action, state.objects, state.facts)]

    def known_obstructions(self) -> tuple[Obstruction, ...]:
        """The obstructions for the next planning round: those the robot's refusals showed
        since the last executed action (each round until the next action knows them all:
        a round that forgot one would plan the refused push again), and those an adopted
        plan relied on that no executed `clear-path` has cleared (`believe`)."""
        self.learned = [(step, o) for step, o in self.learned if step == len(self.executions)]
        known = {o.atom: o for atom, o in self.believed.items() if atom in self.hidden.facts}
        known |= {o.atom: o for _, o in self.learned}
        return tuple(known.values())

    def believe(self, obstructions: Sequence[Obstruction]) -> None:
        """The obstructions of an adopted plan, held true (hidden facts the camera cannot
        show) until the `clear-path` that deletes one is executed: the plan's clear-path
        needs them, in its refinement again after a look and in the robot's dry runs."""
        for obstruction in obstructions:
            self.believed[obstruction.atom] = obstruction
        atoms = frozenset(o.atom for o in obstructions)
        self.hidden = dataclasses.replace(self.hidden, facts=self.hidden.facts | atoms)

    def in_strokes_instead(self, task: TaskRefinement, action: RefinedAction,
                           refused: ActionRefused, perception: PerceptionRecord,
                           todo: list[GroundAction], carried: int) -> TaskRefinement | None:
        """When the robot refused a push it was to make in one straight stroke (no arm
        could do the best ones, or its dry runs broke them) and its arm swept no one
        object in most of them (`refuse` learns that obstruction instead): the action and
        the rest of the plan refined again with the action in strokes only
        (`RefinementContext.first_straight_refused`), as the round "strokes after
        refusal". None when that does not apply or finds no sequence."""
        if action.stroke_count != 1 or carried or action.action.name not in STROKE_ACTIONS \
                or sweep_obstruction(action.action, refused.swept,
                                     self.context.domain) is not None:
            return None
        context = dataclasses.replace(self.refining_from(perception),
                                      first_straight_refused=True)
        again = refine_plan(todo, perception.scene, context, self.planning_rng,
                            perception.support, hidden=self.hidden)
        task = dataclasses.replace(task, status=again.status, plan=tuple(todo),
                                   refinement=again, episodes=(), reason=again.reason,
                                   failed_at=again.failed_at, time_s=again.time_s)
        self.rounds.append(PlanningRound("strokes after refusal", len(self.executions), task))
        if again.status is RefinementStatus.TIME_LIMIT:
            raise _Stop(RunStatus.TIME_LIMIT, again.reason)
        if again.status is not RefinementStatus.SOLVED:
            return None
        self.refusals.append((len(self.executions), f"{refused.reason}; {STROKES_INSTEAD}"))
        return task

    def replans_used_up(self) -> _Stop:
        """Why the run stops once the replans allowed are used up: the last refusal, a
        failed refinement after the last action, or the last action's verdict."""
        allowed = self.config.max_replans
        if self.refused or not self.executions:
            # refusals the run learned from (an obstruction) are no ban: none may be
            # pending, and nothing may have been executed
            why = self.refusals[-1][1] if self.refusals else "no action was done"
            return _Stop(RunStatus.EXECUTION_DIVERGED,
                         f"{why}, and the {allowed} replans allowed in a row are used up")
        last, round_ = self.executions[-1], self.rounds[-1]
        if round_.step == len(self.executions) and round_.kind != "plan" \
                and round_.task.status is not RefinementStatus.SOLVED:
            # the rest could not be refined again after the last action: say why
            return _Stop(RunStatus.EXECUTION_DIVERGED,
                         f"after {last.action}, refining "
                         f"{_REFINED_AGAIN.get(round_.kind, round_.kind)} failed: "
                         f"{round_.task.reason}; and the {allowed} replans allowed in a row "
                         "are used up", last.plan_index)
        return _Stop(RunStatus.EXECUTION_DIVERGED,
                     f"execution diverged: after {last.action} {last.verdict}, and the "
                     f"{allowed} replans allowed in a row are used up", last.plan_index)

    def look_after(self, action: RefinedAction, index: int, execution: PushExecution
                   ) -> PerceptionRecord:
        """The look after an executed action; when it fails, the action is recorded (the
        report still shows what the robot did) and the run stops."""
        self.body.mark_step()
        self.expected = execution.expected
        try:
            return self.perceive(len(self.executions) + 1)
        except _Stop as stop:
            if stop.status is RunStatus.PERCEPTION_FAILED:
                last = self.perceptions[-1]
                check = check_effects(action.action, self.context.domain, last.scene, None,
                                      self.config.grounding)
                self.executions.append(ExecutionRecord(
                    len(self.executions) + 1, len(self.rounds) - 1, index, action.action,
                    action, execution, last, check, False, f"{stop.reason}: the run stops",
                    self.hidden))
            raise
        finally:
            self.expected = None

    def judge_execution(self, action: RefinedAction, execution: PushExecution,
                        perception: PerceptionRecord, rest: list[GroundAction], done: bool,
                        stroke: int, planned: int, last: bool):
        """After an action: whether its effects hold in what was seen, whether the rest of
        the plan still applies, the stroke verdict (`after_stroke`), whether the next push
        stays as refined, and the verdict's text."""
        perceived = perception.scene
        check = check_effects(action.action, self.context.domain, perceived, None,
                              self.config.grounding)
        state = ground_scene(perceived, self.context.domain, perception.support,
                             self.config.grounding, hidden=self.hidden)
        still = progress(self.context.domain, state.facts, rest, self.context.goal_text,
                         state.objects)
        keep = False
        pending = after_stroke(action, execution.success, execution.expected, perceived,
                               check.achieved, stroke, planned, self.context)
        if done:
            verdict = (f"the goal {normal_goal(self.context.goal_text)} holds in the "
                       "perceived scene: done")
        elif pending is not None:
            verdict = pending.text
        elif check.achieved and still.valid:
            keep = not last and action.stroke_count == 1 and \
                _close(execution.expected, perceived, self.options)
            verdict = ("the effects hold and the scene is where the prediction put it: the "
                       "next push stays as refined" if keep else
                       "the effects hold but the scene differs from the prediction: the "
                       "rest of the plan is refined again from what was seen")
        else:
            if not check.achieved:
                why = check.describe()
            elif not rest:
                why = "the plan is done but the goal does not hold in the perceived scene"
            else:
                why = f"the rest of the plan no longer applies ({', '.join(still.unmet)})"
            verdict = f"{why}: replanning from what was seen"
        return check, still, pending, keep, verdict

