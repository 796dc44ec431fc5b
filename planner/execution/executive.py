"""The closed-loop executive of `stacktamp run`.

    result = run_scenario(load_scenario("scenarios/default.yaml"), RunOptions(seed=0))
    result.status      # RunStatus.SUCCEEDED

1. Build the scenario's world and let it settle: with the scenario's robot standing at the
   origin when it can push (`executor` auto or robot), else the table and objects alone.
2. Perceive: the true geometry (`perception.mode: ground_truth`) or the simulated depth
   camera and probabilistic fitting (`camera`); P(SUPP) by Monte-Carlo either way.
3. Ground the perceived scene, plan with the symbolic planner and refine the plan into
   pushes with the effect model (`planner.refinement.plan_refinement.plan_and_refine`: backtracking,
   replanning with forbidden actions).
4. Execute each action (`planner.execution.action_execution`): a push with the robot's push skill
   when dry runs of it (in the perceived scene, robot and all, and in scenes drawn from the
   perception's uncertainty, `planner.refinement.drawn_scenes`) reach it by IK and keep it valid,
   else the next-best valid candidates; none passing, the action is forbidden there and the run
   replans (`ActionRefused`). Lifts go to the grasp skill, secured actions to Algorithm 5
   (`planner.execution.sim_world.SimWorld`); what the camera cannot see afterwards (a held object,
   `(pushed a)`, busy hands) is kept as `HiddenState` once the world shows it
   (`planner.execution.action_outcomes`).
5. Perceive again. Stop with success when the goal holds in the simulated world. If the
   action's effects hold in the perceived scene and the rest of the plan still applies,
   go on (with the pushes already refined if the scene is where the prediction put it,
   else refined again from the perceived scene); otherwise replan from what was seen, up
   to `planner.max_replans` times in a row, counted from the last action whose effects
   held ("execution diverged" after that). After a stroke of a
   push planned in several that is not its last, the same action is refined again from
   what was seen, without a replan, while the stroke went as predicted
   (`planner.execution.stroke_following`).

`task.clear_table: true` repeats 2-5 with the goal `(lifted X)` for X the first object of
the safe order (thesis §5.1.1, with the second hand of §5.1.2 securing what X holds from
above) of what is seen outside the place regions, and puts X and whatever the plan lifted
off it first down on free spots of the place regions (`robot.skills.place`,
`planner.scenario.place_regions`), until the camera sees no object outside them.

Every run stops: a wall-clock limit (`time_limit_s`) is checked between steps and inside
refinement, and the planner's timeout is bounded by it.
"""

import dataclasses
import time

import numpy as np

from perception.errors import InputError
from perception.physics_priors import PHYSICS_PRIORS
from perception.scene import Scene
from planner.abstraction.belief import goal_is_close, goal_words
from planner.abstraction.grounding import NOTHING_HIDDEN, HiddenState
from planner.execution.action_execution import execute_action
from planner.execution.action_outcomes import ActionOutcomes
from planner.execution.clear_table_loop import ClearingTable
from planner.execution.oracle import OracleSensor
from planner.execution.perceiving import perceive_world, view_kept
from planner.execution.process_memory import release_free_memory
from planner.execution.robot_body import RobotBody
from planner.execution.run_records import (
    DEFAULT_OPTIONS,
    EXECUTORS,
    GROUND_TRUTH_MODE,
    ActionRefused,
    ExecutionRecord,
    PerceptionRecord,
    PlanningRound,
    PushExecution,
    RunOptions,
    RunResult,
    RunStatus,
)
from planner.execution.run_records import RunStopped as _Stop
from planner.execution.scorer import score_run
from planner.execution.sim_world import SimWorld
from planner.execution.stroke_following import next_stroke_context
from planner.pddl.progression import normal_goal
from planner.pddl.symbolic import GroundAction
from planner.refinement.drawn_scenes import resting_drawn_scenes
from planner.refinement.effect_models import (
    checker_for,
    effect_model,
    learned_trained_on_piles,
    prefetch_learned_model,
    resolve_effects,
)
from planner.refinement.forbid import ForbiddenAction
from planner.refinement.obstruction import Obstruction
from planner.refinement.plan_refinement import (
    RefinedAction,
    RefinementConfig,
    RefinementContext,
    RefinementStatus,
    TaskRefinement,
    goal_holds,
    plan_and_refine,
    refine_plan,
)
from planner.refinement.refinement_context import TimeLimitReached
from planner.scenario.loading import Scenario
from planner.scenario.object_descriptions import describe_objects, identity_notes
from robot.reach_map import load_reach_map

