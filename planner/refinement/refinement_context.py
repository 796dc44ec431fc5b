"""What refinement needs besides the scene (`planner.refinement.plan_refinement`): its
settings, and the task, effect models and run state it refines in."""

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from perception.errors import InputError
from perception.scene import Scene
from planner.abstraction.grounding import DEFAULT_GROUNDING, OBSTRUCTS, GroundingConfig
from planner.pddl.domain import Domain
from planner.pddl.symbolic import DEFAULT_ENGINE, GroundAction
from planner.refinement.effect_models import EffectModel
from planner.refinement.push_sampling import SAMPLING, PushCandidate, SamplingConfig

if TYPE_CHECKING:
    from robot.gaze import FollowingGaze
    from robot.reach_map import ReachMap

__all__ = ["RefinementConfig", "RefinementContext", "TimeLimitReached"]


@dataclass(frozen=True)
class RefinementConfig:
    samples_per_action: int = 256
    max_backtracks: int = 3
    max_replans: int = 3
    max_other_motion_m: float = 0.03
    max_other_rotation_rad: float = 0.35
    max_reference_motion_m: float = 0.10
    effect_margin_m: float = 0.01
    rotation_weight_m_per_rad: float = 0.05
    travel_weight: float = 0.02
    robustness_weight: float = 0.5
    """Cost taken off per metre the pushed object ends inside the target region (or clear
    of the region it should leave), up to `robustness_cap_m`: execution is not exact."""
    robustness_cap_m: float = 0.05
    corridor_weight: float = 0.2
    """Cost added when the pushed object ends in the corridor the next push-to-side sweeps
    (the next target's footprint moved straight to its region): a lookahead that keeps the
    rest of the plan's pushes free, which the symbolic check cannot see."""
    check_top_k: int = 8
    """With a checking model (`RefinementContext.checker`, MuJoCo behind the learned
    model): the valid candidates are simulated this many at a time, cheapest first, and
    only those that stay valid count; when none does (or the model found none valid), all
    candidates are judged by the checker. 0: the effect model's verdict alone (Algorithm 6)."""
    check_rounds: int = 4
    check_enough: int = 2
    """Checking stops once this many candidates stayed valid (or after `check_rounds`);
    likewise, only the cheapest valid candidates are judged in the drawn scenes, until this
    many topple nothing there (the robot dry-runs each push it tries in them anyway)."""
    reach: "ReachMap | None" = None
    """Where the executing robot's hands reach (`robot.reach_map`): a candidate no arm can
    follow is rejected before its effects are predicted; None: anywhere (the floating
    hand of `--executor hand`)."""
    view: "FollowingGaze | None" = None
    """Where the robot's camera looks (`robot.gaze.FollowingGaze`): a candidate after which
    the next look (the head turned to follow the objects, where the neck can, in up to
    `max_look_views` views) would see less than `view_share` of an object's footprint, at
    its bottom or at its top, inside the central `view_margin` of any one of its images,
    where the look at the start saw at least that much, is rejected; None: no such check."""
    view_margin: float = 0.95
    view_share: float = 0.95
    """Measured on the robot's own perception (docs/DESIGN.md §6), moving one box toward
    the near edge: fitted within 0.4 cm, its base on the table, while 0.96 of the footprint
    at its bottom (and all at its top) was seen; with 0.82 and 0.77 seen at the bottom the
    fit lost the box's lower part (its bottom 8-9 cm above the table)."""
    max_look_views: int = 3
    """Where no single aim of the head sees every object, a look takes up to this many views,
    each turned to a group of them (`robot.gaze.FollowingGaze.cameras_for`), and fuses
    them; the view check judges the next look the same way. 1: one view, aimed at the
    centre of them all."""
    diversity_m: float = 0.03
    second_round: bool = True
    """When no candidate is valid, sample as many again around the best near misses."""
    second_round_seeds: int = 8
    max_strokes: int = 2
    """push-to-side and make-side-free: when no single straight push is valid, refinement
    looks for this many straight strokes in a row (`planner.refinement.push_strokes`); 1: one push
    per action (Algorithm 6)."""
    stroke_seeds: int = 6
    """First strokes (and, for a third stroke, first pairs) that further strokes are
    sampled from; `samples_per_action` further strokes are shared among them."""
    max_tilt_rad: float = 0.35
    """An object tilted more than this (20°) has toppled."""
    pushed_min_m: float = 0.02
    """push / push-secured (robot-actions): `(pushed a)` needs a to move this far."""
    planner_timeout_s: float = 30.0
    engine: str = DEFAULT_ENGINE
    grounding: GroundingConfig = DEFAULT_GROUNDING
    sampling: SamplingConfig = SAMPLING

    def __post_init__(self) -> None:
        if self.samples_per_action < 1:
            raise InputError(f"samples per action: found {self.samples_per_action}, expected "
                             "an integer >= 1")
        for name in ("max_backtracks", "max_replans"):
            if getattr(self, name) < 0:
                raise InputError(f"{name}: found {getattr(self, name)}, expected >= 0")
        for name in ("max_strokes", "stroke_seeds", "check_enough"):
            if getattr(self, name) < 1:
                raise InputError(f"{name}: found {getattr(self, name)}, expected >= 1")


