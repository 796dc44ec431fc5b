"""Whether one push candidate is valid, and its cost (checks 1-4 and the cost of
`planner.refinement.plan_refinement`'s docstring)."""

from collections.abc import Sequence

import numpy as np
import shapely

from perception.scene import Scene
from planner.abstraction.grounding import (
    NOTHING_HIDDEN,
    HiddenState,
    check_effects,
    ground_scene,
    side_region,
)
from planner.action_bindings import Refinement, bind, bound_or_none
from planner.pddl.atoms import format_atom
from planner.pddl.progression import progress
from planner.pddl.symbolic import GroundAction
from planner.refinement.push_reach import candidate_arms, hand_path_m
from planner.refinement.push_sampling import (
    PushCandidate,
    cleared_path,
    extent_behind_m,
    push_path,
)
from planner.refinement.refinement_context import RefinementConfig, RefinementContext
from planner.refinement.refinement_types import CandidateEvaluation, Rejection
from robot.gaze import shares_seen
from robot.reach_map import push_arms
from robot.skills.push import PUSH, push_tcp_height_m

__all__ = ["judge_candidate"]


def _lost_from_view(gaze, config, start: Scene, predicted: Scene) -> list[str]:
    """The objects of which the look at `start` saw at least `view_share` of the footprint,
    at the bottom and the top (`FreeCamera.footprint_share_seen`), and the look at
    `predicted` would see less; each look's cameras are `gaze.cameras_for` its scene (the
    head turns to follow the objects where the robot's neck can, in several views where
    one does not see them all)."""
    margin, share = config.view_margin, config.view_share
    after = gaze.home.footprint_share_seen(predicted.objects, margin)
    # most pushes keep everything in the home view: then nothing more is computed
    if (after >= share).all():
        return []
    if gaze.turns:  # the next look turns to them (the home shares are known already)
        after = shares_seen(gaze.turned_cameras(predicted.objects, margin, share,
                                                config.max_look_views), predicted.objects,
                            margin)
    leaving = after < share
    before = shares_seen(
        gaze.cameras_for(start.objects, margin, share, config.max_look_views),
        [obj for obj, out in zip(start.objects, leaving, strict=True) if out], margin)
    return [obj.name for obj, seen in zip(
        [o for o, out in zip(predicted.objects, leaving, strict=True) if out], before >= share,
        strict=True) if seen]


def _tilt_rad(rotation: np.ndarray) -> float:
    return float(np.arccos(np.clip(abs(rotation[2, 2]), 0.0, 1.0)))


def _yaw_change_rad(before, after) -> float:
    relative = before.rotation.T @ after.rotation
    return float(np.arccos(np.clip((np.trace(relative) - 1.0) / 2.0, -1.0, 1.0)))


def _effect_margin_m(action: GroundAction, candidate: PushCandidate, predicted: Scene,
                     config: RefinementConfig, path=None) -> float:
    """How deep the pushed object ends inside region(obj, s) (push-to-side: its centre) or
    how far clear of it (make-side-free: its footprint; clear-path: of `path`, its
    `cleared_path`), capped; 0 when not."""
    bound = bind(action)
    if bound.refinement is Refinement.FREE_PUSH:
        return 0.0
    names = {obj.name.lower(): obj.name for obj in predicted.objects}
    if bound.refinement is Refinement.OUT_OF_PATH:
        margin = predicted.object(candidate.moved).footprint().distance(path)
        return float(min(margin, config.robustness_cap_m))
    try:
        reference = predicted.object(names.get(bound.reference, bound.reference))
        moved = predicted.object(candidate.moved)
    except KeyError:
        return 0.0
    region = side_region(reference, bound.side, config.grounding)
    footprint = moved.footprint()
    if bound.refinement is Refinement.INTO_REGION:
        centre = footprint.centroid
        margin = region.exterior.distance(centre) if region.covers(centre) else 0.0
    else:
        margin = footprint.distance(region)
    return float(min(margin, config.robustness_cap_m))


