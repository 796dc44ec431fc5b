"""What a `stacktamp run` records: options, perceptions, planning rounds, executed
actions and the result (`planner.execution.executive` fills them in; `planner.reporting.report`
writes them)."""

from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

from perception.errors import InputError
from perception.scene import Scene
from perception.support import GeometryDistribution
from perception.support_graph import SupportGraph
from planner.abstraction.grounding import NOTHING_HIDDEN, EffectCheck, HiddenState
from planner.pddl.symbolic import GroundAction
from planner.refinement.plan_refinement import CandidateEvaluation, RefinedAction, TaskRefinement
from planner.scenario.loading import Scenario

__all__ = ["EXECUTORS", "STROKES_INSTEAD", "ExecutionRecord", "PerceptionRecord", "PlanningRound",
           "PushExecution",
           "ActionRefused", "RunOptions", "RunResult", "RunScore", "RunStatus", "RunStopped"]

EXECUTORS = ("robot", "hand")
PERCEPTIONS = ("robot", "oracle")
"""`robot`: the robot's own perception (auto segmentation, colour identity, estimated
physics); `oracle`: the renderer's object ids and the true masses, frictions and centres
of mass (an ablation, named in every report)."""


class RunStatus(Enum):
    """How a run ended (STYLE.md: "refinement failed at action k", "execution diverged")."""

    SUCCEEDED = "succeeded"
    PLANNING_FAILED = "planning failed"
    REFINEMENT_FAILED = "refinement failed"
    UNSUPPORTED_ACTION = "unsupported action"
    EXECUTION_DIVERGED = "execution diverged"
    PERCEPTION_FAILED = "perception failed"
    TIME_LIMIT = "time limit"


@dataclass(frozen=True)
class RunOptions:
    seed: int | None = None
    """None: the scenario's seed."""
    effects: str = "auto"
    """Effect model for refinement: auto | simulated | learned
    (`planner.refinement.effect_models.resolve_effects`)."""
    check_top_k: int = 8
    """With learned effects: the best valid candidates simulated this many at a time
    (`RefinementConfig.check_top_k`); 0: the learned model's verdict alone."""
    model_path: Path | None = None
    samples_per_action: int | None = None
    """None: the scenario's planner.samples_per_action."""
    executor: str = "robot"
    """robot: every action by the robot's arms (a push none of whose valid candidates it
    can do is refused and replanned); hand: the floating paddle pushes (an ablation for
    prediction experiments, never a fallback)."""
    perception: str = "robot"
    """`PERCEPTIONS`: the robot's own perception, or the oracle ablation."""
    time_limit_s: float = 600.0
    goal_margin_m: float = 0.01
    """A goal decision that moving one goal object this far would flip is looked at again
    (`planner.abstraction.belief.goal_is_close`)."""
    follow_tolerance_m: float = 0.02
    """Pushes refined ahead are kept while every perceived object is this close to the
    predicted pose (and turned less than `follow_tolerance_rad`)."""
    follow_tolerance_rad: float = 0.17
    robot_alternatives: int = 5
    """Next-best valid candidates tried with the robot when it cannot do the best
    (`planner.execution.action_execution.robot_tries`)."""
    alternative_spread_rad: float = 0.35
    """Those alternatives are first the best of each push direction this far (20°) from the
    ones taken: pushes of one direction tend to fail the arm the same way."""
    secured_alternatives: int = 12
    """The same for secured pushes, where trying costs only planning (nothing has moved
    when the arms find no push or secure pose, or the move to the push would hit the pile)."""
    views: int = 2
    """2: a second look where a look leaves support in doubt
    (`planner.execution.perceiving._look_again`); 1: one view per look."""
    drawn_scenes: int = 4
    """Scenes drawn from the perception's uncertainty after each look (those that rest on
    their own are kept): refinement rejects the first action's candidates that topple
    something in one, and the robot dry-runs the chosen push in them before doing it
    (`planner.refinement.drawn_scenes`). 0: the perceived scene alone."""

    def __post_init__(self) -> None:
        if self.check_top_k < 0:
            raise InputError(f"--check: found {self.check_top_k}, expected an integer >= 0")
        if self.executor not in EXECUTORS:
            raise InputError(f"--executor: found {self.executor!r}, expected one of: "
                             f"{', '.join(EXECUTORS)}")
        if self.perception not in PERCEPTIONS:
            raise InputError(f"--perception: found {self.perception!r}, expected one of: "
                             f"{', '.join(PERCEPTIONS)}")
        if not self.time_limit_s > 0:
            raise InputError(f"--time-limit: found {self.time_limit_s}, expected seconds > 0")
        if self.samples_per_action is not None and self.samples_per_action < 1:
            raise InputError(f"--samples: found {self.samples_per_action}, expected an "
                             "integer >= 1")
        if self.seed is not None and self.seed < 0:
            raise InputError(f"--seed: found {self.seed}, expected an integer >= 0")
        if not isinstance(self.drawn_scenes, int) or self.drawn_scenes < 0:
            raise InputError(f"--drawn-scenes: found {self.drawn_scenes}, expected an "
                             "integer >= 0")