__all__ = ["EXECUTORS", "ExecutionRecord", "PerceptionRecord", "PlanningRound", "PushExecution",
           "RunOptions", "RunResult", "RunStatus", "run_scenario"]

class _Run(ClearingTable, ActionOutcomes):
    """The state of one `run_scenario` call."""

    def __init__(self, scenario: Scenario, options: RunOptions, body: RobotBody,
                 oracle: OracleSensor | None) -> None:
        if scenario.task is None:
            raise InputError(f"{scenario.source_path}: the scenario has no task; stacktamp run "
                             "needs task.goal (e.g. (on-side large_box small_box right)) or "
                             "task.clear_table: true")
        if scenario.task.goal is None and not scenario.task.clear_table:
            raise InputError(f"{scenario.source_path}: task.problem is not supported by "
                             "stacktamp run; give the goal as task.goal")
        self.t0 = time.monotonic()
        self.deadline = self.t0 + options.time_limit_s
        self.options = options
        # the user's words for the objects (name, shape, colour, size) and the table; never
        # the objects' true poses or physics, which the scenario also holds
        self.descriptions = describe_objects(scenario)
        self.table = scenario.scene.table
        self.identity_notes = identity_notes(scenario)
        self.scenario = dataclasses.replace(
            scenario, scene=Scene(scenario.scene.table, ()))
        self.goal_text = scenario.task.goal or "(and)"
        self.body, self.oracle = body, oracle
        self.seed = scenario.seed if options.seed is None else options.seed
        perception_seed, planning_seed = np.random.SeedSequence(self.seed).spawn(2)
        self.perception_rng = np.random.default_rng(perception_seed)
        self.planning_rng = np.random.default_rng(planning_seed)
        samples = options.samples_per_action or scenario.planner.samples_per_action
        # where the hands reach (shipped for the standard table, else built once and cached):
        # refinement rejects the pushes no arm can follow before predicting them
        reach = load_reach_map(body.robot, self.table) if body.robot else None
        # a push must leave every object the camera saw in its view
        self.config = RefinementConfig(samples_per_action=samples,
                                       max_replans=scenario.planner.max_replans, reach=reach,
                                       check_top_k=options.check_top_k,
                                       view=view_kept(scenario))
        self.effects = self.checker = None
        self.effects_reason = "not chosen: the run stopped before its first look"
        self.context: RefinementContext | None = None
        """Set once the first look chose the effect model (`choose_effects`)."""
        self.perceptions: list[PerceptionRecord] = []
        self.rounds: list[PlanningRound] = []
        self.executions: list[ExecutionRecord] = []
        self.replans = 0
        self.replans_in_a_row = 0
        """Replans since the last executed action whose effects held (`max_replans`)."""
        self.hidden: HiddenState = NOTHING_HIDDEN
        """What executed actions did that the camera cannot see (pushed, lifted, hands)."""
        self._drawn: tuple[PerceptionRecord | None, tuple[Scene, ...]] = (None, ())
        self.refused: list[ForbiddenAction] = []
        """Actions the robot refused (`ActionRefused`), forbidden at the next planning
        round."""
        self.refusals: list[tuple[int, str]] = []
        self.put_down_footprints: list = []
        """Where the robot put objects down (clear-table), as its own motion says."""
        self.learned: list[tuple[int, Obstruction]] = []
        """Obstructions the robot's refusals showed (`sweep_obstruction`), each with the
        number of actions executed when it was learned: every planning round until the next
        action knows them (an action changes the scene, and the robot's arm is asked again)."""
        self.swept_learned: set[tuple[str, ...]] = set()
        """Those learned once in this run: learned again, the push is forbidden instead."""
        self.believed: dict[tuple[str, ...], Obstruction] = {}
        """Obstructions of adopted plans by fact (`believe`), true while in `hidden`."""
        self.expected: Scene | None = None
        """Where the last action should have put the objects: the prior of the next look's
        identities (a pushed look-alike is looked for where the push sent it)."""

    def choose_effects(self, perceived: Scene) -> None:
        """The effect model for the perceived scene (`resolve_effects`), and the context."""
        name, self.effects_reason = resolve_effects(
            self.options.effects, perceived,
            lambda: learned_trained_on_piles(self.options.model_path))
        self.effects = effect_model(name, self.options.model_path)
        self.checker = checker_for(name, self.options.check_top_k)
        self.context = self.context_for(self.goal_text)

    def context_for(self, goal: str) -> RefinementContext:
        return RefinementContext.create(self.scenario.task.domain_path, goal, self.effects,
                                        self.config, self.deadline, self.checker)

    def drawn_for(self, perception: PerceptionRecord) -> tuple[Scene, ...]:
        """The resting scenes drawn from `perception`'s uncertainty
        (`planner.refinement.drawn_scenes`), drawn once per perception from their own random stream,
        so that drawing changes no other random choice of the run."""
        if self._drawn[0] is not perception:
            self.check_time("drawing scenes from the perception's uncertainty")
            rng = np.random.default_rng([self.seed, len(self.perceptions), 7])
            scenes = resting_drawn_scenes(perception.scene, perception.distributions, rng,
                                          self.options.drawn_scenes,
                                          self.options.follow_tolerance_m,
                                          self.options.follow_tolerance_rad,
                                          None if self.oracle is not None else PHYSICS_PRIORS)
            self._drawn = (perception, scenes)
        return self._drawn[1]

    def refining_from(self, perception: PerceptionRecord) -> RefinementContext:
        """The context, its drawn scenes those of `perception`, with where the arm passed
        over the obstacles its refusals showed (`Obstruction.arm_region`)."""
        shown = (*(o for atom, o in self.believed.items() if atom in self.hidden.facts),
                 *(o for _, o in self.learned))
        self.context = dataclasses.replace(
            self.context, drawn_from=perception.scene, drawn_scenes=self.drawn_for(perception),
            arm_regions={o.atom: o.arm_region for o in shown if o.arm_region is not None})
        return self.context

    # --- steps --------------------------------------------------------------------------

    def check_time(self, doing: str) -> None:
        if time.monotonic() > self.deadline:
            raise _Stop(RunStatus.TIME_LIMIT, f"the wall-clock limit of "
                        f"{self.options.time_limit_s:g} s passed before {doing}")

    def perceive(self, step: int, looks: int = 3) -> PerceptionRecord:
        """Perceives the world after `step` executed actions; looks again (up to `looks`
        times) while an object the goal names is not seen (too few points in one noisy
        depth image)."""
        known = {d.name.lower() for d in self.descriptions}
        gone = {name.lower() for name in (*self.body.held, *self.body.handed_over,
                                          *self.body.placed)}
        named = goal_words(self.context.goal_text if self.context else self.goal_text)
        for _ in range(looks):
            self.check_time("perceiving")
            previous = self.perceptions[-1].scene if self.perceptions else None
            believed = self.expected or previous
            record = perceive_world(self.body, self.oracle, self.scenario, self.table,
                                    self.descriptions, self.perception_rng, step, believed,
                                    views=self.options.views, cameras=self.aim(believed))
            release_free_memory()  # a look's images and clouds (process_memory)
            self.perceptions.append(record)
            seen = {obj.name.lower() for obj in record.scene.objects} | gone
            missing = sorted(w for w in named if w in known and w not in seen)
            if not missing:
                return record
        raise _Stop(RunStatus.PERCEPTION_FAILED, f"the camera did not see "
                    f"{', '.join(missing)}, which the goal names, in {looks} looks")

    def aim(self, believed: Scene | None):
        """The cameras of the next look, turned to follow the objects where the robot
        believes them to be, in several views where one does not see them all
        (`RefinementConfig.view`, `max_look_views`); None: the first aim."""
        gaze = self.config.view
        if gaze is None or believed is None:
            return None
        cameras = gaze.cameras_for(believed.objects, self.config.view_margin,
                                   self.config.view_share, self.config.max_look_views)
        return None if cameras == (gaze.home,) else cameras

    def believed_done(self, perception: PerceptionRecord, looks: int = 3) -> bool:
        """Whether the goal holds in the perceived scene. A close decision (an object within
        `goal_margin_m` of flipping it) is looked at again, up to `looks` looks in all,
        and decided by the majority."""
        holds = goal_holds(self.context, perception.scene, hidden=self.hidden)
        if not goal_is_close(self.context, perception.scene, self.hidden,
                             self.options.goal_margin_m):
            return holds
        votes = [holds]
        while len(votes) < looks and votes.count(True) * 2 <= looks \
                and votes.count(False) * 2 <= looks:
            again = self.perceive(perception.step)
            votes.append(goal_holds(self.context, again.scene, hidden=self.hidden))
        return votes.count(True) * 2 > len(votes)

    def plan(self, perception: PerceptionRecord) -> TaskRefinement:
        self.check_time("planning")
        bans = (*(self.rounds[-1].task.bans if self.rounds else ()), *self.refused)
        learned, self.refused = self.known_obstructions(), []
        task = plan_and_refine(self.refining_from(perception), perception.scene,
                               self.planning_rng, perception.support, bans, self.hidden,
                               learned)
        self.rounds.append(PlanningRound("plan", len(self.executions), task))
        if task.status is RefinementStatus.SOLVED:
            self.believe(task.obstructions)
            return task
        status = {
            RefinementStatus.PLANNING_FAILED: RunStatus.PLANNING_FAILED,
            RefinementStatus.REFINEMENT_FAILED: RunStatus.REFINEMENT_FAILED,
            RefinementStatus.UNSUPPORTED_ACTION: RunStatus.UNSUPPORTED_ACTION,
            RefinementStatus.TIME_LIMIT: RunStatus.TIME_LIMIT,
        }[task.status]
        reason = task.reason
        if task.status is RefinementStatus.REFINEMENT_FAILED and task.failed_at is not None:
            reason = (f"refinement failed at action {task.failed_at + 1} "
                      f"{task.plan[task.failed_at]}: {task.reason}")
        raise _Stop(status, reason, task.failed_at)

    def execute(self, refined: RefinedAction, perception: PerceptionRecord,
                rest: tuple[GroundAction, ...]) -> PushExecution:
        """`planner.execution.action_execution.execute_action`, within the run's time limit."""
        self.check_time(f"executing {refined.action}")
        try:
            return execute_action(self.body, refined, perception, self.drawn_for(perception),
                                  rest, self.context, self.options, self.hidden)
        except TimeLimitReached:
            raise _Stop(RunStatus.TIME_LIMIT, f"the wall-clock limit of "
                        f"{self.options.time_limit_s:g} s passed while the robot tried the "
                        f"pushes of {refined.action}") from None
        finally:
            release_free_memory()  # the dry runs' simulations

    # --- the loop -----------------------------------------------------------------------

    def run(self) -> RunResult:
        try:
            perception = self.perceive(0)
            self.choose_effects(perception.scene)
            if self.scenario.task.clear_table:
                return self.result(RunStatus.SUCCEEDED, self.clear_table(perception))
            return self.result(RunStatus.SUCCEEDED, self.pursue(perception))
        except _Stop as stop:
            return self.result(stop.status, stop.reason, stop.failed_at)

    def pursue(self, perception: PerceptionRecord) -> str:
        """Plans, executes and replans until `self.context.goal_text` holds in the perceived
        scene (the reason) or the run fails (`_Stop`)."""
        if self.believed_done(perception):
            return "the goal holds in the perceived scene at the start"
        perception = self.perceptions[-1]
        while True:
            task = self.plan(perception)
            if not task.plan:
                return "the goal holds in the perceived scene"
            executed = len(self.executions)
            outcome = self.follow(task, perception)
            if outcome is not None:
                return outcome
            if any(record.effects.achieved for record in self.executions[executed:]):
                self.replans_in_a_row = 0  # the budget guards against being stuck
            self.replans += 1
            self.replans_in_a_row += 1
            if self.replans_in_a_row > self.config.max_replans:
                raise self.replans_used_up()
            perception = self.perceptions[-1]

    def follow(self, task: TaskRefinement, perception: PerceptionRecord) -> str | None:
        """Executes the refined plan; the reason when the goal holds, None to replan."""
        plan = list(task.plan)
        refined = list(task.refinement.actions)
        position, carried = 0, 0  # strokes already made of the action at `position`
        perceived = perception.scene
        while position < len(refined):
            action = refined[position]
            index = position
            stroke, planned = carried + 1, carried + action.stroke_count
            try:
                execution = self.execute(action, perception, tuple(plan[index + 1:]))
            except ActionRefused as refused:  # nothing moved
                again = self.in_strokes_instead(task, action, refused, perception,
                                                plan[index:], carried)
                if again is None:  # plan without it from here
                    self.refuse(action, refused, perception)
                    return None
                task = again
                plan, refined, position = list(task.plan), list(again.refinement.actions), 0
                continue
            perception = self.look_after(action, index, execution)
            self.remember(action, execution, perceived, perception.scene)
            self.forbid_if_stuck(action, execution, perceived, perception)
            perceived = perception.scene
            done = self.believed_done(perception)
            perception = self.perceptions[-1]  # a close call was looked at again
            perceived = perception.scene
            rest = plan[index + 1:]
            last = position + 1 == len(refined)
            check, still, pending, keep, verdict = self.judge_execution(
                action, execution, perception, rest, done, stroke, planned, last)
            self.executions.append(ExecutionRecord(
                len(self.executions) + 1, len(self.rounds) - 1, index, action.action,
                action, execution, perception, check, done, verdict, self.hidden,
                stroke=stroke, strokes_planned=planned))
            if done:
                return (f"the goal {normal_goal(self.context.goal_text)} holds after "
                        f"{len(self.executions)} actions")
            going_on = pending is not None and pending.go_on
            if not going_on and (pending is not None or not (check.achieved and still.valid)):
                return None
            if keep:
                position, carried = position + 1, 0
                continue
            todo = plan[index:] if going_on else rest
            if not todo:
                return None
            context = self.refining_from(perception)
            again = refine_plan(todo, perceived,
                                next_stroke_context(context, stroke, action, perceived) if going_on
                               else context,
                                self.planning_rng, perception.support, hidden=self.hidden)
            task = dataclasses.replace(task, status=again.status, plan=tuple(todo),
                                       refinement=again, episodes=(), reason=again.reason,
                                       failed_at=again.failed_at, time_s=again.time_s)
            self.rounds.append(PlanningRound("next stroke" if going_on else "re-refine",
                                             len(self.executions), task))
            if again.status is not RefinementStatus.SOLVED:
                if again.status is RefinementStatus.TIME_LIMIT:
                    raise _Stop(RunStatus.TIME_LIMIT, again.reason)
                return None
            plan, refined, position = list(todo), list(again.actions), 0
            carried = stroke if going_on else 0
        return None

    def result(self, status: RunStatus, reason: str, failed_at: int | None = None
               ) -> RunResult:
        return RunResult(
            status, reason, self.scenario, self.seed, self.options,
            self.effects.name if self.effects is not None else "none", self.effects_reason,
            self.config.samples_per_action, self.body.note, None, None,
            tuple(self.perceptions), tuple(self.rounds), tuple(self.executions), self.replans,
            failed_at, time.monotonic() - self.t0, tuple(self.refusals),
            identity_notes=self.identity_notes,
        )


def run_scenario(scenario: Scenario, options: RunOptions = DEFAULT_OPTIONS) -> RunResult:
    """Runs the whole pipeline on `scenario` (see the module docstring), then scores it in
    the true world (`planner.execution.scorer`). Bad input raises `InputError`; every other outcome
    is a `RunResult`."""
    prefetch_learned_model(options.effects)
    world = SimWorld(scenario, options.executor)
    oracle = (OracleSensor(world) if options.perception == "oracle"
              or scenario.perception.mode == GROUND_TRUTH_MODE else None)
    run = _Run(scenario, options, RobotBody(world), oracle)
    result = run.run()
    result = dataclasses.replace(result, scenario=scenario)
    return score_run(world, result, run.context, run.hidden)