class TimeLimitReached(Exception):
    """The refinement's wall-clock deadline passed."""


@dataclass(frozen=True)
class RefinementContext:
    """What refinement needs besides the scene: the task, the effect model, the settings."""

    domain: Domain
    domain_path: Path
    goal_text: str
    """The goal formula, PDDL."""
    effects: EffectModel
    config: RefinementConfig = RefinementConfig()
    deadline_s: float | None = None
    """`time.monotonic()` after which refinement stops with TIME_LIMIT."""
    checker: EffectModel | None = None
    """Simulates the best candidates the effect model judged valid (`check_top_k`)."""
    drawn_from: Scene | None = field(default=None, repr=False)
    """The scene `drawn_scenes` were drawn around (the perceived one)."""
    drawn_scenes: tuple[Scene, ...] = field(default=(), repr=False)
    """Scenes drawn from the perception's uncertainty that rest on their own
    (`planner.refinement.drawn_scenes`): an action refined from `drawn_from` keeps only the
    candidates that topple nothing in any of them."""
    first_straight_refused: bool = False
    """The robot refused the plan's first action as a straight push (no arm could do the
    best candidates, or its dry runs broke them): that action is refined in strokes only,
    its straight candidates rejected (`Rejection.REFUSED`)."""
    first_max_strokes: int | None = None
    """The plan's first action takes at most this many strokes (the executive's limit per
    action, after strokes it already made; `planner.execution.stroke_following`); None: as
    `config.max_strokes`."""
    first_planned: "PushCandidate | None" = None
    """The stroke planned next for the plan's first action, moved with its object to
    where the camera saw it (`planner.execution.stroke_following`): judged with the
    freshly sampled candidates, so that the plan it belongs to stays open."""
    arm_regions: dict[tuple[str, ...], object] = field(default_factory=dict, repr=False)
    """Per `obstructs` fact the robot's arm showed, where the arm passed low enough to
    touch the obstacle (`Obstruction.arm_region`): its clear-path leaves that region too."""

    def region_to_clear(self, action: GroundAction):
        """The arm's region the clear-path `action` must also leave, or None (any other
        action: its arguments are no obstruction's)."""
        if not self.arm_regions or action.name != "clear-path":
            return None
        return self.arm_regions.get((OBSTRUCTS, *action.args))

    @classmethod
    def create(cls, domain_path: Path, goal: str, effects: EffectModel,
               config: RefinementConfig = RefinementConfig(),
               deadline_s: float | None = None,
               checker: EffectModel | None = None) -> "RefinementContext":
        return cls(Domain.from_file(domain_path), Path(domain_path), goal, effects, config,
                   deadline_s, checker)

    def check_time(self) -> None:
        if self.deadline_s is not None and time.monotonic() > self.deadline_s:
            raise TimeLimitReached

    def remaining_s(self) -> float:
        return np.inf if self.deadline_s is None else self.deadline_s - time.monotonic()