DEFAULT_OPTIONS = RunOptions()

GROUND_TRUTH_MODE = "ground_truth"


@dataclass(frozen=True)
class PerceptionRecord:
    """What the robot saw at one moment."""

    step: int
    """Number of actions executed before."""
    mode: str
    scene: Scene = field(repr=False)
    """The perceived scene: mean primitives; masses, friction and centres of mass estimated
    from the physics priors (`perception.physics_priors`), or true with the oracle."""
    support: SupportGraph = field(repr=False)
    skipped: tuple[str, ...]
    warnings: tuple[str, ...]
    """Warnings of the pipeline, and the looks taken again after an implausible fit."""
    time_s: float
    distributions: Mapping[str, GeometryDistribution] = field(default_factory=dict, repr=False)
    """Each perceived object's geometry distribution (what P(SUPP) was estimated from)."""
    identity: tuple[str, ...] = ()
    """How segments were named: splits, joins, look-alikes, unknown obstacles, not seen."""
    second_look: Mapping | None = None
    """Where support was in doubt: the doubts, and the second view with the support edges it
    changed (`planner.execution.perceiving._look_again`); None without a second look's
    check (one view, the oracle)."""
    second_look_views: tuple = field(default=(), repr=False)
    """With a second look: the colour image (H, W, 3) of each view, first view first."""


STROKES_INSTEAD = "so the action is done in strokes instead"
"""How a refusal that led to strokes ends (`RunResult.refusals`)."""


@dataclass(frozen=True)
class PlanningRound:
    """One round of planning and refinement, or of refining the rest of a plan again."""

    kind: str
    """"plan": symbolic planning and refinement (with its own replans); "re-refine": the
    rest of the plan refined again from the perceived scene after a push; "next stroke":
    the same action and the rest refined again after a stroke that was not the action's
    last (`planner.execution.stroke_following`); "strokes after refusal": the robot refused
    every straight push of the action it tried, so the action (in strokes only) and the
    rest were refined again."""
    step: int
    """Number of actions executed before."""
    task: TaskRefinement


@dataclass(frozen=True)
class PushExecution:
    """How one action (a push, a lift, a secured push or lift) was carried out."""

    executor: str
    """"robot" or "hand"."""
    detail: str
    """Arm, hand yaw and tracking, or why the floating hand was used."""
    candidate: CandidateEvaluation | None
    """The push executed (the chosen one, or the next-best the robot could do); None for
    a lift."""
    success: bool
    time_s: float
    dry_run: CandidateEvaluation | None = None
    """The robot's push simulated in the perceived scene before executing it (robot only)."""
    rejected: tuple[str, ...] = ()
    """Candidates the robot could not do, and why."""
    expected_scene: Scene | None = field(default=None, repr=False)
    """Lifts: the refined prediction (the scene without the lifted object)."""
    fall: str | None = None
    """Secured actions: what the securing hand's force sensor said (Algorithm 5)."""
    arm: str | None = None
    """The arm that pushed (robot pushes)."""
    yaw_rad: float | None = None
    """The hand's yaw relative to the push direction (robot pushes)."""

    @property
    def executor_text(self) -> str:
        """Who did it, for people: the floating hand is a stand-in, not the robot's hand."""
        return "the robot" if self.executor == "robot" else "a floating hand (not the robot)"

    @property
    def expected(self) -> Scene:
        """Where the objects should end: the dry run's outcome, else the effect model's."""
        if self.expected_scene is not None:
            return self.expected_scene
        return (self.dry_run or self.candidate).predicted


