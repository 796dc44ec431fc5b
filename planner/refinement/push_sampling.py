"""Sampling push parameters for a symbolic push action (thesis §5.2.1, Algorithm 6).

A candidate is the thesis's a = (d, e): a horizontal direction d (a yaw angle) and the
point e where the hand's front face stops (`prediction.push.PushAction`). The thesis
samples e near the target's centre and d uniformly; here each candidate first draws where
the pushed object should end up and aims the push there, with noise (fewer wasted):

- ``(push-to-side ?tgt ?obj ?s)``: a goal point for tgt's centre, uniform in
  region(obj, s); d is the yaw from tgt's centre to it plus Gaussian noise.
- ``(make-side-free ?clr ?obj ?s)``, ``(push-out-of-side ?clr ?obj ?s)``: a yaw within
  ±90° of the direction from obj to clr (away from obj) and a travel that takes clr's
  bounding box out of region(obj, s) plus a random extra distance.
- ``(clear-path ?c ?tgt ?obj ?s)``: c pushed out of the path of the straight push of tgt
  to region(obj, s) (`push_path`): a yaw within ±`clear_spread_rad` of the direction from
  the path's axis to c, and a travel that takes c's footprint past the path's edge plus a
  random extra distance. Where the robot's arm showed the obstruction (`arm_region`, on
  the table top), c must leave the arm's region too: a uniform yaw and a travel past the
  far edge of the hull of path and region, plus a random extra distance.
- ``(push ?a ?b ?h)``, ``(push-secured ?a ?b ?h ?hs)`` (robot-actions): a uniform yaw and
  a travel uniform in `free_travel_m`; the effect, ``(pushed ?a)``, asks only that a moves.

The travel t along d gives e = c + d (t - r) + l (c: the object's centre, r: its extent
behind c along d, where the hand meets it, l: a small sideways offset). The hand is
`push_height_m` above the bottom of an object on the table, higher on a pile
(`hand_height_m`).
"""

from dataclasses import dataclass

import numpy as np
import shapely
import shapely.affinity
from shapely.geometry import Polygon

from perception.errors import InputError
from perception.scene import Scene, SceneObject
from planner.abstraction.grounding import DEFAULT_GROUNDING, GroundingConfig, side_region
from planner.action_bindings import Refinement, Skill, bind, bound_or_none, names_of
from planner.pddl.symbolic import GroundAction
from planner.refinement.effect_models import PADDLE_HAND
from prediction.push import PushAction
from robot.skills.push import PUSH

__all__ = ["PUSH_ACTIONS", "SAMPLING", "PushCandidate", "SamplingConfig", "UnsupportedAction",
           "candidate_along", "cleared_path", "moved_object", "push_path", "hand_height_m",
           "sample_candidates", "sample_detours"]

PUSH_ACTIONS = names_of(skill=Skill.PUSH)
"""Symbolic actions realized by pushing the object they move."""


class UnsupportedAction(InputError):
    """A plan action that no push realizes (lifting, securing, ...)."""


