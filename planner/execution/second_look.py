"""Looking again where one look leaves support in doubt (issue 21): the doubtful objects of
the first look's support estimate (`perception.support.doubt`), the reachable view that sees
them best (`robot.viewpoints`), and the fused perception of both views."""

import time
from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from perception.parameters import LOOK_AGAIN, LookAgainParameters
from perception.scene import Table
from perception.support.doubt import Doubt, doubtful_region_points, in_doubt, support_doubts
from perception.support.resting import RESTING, RestingParameters
from perception.support_graph import SupportGraph
from planner.execution.perception_pipeline import Perception, perceive_again, seen_scene
from robot.depth_camera import FreeCamera
from robot.viewpoints import ViewChoice, choose_view
from robot.world import World

VIEW_COUNTS = (1, 2)
"""`--views`: one look (the thesis's protocol, the default) or a second look under doubt."""


@dataclass(frozen=True)
class ViewPlan:
    """What a look left in doubt and the view chosen to see it (the part of a second look
    that the evaluation's and the run's share)."""

    doubts: tuple[Doubt, ...]
    choice: ViewChoice | None
    """None: nothing was in doubt enough to look for a view."""

    @property
    def looked(self) -> bool:
        return self.choice is not None and self.choice.candidate is not None

    def to_json(self, seconds: float,
                changes: list[tuple[str, str, float, float]] | None = None) -> dict:
        """The report's entry; `changes`: the support edges the second look changed."""
        entry: dict = {"looked_again": self.looked, "seconds": round(seconds, 3),
                       "doubts": [{"object": d.name, "score": round(d.score, 3),
                                   "reasons": list(d.reasons)} for d in self.doubts]}
        if self.choice is not None:
            entry |= {"candidates": self.choice.candidates,
                      "doubtful_region_seen_first": round(self.choice.first_share, 3),
                      "doubtful_region_seen_best": round(self.choice.best_share, 3)}
        if self.looked:
            candidate = self.choice.candidate
            entry |= {"view": candidate.label,
                      "eye_m": [round(v, 4) for v in candidate.camera.eye_m],
                      "target_m": [round(v, 4) for v in candidate.camera.target_m]}
        if changes is not None:
            entry["changed_edges"] = [{"supporter": a, "supported": b, "p_before": round(p0, 3),
                                       "p_after": round(p1, 3)} for a, b, p0, p1 in changes]
        return entry


def plan_second_view(graph: SupportGraph, distributions: Mapping, completed_m: Mapping,
                     unrested: Mapping, table: Table, robot: str, first_camera: FreeCamera,
                     parameters: LookAgainParameters = LOOK_AGAIN) -> ViewPlan:
    """The doubts of a look (its support `graph`, fits `distributions`, resting completions
    `completed_m`) and, where one is worth a second look, the reachable view that sees the
    doubtful space best, judged on the fits as seen before the resting prior (`unrested`,
    `seen_scene`)."""
    doubts = support_doubts(graph, distributions, parameters, completed_m=completed_m)
    worth = in_doubt(doubts, parameters)
    if not worth:
        return ViewPlan(doubts, None)
    belief = seen_scene(unrested, distributions, table)
    regions = [(doubtful_region_points(belief, d), d.score) for d in worth]
    return ViewPlan(doubts, choose_view(belief, robot, first_camera, regions,
                                        parameters.min_gain))


@dataclass(frozen=True)
class SecondLook:
    """What the second look found and did; `perception` is the fused one, or the first
    where the robot did not look again."""

    plan: ViewPlan
    perception: Perception
    seconds: float

    @property
    def doubts(self) -> tuple[Doubt, ...]:
        return self.plan.doubts

    @property
    def choice(self) -> ViewChoice | None:
        return self.plan.choice

    @property
    def looked(self) -> bool:
        return self.plan.looked

    def to_json(self) -> dict:
        return self.plan.to_json(self.seconds)


def look_again_if_in_doubt(
    world: World, data: mujoco.MjData, rng: np.random.Generator, first: Perception,
    graph: SupportGraph, robot: str, first_camera: FreeCamera,
    noise: str, max_inlier_fits: bool = False,
    resting: RestingParameters | None = RESTING,
    parameters: LookAgainParameters = LOOK_AGAIN,
) -> SecondLook:
    """The second look of a perception (oracle segmentation) whose support `graph` has
    objects in doubt, from the view `plan_second_view` chooses; the first perception
    unchanged where nothing is in doubt or no view sees enough more."""
    t0 = time.perf_counter()
    plan = plan_second_view(graph, dict(first.objects), dict(first.completed_m),
                            first.unrested_objects or first.objects, world.scene.table, robot,
                            first_camera, parameters)
    perception = first
    if plan.looked:
        perception = perceive_again(world, data, rng, first, plan.choice.candidate.camera,
                                    noise, resting=resting, max_inlier_fits=max_inlier_fits)
    return SecondLook(plan, perception, time.perf_counter() - t0)


def changed_edges(before: SupportGraph, after: SupportGraph, threshold: float = 0.5
                  ) -> list[tuple[str, str, float, float]]:
    """The (supporter, supported, P before, P after) of every pair whose edge is claimed
    (P >= `threshold`) in one graph and not in the other."""
    pairs = dict.fromkeys([(e.supporter, e.supported) for e in (*before.edges, *after.edges)])
    changes = []
    for supporter, supported in pairs:
        p0, p1 = before.probability(supporter, supported), after.probability(supporter, supported)
        if (p0 >= threshold) != (p1 >= threshold):
            changes.append((supporter, supported, p0, p1))
    return changes
