"""Scenes drawn from the perception's uncertainty, to try pushes in before doing them.

One prediction in the perceived (mean) scene can keep a push that topples a stack in the
world when the push is on a knife edge: in cereal-push-supported, seed 2, the one push
valid of 256 left the tray 2 cm closer to its tipping edge in the perceived scene, and in
the world everything fell. So a few scenes are drawn from the geometry distributions the
support extraction used (thesis §3.3.2, Algorithm 3), and kept when they rest on their own
(settling leaves them where they were drawn). Refinement judges the first action's valid
candidates in them too (`planner.refinement.action_attempts`: a candidate that topples something in
one is rejected, so the second round looks for others), and the robot dry-runs the chosen
push in them before doing it (`sampled_dry_runs`), aimed as it aims it, by the perceived
geometry.
"""

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from perception.physics_priors import PhysicsPriors
from perception.scene import Scene
from perception.support import GeometryDistribution, draw_scene_samples
from perception.support_graph import SupportGraph
from planner.pddl.symbolic import GroundAction
from planner.refinement.candidate_judging import judge_candidate
from planner.refinement.push_sampling import PushCandidate
from planner.refinement.refinement_context import RefinementContext
from planner.refinement.refinement_types import Rejection

__all__ = ["SampledDryRuns", "drawn_scenes", "resting_drawn_scenes", "sampled_dry_runs",
           "scenes_close"]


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
                 rng: np.random.Generator, count: int,
                 priors: PhysicsPriors | None = None) -> list[Scene]:
    """`count` scenes like `perceived`, each object's primitive and pose drawn from its
    distribution (objects without one stay as perceived), and with `priors` its mass (for
    the drawn size) and friction drawn from them; without, masses and friction stay."""
    known = {name: d for name, d in distributions.items()
             if name in {obj.name for obj in perceived.objects}}
    if count < 1 or not known:
        return []
    samples = draw_scene_samples(perceived.table, known, rng, count)
    scenes = []
    for k in range(count):
        drawn = {name: samples.geometry[i][k] for i, name in enumerate(samples.names)}
        objects = []
        for obj in perceived.objects:
            if obj.name in drawn:
                obj = dataclasses.replace(obj, primitive=drawn[obj.name].primitive,
                                          pose=drawn[obj.name].pose)
            if priors is not None:
                obj = dataclasses.replace(obj, mass_kg=priors.sample_mass_kg(obj.primitive, rng),
                                          friction=priors.sample_friction(rng))
            objects.append(obj)
        scenes.append(Scene(perceived.table, tuple(objects)))
    return scenes


def resting_drawn_scenes(perceived: Scene, distributions: Mapping[str, GeometryDistribution],
                         rng: np.random.Generator, count: int, tolerance_m: float,
                         tolerance_rad: float, priors: PhysicsPriors | None = None
                         ) -> tuple[Scene, ...]:
    """Of `count` drawn scenes, those that settle (in MuJoCo, without the robot) within
    the tolerances of where they were drawn, as settled."""
    from robot.settle import RestCriteria, settle
    from robot.world import build_world

    kept = []
    for scene in drawn_scenes(perceived, distributions, rng, count, priors):
        world = build_world(scene)
        data = world.new_data()
        settle(world, data, RestCriteria(max_time_s=1.0))
        settled = world.current_scene(data)
        if scenes_close(scene, settled, tolerance_m, tolerance_rad):
            kept.append(settled)
    return tuple(kept)


@dataclass(frozen=True)
class SampledDryRuns:
    """The robot's dry runs of one push in drawn scenes."""

    scenes: int
    judged: int
    """Scenes in which the arm reached the push."""
    toppled: tuple[str, ...]
    """What fell in each judged scene where something did."""

    @property
    def robust(self) -> bool:
        return not self.toppled

    def describe(self) -> str:
        if self.robust:
            return (f"nothing fell in dry runs in {self.judged} scenes drawn from the "
                    "perception's uncertainty")
        return (f"in {len(self.toppled)} of {self.judged} scenes drawn from the perception's "
                f"uncertainty: {self.toppled[0]}")


def sampled_dry_runs(body, plan, candidate: PushCandidate, scenes: Sequence[Scene],
                     action: GroundAction, rest: Sequence[GroundAction],
                     context: RefinementContext, support: SupportGraph) -> SampledDryRuns:
    """Dry runs of the robot's push `plan` for `candidate` (planned in the perceived
    scene) in each of `scenes` (resting drawn scenes); `body` is the run's `RobotBody`."""
    from concurrent.futures import ThreadPoolExecutor

    from prediction.push.simulate import simulation_threads
    from robot.skills.push import PushStatus

    judged, toppled = 0, []
    # independent simulations, each in a world of its own: MuJoCo steps them side by side
    with ThreadPoolExecutor(max(1, min(simulation_threads(), len(scenes)))) as pool:
        runs = list(pool.map(lambda scene: body.dry_run(plan, scene), scenes))
    for start, outcome, after in runs:
        if outcome.status is PushStatus.NO_TRAJECTORY:
            continue
        judged += 1
        verdict = judge_candidate(candidate, after, start, action, rest, context, support)
        if verdict.rejection is Rejection.FELL:
            toppled.append(verdict.detail)
    return SampledDryRuns(len(scenes), judged, tuple(toppled))