@dataclass(frozen=True)
class SamplingConfig:
    yaw_noise_rad: float = 0.3
    """Standard deviation of d around the aimed direction (push-to-side)."""
    away_spread_rad: float = np.pi / 2
    """make-side-free: d within ± this of the direction from obj to clr."""
    lateral_fraction: float = 0.3
    """e is offset sideways by up to this fraction of the object's half width."""
    push_height_m: float = 0.05
    """Hand frame (centre of the palm's front face) above the bottom of an object on the
    table (the paddle's fingers, below the palm, pass through the table: it does not
    collide with the hand)."""
    on_table_tolerance_m: float = 0.005
    """An object whose bottom is within this of the table top rests on the table (a
    perceived bottom is within a few millimetres of it; a thinner sheet is ignored)."""
    clear_extra_m: tuple[float, float] = (0.03, 0.12)
    """make-side-free, clear-path: travel past the point where the pushed object's box
    leaves the region (the path)."""
    clear_spread_rad: float = np.pi / 3
    """clear-path (the path alone, no arm's region): d within ± this of the direction from
    the path's axis to the obstacle."""
    path_behind_m: float = 0.10
    """clear-path: the path reaches this far behind the target, where the hand starts (the
    push skill's approach offset, `robot.skills.push.PUSH`)."""
    travel_range_m: tuple[float, float] = (0.01, 0.40)
    """Travels outside this range are clipped into it."""
    correction_gain: float = 1.0
    """`resample_around`: the new aim is the old one plus this times (aim - predicted)."""
    resample_yaw_rad: float = 0.08
    resample_goal_m: float = 0.02
    free_travel_m: tuple[float, float] = (0.05, 0.12)
    """push / push-secured: the planned displacement of the pushed object."""
    detour_travel_m: tuple[float, float] = (0.05, 0.25)
    """`sample_detours`: the first stroke of a push in several strokes, in any direction."""

    def __post_init__(self) -> None:
        low, high = self.travel_range_m
        if not 0 < low < high:
            raise InputError(f"SamplingConfig.travel_range_m: found {self.travel_range_m}, "
                             "expected 0 < low < high (m)")


SAMPLING = SamplingConfig()


@dataclass(frozen=True)
class PushCandidate:
    """One sampled parametrization of a push action."""

    index: int
    """Position in the sampled batch."""
    moved: str
    """Scene name of the object the hand pushes."""
    push: PushAction
    travel_m: float
    """Planned displacement of the object along d."""
    goal_xy_m: tuple[float, float]
    """Where the sampler aimed the object's centre."""

    @property
    def yaw_rad(self) -> float:
        return self.push.yaw_rad

    def to_json(self) -> dict:
        return {
            "index": self.index, "moved": self.moved,
            "direction": [round(float(v), 4) for v in self.push.direction],
            "yaw_deg": round(float(np.degrees(self.yaw_rad)), 2),
            "end_m": [round(float(v), 4) for v in self.push.end_m],
            "travel_m": round(self.travel_m, 4),
            "goal_xy_m": [round(float(v), 4) for v in self.goal_xy_m],
        }


def moved_object(action: GroundAction, scene_names: dict[str, str]) -> str:
    """Scene name of the object a push action moves."""
    bound = bound_or_none(action)
    if bound is None or bound.binding.skill is not Skill.PUSH:
        raise UnsupportedAction(
            f"{action}: the executive realizes {', '.join(PUSH_ACTIONS)} by pushing; "
            f"{action.name} is not supported yet"
        )
    return scene_names.get(bound.moved, bound.moved)


def push_path(target: SceneObject, reference: SceneObject, side: str,
              grounding: GroundingConfig = DEFAULT_GROUNDING, behind_m: float = 0.0
              ) -> Polygon:
    """The ground the straight push of `target` to the centre of region(reference, side)
    sweeps: the hull of its footprint where it stands, `behind_m` further back (the hand's
    start) and at the region's centre."""
    goal = side_region(reference, side, grounding).centroid
    footprint = target.footprint()
    offset = np.array([goal.x - footprint.centroid.x, goal.y - footprint.centroid.y])
    parts = [footprint, shapely.affinity.translate(footprint, *offset)]
    length = float(np.linalg.norm(offset))
    if behind_m > 0 and length > 1e-9:
        parts.append(shapely.affinity.translate(footprint, *(-offset / length * behind_m)))
    return shapely.convex_hull(shapely.GeometryCollection(parts))


