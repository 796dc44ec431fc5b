"""The robot's push dry-run in scenes drawn from the perception's uncertainty.

One dry run in the perceived (mean) scene can keep a push that topples a stack in the real
world when the push is on a knife edge: in cereal-push-supported, seed 2, the one push
valid in the perceived scene left the tray 2 cm closer to its tipping edge there, and in
the world everything fell. So the push is also dry-run in a few scenes drawn from the
geometry distributions the support extraction used (thesis §3.3.2, Algorithm 3), aimed
as the robot aims it (by the perceived geometry), and refused when something topples or
leaves the table in one of them. A drawn scene that does not rest on its own (it settles
away from where it was drawn) or in which the arm cannot reach the push says nothing
about the push and is left out.
"""

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from perception.scene import Scene
from perception.support import GeometryDistribution, draw_scene_samples
from perception.support_graph import SupportGraph
from planner.candidate_judging import judge_candidate
from planner.push_sampling import PushCandidate
from planner.refinement import RefinementContext
from planner.refinement_types import Rejection
from planner.symbolic import GroundAction

__all__ = ["SampledDryRuns", "drawn_scenes", "sampled_dry_runs", "scenes_close"]


def scenes_close(expected: Scene, observed: Scene, tolerance_m: float,
                 tolerance_rad: float) -> bool:
    """Whether every observed object is within `tolerance_m` (horizontally) and
    `tolerance_rad` of where `expected` has it (an object missing there is not)."""
    for obj in observed.objects:
        try:
            wanted = expected.object(obj.name)
        except KeyError:
            return False
        if np.linalg.norm(obj.pose.position_m[:2] - wanted.pose.position_m[:2]) > tolerance_m:
            return False
        relative = wanted.pose.rotation.T @ obj.pose.rotation
        angle = np.arccos(np.clip((np.trace(relative) - 1.0) / 2.0, -1.0, 1.0))
        if angle > tolerance_rad:
            return False
    return True


def drawn_scenes(perceived: Scene, distributions: Mapping[str, GeometryDistribution],
                 rng: np.random.Generator, count: int) -> list[Scene]:
    """`count` scenes like `perceived`, each object's primitive and pose drawn from its
    distribution (masses and friction stay; objects without one stay as perceived)."""
    known = {name: d for name, d in distributions.items()
             if name in {obj.name for obj in perceived.objects}}
    if count < 1 or not known:
        return []
    samples = draw_scene_samples(perceived.table, known, rng, count)
    scenes = []
    for k in range(count):
        drawn = {name: samples.geometry[i][k] for i, name in enumerate(samples.names)}
        scenes.append(Scene(perceived.table, tuple(
            dataclasses.replace(obj, primitive=drawn[obj.name].primitive,
                                pose=drawn[obj.name].pose) if obj.name in drawn else obj
            for obj in perceived.objects)))
    return scenes


@dataclass(frozen=True)
class SampledDryRuns:
    """The dry runs of one push in drawn scenes."""

    drawn: int
    judged: int
    """Drawn scenes that rested on their own and in which the arm reached the push."""
    toppled: tuple[str, ...]
    """What fell in each judged scene where something did."""

    @property
    def robust(self) -> bool:
        return not self.toppled

    def describe(self) -> str:
        if self.robust:
            return (f"nothing fell in {self.judged} of {self.drawn} scenes drawn from the "
                    "perception's uncertainty (the others did not rest or were out of reach)")
        return (f"in {len(self.toppled)} of {self.judged} scenes drawn from the perception's "
                f"uncertainty {self.toppled[0]}")


def sampled_dry_runs(world, candidate: PushCandidate, perceived: Scene,
                     distributions: Mapping[str, GeometryDistribution],
                     rng: np.random.Generator, count: int, action: GroundAction,
                     rest: Sequence[GroundAction], context: RefinementContext,
                     support: SupportGraph, tolerance_m: float,
                     tolerance_rad: float) -> SampledDryRuns:
    """Dry runs of the robot's push for `candidate` (aimed by `perceived`) in `count` scenes
    drawn from `distributions`; `world` is the run's `SimWorld`. A drawn scene counts when
    settling keeps it within the tolerances of where it was drawn."""
    from robot.skills.push import PushStatus

    scenes = drawn_scenes(perceived, distributions, rng, count)
    judged, toppled = 0, []
    for scene in scenes:
        start, outcome, after = world.dry_run_in(candidate, perceived, scene)
        if outcome.status is PushStatus.NO_TRAJECTORY or \
                not scenes_close(scene, start, tolerance_m, tolerance_rad):
            continue
        judged += 1
        verdict = judge_candidate(candidate, after, start, action, rest, context, support)
        if verdict.rejection is Rejection.FELL:
            toppled.append(verdict.detail)
    return SampledDryRuns(len(scenes), judged, tuple(toppled))