@dataclass(frozen=True)
class ExecutionRecord:
    """One executed action and what followed."""

    step: int
    """1-based count of executed actions in the run."""
    round: int
    """Index of the planning round (`RunResult.rounds`) the action belongs to."""
    plan_index: int
    """Index of the action in its round's plan."""
    action: GroundAction
    refined: RefinedAction = field(repr=False)
    execution: PushExecution
    perception: PerceptionRecord = field(repr=False)
    effects: EffectCheck
    """The action's effects in the perceived scene after the push."""
    believed_done: bool
    """The goal holds in the perceived scene (what the robot believed)."""
    verdict: str
    """What the executive did next, in plain language."""
    hidden: HiddenState = field(default=NOTHING_HIDDEN, repr=False)
    """What the robot recorded of unobservable facts after the action."""
    before: Scene | None = field(default=None, repr=False)
    """The true scene before the action (`planner.execution.scorer`, after the run)."""
    after: Scene | None = field(default=None, repr=False)
    """The true scene after it (the scorer's)."""
    goal_holds: bool = False
    """In the true world after the action (the scorer's)."""
    stroke: int = 1
    """Which stroke of its symbolic action this was (1: the first, or its only push)."""
    strokes_planned: int = 1
    """How many strokes the action had planned when this one was made."""


@dataclass(frozen=True)
class RunScore:
    """What was true: the scorer's verdict on one run."""

    goal_holds: bool
    """At the end, in the true world (clear-table: no object left on the table)."""
    detail: str

    @property
    def text(self) -> str:
        return ("the goal holds in the true world" if self.goal_holds
                else f"the goal does not hold in the true world: {self.detail}")


@dataclass(frozen=True)
class RunResult:
    status: RunStatus
    reason: str
    scenario: Scenario = field(repr=False)
    seed: int
    options: RunOptions
    effects_model: str
    effects_reason: str
    """Why that effect model (`resolve_effects`)."""
    samples_per_action: int
    executor_note: str
    """Which executor the run could use, and why."""
    initial_scene: Scene | None = field(repr=False)
    """The true scene after settling (the scorer's)."""
    final_scene: Scene | None = field(repr=False)
    perceptions: tuple[PerceptionRecord, ...]
    rounds: tuple[PlanningRound, ...]
    """Planning and refinement rounds, in order."""
    executions: tuple[ExecutionRecord, ...]
    replans: int
    """Replans after execution (refinement's own replans are in each round's task)."""
    failed_at: int | None
    """Plan action (0-based) that failed refinement or execution."""
    time_s: float
    refusals: tuple[tuple[int, str], ...] = ()
    """(actions executed before, why) for each action the robot refused (`ActionRefused`)."""
    score: RunScore | None = None
    """The scorer's verdict in the true world (`planner.execution.scorer`)."""
    identity_notes: tuple[str, ...] = ()
    """What loading noted about telling the objects apart (look-alikes, default colours)."""
    film: Any = field(default=None, repr=False, compare=False)
    """What the robot did, for the report's videos (`planner.reporting.action_film.Film`; the
    scorer's, from the world)."""

    @property
    def believed_done(self) -> bool:
        """The robot stopped because it saw the goal hold."""
        return self.status is RunStatus.SUCCEEDED

    @property
    def succeeded(self) -> bool:
        """The goal holds in the true world (the scorer's verdict)."""
        return self.believed_done and self.score is not None and self.score.goal_holds

    @property
    def outcome(self) -> str:
        """succeeded; believed done, but false; or the status that ended the run."""
        if self.succeeded:
            return "succeeded"
        if self.believed_done:
            return "believed done, but false"
        return self.status.value


class ActionRefused(Exception):
    """Nothing moved: the robot can do no push for an action that keeps everything standing
    in the scenes drawn from the perception's uncertainty, or its arms cannot do a lift
    (no grasp, no IK). The executive forbids the action there and replans."""

    def __init__(self, reason: str, swept: tuple[frozenset[str], ...] = (),
                 swept_regions: tuple[dict, ...] = ()) -> None:
        super().__init__(reason)
        self.reason = reason
        self.swept = swept
        """Per push the robot tried, the objects (PDDL names) its arms' motions would
        sweep (empty where something else stopped it): evidence of an obstruction."""
        self.swept_regions = swept_regions
        """Per push, for each object swept, where on the table the arm passed low enough
        to touch it (shapely geometry, m): what clearing that obstruction must leave."""


class RunStopped(Exception):
    """Ends a run early with a status and a reason (caught by `run_scenario`)."""

    def __init__(self, status: RunStatus, reason: str, failed_at: int | None = None) -> None:
        super().__init__(reason)
        self.status, self.reason, self.failed_at = status, reason, failed_at