def cleared_path(action: GroundAction, scene: Scene, scene_names: dict[str, str],
                 grounding: GroundingConfig = DEFAULT_GROUNDING,
                 config: "SamplingConfig | None" = None, arm_region=None):
    """clear-path ?c ?tgt ?obj ?s: the path (`push_path`, with the hand's start) of the
    push-to-side ?tgt ?obj ?s it clears, in `scene`; with `arm_region` (where the robot's
    arm passed low enough to touch ?c, `Obstruction.arm_region`), the union of both."""
    config = config or SAMPLING
    bound = bind(action)
    target, reference = (scene.object(scene_names.get(a, a))
                         for a in (bound.pushed, bound.reference))
    path = push_path(target, reference, bound.side, grounding, config.path_behind_m)
    on_table = _on_table(arm_region, scene)
    return path if on_table is None else shapely.union(path, on_table)


def _on_table(arm_region, scene: Scene):
    """The part of `arm_region` over the table top (beside the robot, where the resting arm
    hangs, no object can be), or None when there is none."""
    if arm_region is None:
        return None
    on_table = arm_region.intersection(scene.table.top_polygon())
    return None if on_table.is_empty or on_table.area <= 0.0 else on_table


def extent_behind_m(obj: SceneObject, direction_xy: np.ndarray) -> float:
    """How far the object's footprint reaches behind its centre, against `direction_xy`."""
    corners = np.asarray(obj.footprint().exterior.coords)[:, :2]
    return float(np.max((corners - obj.pose.position_m[:2]) @ -direction_xy))


def _width_m(obj: SceneObject, lateral_xy: np.ndarray) -> float:
    corners = np.asarray(obj.footprint().exterior.coords)[:, :2]
    return float(np.max(np.abs((corners - obj.pose.position_m[:2]) @ lateral_xy)))


def _exit_travel_m(obj: SceneObject, region_bounds: tuple, direction_xy: np.ndarray) -> float:
    """Travel along `direction_xy` after which obj's bounding box no longer meets the region."""
    minx, miny, maxx, maxy = obj.footprint().bounds
    rminx, rminy, rmaxx, rmaxy = region_bounds
    needed = []
    for low, high, rlow, rhigh, d in ((minx, maxx, rminx, rmaxx, direction_xy[0]),
                                      (miny, maxy, rminy, rmaxy, direction_xy[1])):
        if high <= rlow or low >= rhigh:
            return 0.0  # already separated along this axis
        if d > 1e-9:
            needed.append((rhigh - low) / d)
        elif d < -1e-9:
            needed.append((high - rlow) / -d)
    return min(needed) if needed else np.inf


def hand_height_m(obj: SceneObject, table_top_z_m: float,
                  config: SamplingConfig = SAMPLING) -> float:
    """The hand frame's height for pushing `obj`. On the table: `push_height_m` above its
    bottom. On another object: high enough that the effect model's paddle (the robot's
    closed fingers-down hand) passes the robot's fingertip clearance over its bottom, as
    the push skill holds the fingers (`robot.skills.push`); at `push_height_m` it would
    scrape the supporter, which the robot's fingers never touch."""
    low = obj.bottom_z_m + config.push_height_m
    if obj.bottom_z_m <= table_top_z_m + config.on_table_tolerance_m:
        return low
    return max(low, obj.bottom_z_m + PUSH.fingertip_clearance_m - PADDLE_HAND.z_range_m[0])


def _push(obj: SceneObject, yaw: float, travel: float, lateral: float,
          config: SamplingConfig, table_top_z_m: float) -> PushAction:
    d = np.array([np.cos(yaw), np.sin(yaw)])
    side = np.array([-d[1], d[0]])
    centre = obj.pose.position_m[:2]
    end_xy = centre + d * (travel - extent_behind_m(obj, d)) + side * lateral
    z = hand_height_m(obj, table_top_z_m, config)
    return PushAction([d[0], d[1], 0.0], [end_xy[0], end_xy[1], z])