def _in_next_corridor(candidate: PushCandidate, predicted: Scene,
                      rest: Sequence[GroundAction], config: RefinementConfig) -> bool:
    """Whether the pushed object ends where the next push-to-side would sweep its target,
    or, when it is that target, where the robot's hand could not start the straight push
    into the next region."""
    following = bound_or_none(rest[0]) if rest else None
    if following is None or following.refinement is not Refinement.INTO_REGION:
        return False
    names = {obj.name.lower(): obj.name for obj in predicted.objects}
    target_name, reference_name = (names.get(a, a)
                                   for a in (following.moved, following.reference))
    if candidate.moved == reference_name:
        return False
    try:
        target, reference = predicted.object(target_name), predicted.object(reference_name)
    except KeyError:
        return False
    if candidate.moved == target_name:
        goal = side_region(reference, following.side, config.grounding).centroid
        # the same object next: could the hand start the straight push to the region?
        if config.reach is None:
            return False
        centre = target.pose.position_m
        offset = np.array([goal.x - centre[0], goal.y - centre[1], 0.0])
        if np.linalg.norm(offset) < 1e-6:
            return False
        d = offset / np.linalg.norm(offset)
        begin = centre - d * (extent_behind_m(target, d[:2]) + PUSH.approach_offset_m)
        begin[2] = target.bottom_z_m + push_tcp_height_m(config.reach.robot)
        return not push_arms(config.reach, begin, begin, d).any()
    corridor = push_path(target, reference, following.side, config.grounding)
    return bool(corridor.intersects(predicted.object(candidate.moved).footprint()))