def candidate_along(index: int, moved: str, obj: SceneObject, yaw: float, travel: float,
                    goal_xy, rng: np.random.Generator, config: SamplingConfig,
                    table_top_z_m: float) -> PushCandidate:
    """The candidate pushing `obj` `travel` along `yaw`, its contact point shifted sideways
    by a random fraction (`lateral_fraction`) of the object's width across the push."""
    width = _width_m(obj, np.array([-np.sin(yaw), np.cos(yaw)]))
    lateral = float(rng.uniform(-1.0, 1.0) * config.lateral_fraction * width)
    push = _push(obj, yaw, travel, lateral, config, table_top_z_m)
    return PushCandidate(index, moved, push, travel, (float(goal_xy[0]), float(goal_xy[1])))


def sample_candidates(
    action: GroundAction,
    scene: Scene,
    scene_names: dict[str, str],
    rng: np.random.Generator,
    n: int,
    grounding: GroundingConfig = DEFAULT_GROUNDING,
    config: SamplingConfig = SAMPLING,
    arm_region=None,
) -> list[PushCandidate]:
    """`n` push candidates for `action` (push-to-side, make-side-free, clear-path, push or
    push-secured) on `scene`; `arm_region`: what a clear-path must leave besides the path
    (`cleared_path`)."""
    if n < 1:
        raise InputError(f"samples per action: found {n}, expected an integer >= 1")
    moved = moved_object(action, scene_names)
    bound = bind(action)
    if bound.refinement is Refinement.FREE_PUSH:
        return _free_candidates(scene, moved, rng, n, config)
    reference = scene_names.get(bound.reference, bound.reference)
    side = bound.side
    try:
        obj, ref = scene.object(moved), scene.object(reference)
    except KeyError as error:
        raise InputError(f"{action}: {error.args[0]}") from None
    if bound.refinement is Refinement.OUT_OF_PATH:
        if _on_table(arm_region, scene) is not None:
            return _leaving_candidates(cleared_path(action, scene, scene_names, grounding,
                                                    config, arm_region), obj, rng, n, config,
                                       scene.table.top_z_m)
        return _clearing_candidates(action, scene, scene_names, obj, rng, n, grounding, config)
    region = side_region(ref, side, grounding)
    centre = obj.pose.position_m[:2]
    low, high = config.travel_range_m
    candidates = []
    for index in range(n):
        if bound.refinement is Refinement.INTO_REGION:
            rminx, rminy, rmaxx, rmaxy = region.bounds
            goal = rng.uniform([rminx, rminy], [rmaxx, rmaxy])
            offset = goal - centre
            yaw = float(np.arctan2(offset[1], offset[0]) + rng.normal(0.0, config.yaw_noise_rad))
            travel = float(offset @ [np.cos(yaw), np.sin(yaw)])
        else:
            away = centre - ref.pose.position_m[:2]
            base = float(np.arctan2(away[1], away[0]))
            yaw = base + float(rng.uniform(-config.away_spread_rad, config.away_spread_rad))
            d = np.array([np.cos(yaw), np.sin(yaw)])
            exit_m = _exit_travel_m(obj, region.bounds, d)
            travel = float(min(exit_m, high) + rng.uniform(*config.clear_extra_m))
            goal = centre + d * travel
        travel = float(np.clip(travel, low, high))
        candidates.append(candidate_along(index, moved, obj, yaw, travel, goal, rng, config,
                                          scene.table.top_z_m))
    return candidates