def judge_candidate(
    candidate: PushCandidate, predicted: Scene, start: Scene, action: GroundAction,
    rest: Sequence[GroundAction], context: RefinementContext, support=None,
    hidden: HiddenState = NOTHING_HIDDEN, final: bool = True, reachable: bool | None = None,
) -> CandidateEvaluation:
    """The verdict on one candidate whose outcome, from `start`, is `predicted` (checks 1-4
    of the module docstring, reach first), with its cost. `hidden`: what the camera cannot
    show before the action (pushed, lifted, busy hands). `final=False`: a stroke that
    leads on to further strokes of the same action (`planner.refinement.push_strokes`), judged by
    reach, what fell and what it disturbed only. `reachable`: the reach map's verdict when
    the caller has it already (one batch for all candidates)."""
    # Long by design: the checks of the module docstring in order, each ending in its
    # verdict; one place reads them all, as a reviewer checks them against the thesis.
    config = context.config
    scene_names = {obj.name.lower(): obj.name for obj in start.objects}
    top = predicted.table.top_polygon()
    disturbance, blamed_motion = 0.0, []
    named = {scene_names.get(arg, arg) for arg in action.args}
    bound = bind(action)
    # push-secured: the second hand holds the secured object, whatever the push does to it
    secured = scene_names.get(bound.secured) if bound.secured is not None else None
    if bound.refinement in (Refinement.FREE_PUSH, Refinement.OUT_OF_PATH):
        named = {candidate.moved}  # clear-path: the push it makes way for needs the others
    for before, after in zip(start.objects, predicted.objects, strict=True):
        if before.name in (candidate.moved, secured):
            continue
        moved_m = float(np.linalg.norm(after.pose.position_m[:2] - before.pose.position_m[:2]))
        turned = _yaw_change_rad(before.pose, after.pose)
        disturbance += moved_m + config.rotation_weight_m_per_rad * turned
        if before.name in named:
            too_much = moved_m > config.max_reference_motion_m
        else:
            too_much = moved_m > config.max_other_motion_m or \
                turned > config.max_other_rotation_rad
        if too_much:
            blamed_motion.append((before.name, moved_m, turned))
    # clear-path: the path it clears, once for the margin and the effect (with the arm's
    # region, a union of polygons)
    path = cleared_path(action, predicted, scene_names, config.grounding, config.sampling,
                        context.region_to_clear(action)) \
        if bound.refinement is Refinement.OUT_OF_PATH else None
    cost = disturbance + config.travel_weight * candidate.travel_m \
        - config.robustness_weight * _effect_margin_m(action, candidate, predicted, config,
                                                      path) \
        + config.corridor_weight * _in_next_corridor(candidate, predicted, rest, config)

    def verdict(rejection, detail, blamed=()):
        return CandidateEvaluation(candidate, predicted, rejection, detail, disturbance, cost,
                                   tuple(blamed))

    if reachable is None:
        reachable = config.reach is None or bool(
            candidate_arms(config.reach, [candidate], start).any())
    if not reachable:
        begin, end = hand_path_m(config.reach.robot, candidate, start)
        return verdict(Rejection.REACH, f"neither arm reaches the hand's path from "
                       f"({begin[0]:.2f}, {begin[1]:.2f}) to ({end[0]:.2f}, {end[1]:.2f}) m "
                       f"at any of {PUSH.yaw_samples} hand yaws (the robot's reach map)")

    def down(obj) -> bool:
        return (_tilt_rad(obj.pose.rotation) > config.max_tilt_rad
                or obj.bottom_z_m < predicted.table.top_z_m - 0.02
                or not top.covers(shapely.Point(*obj.pose.position_m[:2])))

    already = {obj.name for obj in start.objects if down(obj)}  # not the push's doing
    already.add(secured)
    fallen = [obj.name for obj in predicted.objects if obj.name not in already and down(obj)]
    if fallen:
        return verdict(Rejection.FELL, f"{', '.join(fallen)} toppled or left the table", fallen)
    lost = [] if config.view is None else \
        _lost_from_view(config.view, config, start, predicted)
    if lost:
        return verdict(Rejection.OUT_OF_VIEW, f"{', '.join(lost)} would leave the camera's "
                       "view")
    if blamed_motion:
        detail = "; ".join(f"{name} moved {100 * m:.1f} cm, turned {np.degrees(t):.0f}°"
                           for name, m, t in blamed_motion)
        return verdict(Rejection.DISTURBS, detail, [name for name, _, _ in blamed_motion])
    if not final:
        return verdict(None, "valid as a stroke that leads on (nothing fell or was disturbed)")
    if bound.refinement is Refinement.FREE_PUSH:
        moved_m = float(np.linalg.norm(predicted.object(candidate.moved).pose.position_m[:2]
                                       - start.object(candidate.moved).pose.position_m[:2]))
        if moved_m < config.pushed_min_m:
            return verdict(Rejection.EFFECTS, f"(pushed {bound.moved}) not achieved: it "
                           f"moved {100 * moved_m:.1f} cm")
    if path is not None and path.buffer(config.effect_margin_m).intersects(
            predicted.object(candidate.moved).footprint()):
        return verdict(Rejection.EFFECTS, f"{candidate.moved} still in the path of "
                       f"{bound.pushed} to the {bound.side} of {bound.reference}")
    strict = config.grounding.with_margin(config.effect_margin_m)
    check = check_effects(action, context.domain, predicted, None, strict)
    if not check.achieved:
        missing = [f"{format_atom(a)} not achieved" for a in check.missing_adds]
        missing += [f"{format_atom(a)} still holds" for a in check.surviving_deletes]
        return verdict(Rejection.EFFECTS, ", ".join(missing))
    state = ground_scene(predicted, context.domain, support, config.grounding,
                         hidden=hidden.after(context.domain, action, config.grounding))
    outcome = progress(context.domain, state.facts, rest, context.goal_text, state.objects)
    if not outcome.valid:
        where = ("the goal" if outcome.failed_at is None
                 else f"{rest[outcome.failed_at]} (next action +{outcome.failed_at + 1})")
        return verdict(Rejection.PLAN, f"{where} would not hold: {', '.join(outcome.unmet)}")
    return verdict(None, "valid")