def _clearing_candidates(action: GroundAction, scene: Scene, scene_names: dict[str, str],
                         obj: SceneObject, rng: np.random.Generator, n: int,
                         grounding: GroundingConfig, config: SamplingConfig
                         ) -> list[PushCandidate]:
    """clear-path: pushes of `obj` sideways out of the path it obstructs."""
    path = cleared_path(action, scene, scene_names, grounding, config)
    bound = bind(action)
    target, reference = (scene.object(scene_names.get(a, a))
                         for a in (bound.pushed, bound.reference))
    start = target.pose.position_m[:2]
    goal = side_region(reference, bound.side, grounding).centroid
    axis = np.array([goal.x, goal.y]) - start
    axis = axis / max(float(np.linalg.norm(axis)), 1e-9)
    centre = obj.pose.position_m[:2]
    across = centre - start - ((centre - start) @ axis) * axis
    path_corners = np.asarray(path.exterior.coords) - start
    corners = np.asarray(obj.footprint().exterior.coords)[:, :2] - start
    low, high = config.travel_range_m
    candidates = []
    for index in range(n):
        normal = across if np.linalg.norm(across) > 0.01 else \
            np.array([-axis[1], axis[0]]) * rng.choice([-1.0, 1.0])
        normal = normal / np.linalg.norm(normal)
        yaw = float(np.arctan2(normal[1], normal[0])
                    + rng.uniform(-config.clear_spread_rad, config.clear_spread_rad))
        d = np.array([np.cos(yaw), np.sin(yaw)])
        # how far along `normal` the obstacle's nearest corner must go to pass the path's edge
        gap = float(np.max(path_corners @ normal) - np.min(corners @ normal))
        travel = max(gap, 0.0) / max(float(d @ normal), 0.2) + rng.uniform(*config.clear_extra_m)
        travel = float(np.clip(travel, low, high))
        candidates.append(candidate_along(index, obj.name, obj, yaw, travel, centre + d * travel,
                                          rng, config, scene.table.top_z_m))
    return candidates


def _leaving_candidates(region, obj: SceneObject, rng: np.random.Generator, n: int,
                        config: SamplingConfig, table_top_z_m: float) -> list[PushCandidate]:
    """clear-path of an obstruction the arm showed: pushes of `obj` in any direction, each
    far enough along it to take obj's footprint past the far edge of `region`'s hull. The
    arm's region is not a corridor with two sides: it reaches from the shoulder to the
    hand, so no one direction away from the path's axis leaves it soonest."""
    outline = np.asarray(shapely.convex_hull(region).exterior.coords)
    centre = obj.pose.position_m[:2]
    corners = np.asarray(obj.footprint().exterior.coords)[:, :2]
    low, high = config.travel_range_m
    candidates = []
    for index in range(n):
        yaw = float(rng.uniform(-np.pi, np.pi))
        d = np.array([np.cos(yaw), np.sin(yaw)])
        gap = float(np.max(outline @ d) - np.min(corners @ d))
        travel = float(np.clip(max(gap, 0.0) + rng.uniform(*config.clear_extra_m), low, high))
        candidates.append(candidate_along(index, obj.name, obj, yaw, travel, centre + d * travel,
                                          rng, config, table_top_z_m))
    return candidates


def _free_candidates(scene: Scene, moved: str, rng: np.random.Generator, n: int,
                     config: SamplingConfig, travel_m: tuple[float, float] | None = None,
                     first_index: int = 0) -> list[PushCandidate]:
    """push / push-secured: any direction, a travel in `travel_m` (`free_travel_m`)."""
    try:
        obj = scene.object(moved)
    except KeyError as error:
        raise InputError(f"push {moved}: {error.args[0]}") from None
    centre = obj.pose.position_m[:2]
    candidates = []
    for index in range(n):
        yaw = float(rng.uniform(-np.pi, np.pi))
        travel = float(rng.uniform(*(travel_m or config.free_travel_m)))
        goal = centre + np.array([np.cos(yaw), np.sin(yaw)]) * travel
        candidates.append(candidate_along(first_index + index, moved, obj, yaw, travel, goal, rng,
                                          config, scene.table.top_z_m))
    return candidates


def sample_detours(scene: Scene, moved: str, rng: np.random.Generator, n: int,
                   first_index: int, config: SamplingConfig = SAMPLING) -> list[PushCandidate]:
    """`n` first strokes of a push in several strokes: `moved` pushed in any direction, a
    travel in `detour_travel_m` (sideways, back, around: from where the next stroke may
    find a straight way)."""
    return _free_candidates(scene, moved, rng, n, config, config.detour_travel_m, first_index)
