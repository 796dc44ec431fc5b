"""The robot's arm motion for a candidate push (§5.2.3), planned in a model world.

A candidate push a = (d, e) names the point e where the hand's front face stops, with the
hand frame at the paddle's height (`planner.refinement.push_sampling.hand_height_m`, the convention
of `prediction.push.PushAction`). The robot's push skill wants the TCP instead:
`push_end_m` puts it `PUSH.hand_half_width_m` behind e and at the height that keeps the
closed fingers `fingertip_clearance_m` over the object's bottom. Of every arm, hand yaw and
IK solution (`robot.skills.push.push_plans`), less those that would drive the arm into the
robot's own body (`self_contact`: IK does not see it), the robot takes the largest Δq_min
among the plans whose whole motion keeps off every other object of the model (`first_clear_plan`);
where every plan touches one, the best of them, for the dry run to judge what the touch does.
Where a plan touches an object, `arm_footprint` says where on the table the arm passes low
enough to touch it: the region that object must leave (`clear-path` of an obstruction the
arm showed, `planner.refinement.obstruction`).
"""

import itertools

import mujoco
import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from perception.scene import SceneObject
from prediction.push import PushAction
from robot.models.robot_data import SIDES, RobotName
from robot.scene_world import RobotHandles
from robot.skills.push import PUSH, PushOptions, PushPlan, push_plans, push_tcp_height_m
from robot.skills.self_clearance import (
    SWEEP_CHECK_STEPS,
    SelfClearance,
    arm_geoms,
    motion_poses,
    self_contact,
)
from robot.world import World

__all__ = ["SWEEP_CHECK_STEPS", "arm_footprint", "candidate_plans",
           "candidate_plans_and_self_blocks", "clear_plan_and_reasons",
           "first_clear_plan", "push_end_m", "self_contact", "swept_object",
           "sweeps_nothing"]

def push_end_m(robot: RobotName, push: PushAction, obj: SceneObject) -> np.ndarray:
    """The TCP endpoint, shape (3,), for the candidate `push` of `obj`."""
    d = np.asarray(push.direction)
    end = np.asarray(push.end_m) - d * PUSH.hand_half_width_m
    end[2] = obj.bottom_z_m + push_tcp_height_m(robot)
    return end


def candidate_plans(robot: RobotName, model: World, data: mujoco.MjData, obj: SceneObject,
                    push: PushAction, options: PushOptions = PUSH) -> list[PushPlan]:
    """Every feasible plan for the candidate `push` of `obj` in `model` (the robot posed as
    in `data`), over arms, yaw samples and IK solutions, best Δq_min first; a plan whose
    arm would touch the robot's own body is not feasible (`self_contact`)."""
    return candidate_plans_and_self_blocks(robot, model, data, obj, push, options)[0]


def candidate_plans_and_self_blocks(robot: RobotName, model: World, data: mujoco.MjData,
                                    obj: SceneObject, push: PushAction,
                                    options: PushOptions = PUSH
                                    ) -> tuple[list[PushPlan], dict[str, str]]:
    """`candidate_plans`, and for each arm some plan of which was dropped for touching
    the robot's own body, the body part it would hit (the first found)."""
    handles = RobotHandles.from_model(model.model, robot)
    plans = push_plans(robot, model, obj, np.asarray(push.direction),
                       push_end_m(robot, push, obj), handles.posture(data), options)
    kept, blocked = [], {}
    clearances: dict[str, SelfClearance] = {}
    for plan in plans:
        if plan.arm not in clearances:
            clearances[plan.arm] = SelfClearance(model.model, handles, plan.arm,
                                                 options.gripper_closed_m)
        contact = clearances[plan.arm].first_contact(data, motion_poses(data, handles, plan))
        if contact is None:
            kept.append(plan)
        else:
            blocked.setdefault(plan.arm, contact[1])
    return kept, blocked


def first_clear_plan(robot: RobotName, model: World, data: mujoco.MjData,
                     plans: list[PushPlan], moved: str) -> PushPlan | None:
    """The first of `plans` whose motion sweeps no object but `moved`; None when each does."""
    handles = RobotHandles.from_model(model.model, robot)
    return next((plan for plan in plans if sweeps_nothing(model, data, handles, plan, moved)),
                None)


def clear_plan_and_reasons(robot: RobotName, model: World, data: mujoco.MjData,
                           plans: list[PushPlan], candidate, end_m: np.ndarray,
                           self_blocks: dict[str, str] | None = None
                           ) -> tuple[PushPlan | None, tuple[str, ...], frozenset[str],
                                      dict[str, BaseGeometry]]:
    """`first_clear_plan` for the push `candidate` (a `PushCandidate`, TCP endpoint `end_m`);
    for each arm it did not use, why: no plan at any hand yaw (with where the hand would
    have gone), or the first object its motions would sweep; those swept objects; and for
    each, where its arm's motion passes low enough to touch it (`arm_footprint`). When
    every plan sweeps an object, the best of them (largest Δq_min) with those objects: a
    touching plan, for the dry run to judge; None only when no arm has a plan."""
    handles = RobotHandles.from_model(model.model, robot)
    start = end_m - np.asarray(candidate.push.direction) * (candidate.travel_m
                                                            + PUSH.approach_offset_m)
    self_blocks = self_blocks or {}
    reasons = [f"{arm} arm: " + (f"every plan along the push drives it into the robot's own "
                                 f"{self_blocks[arm]}" if arm in self_blocks else
                                 f"no IK solution along the push at any of {PUSH.yaw_samples} "
                                 f"hand yaws")
               + f" (hand from ({start[0]:.2f}, {start[1]:.2f}) to ({end_m[0]:.2f}, "
               f"{end_m[1]:.2f}) m)" for arm in SIDES if all(p.arm != arm for p in plans)]
    swept_by: dict[str, str] = {}
    regions: dict[str, BaseGeometry] = {}
    for plan in plans:
        swept = swept_object(model, data, handles, plan, candidate.moved)
        if swept is None:
            return plan, tuple(reasons), frozenset(), {}
        if plan.arm in swept_by:
            continue
        swept_by[plan.arm] = swept
        region = arm_footprint(model, data, handles, plan, _top_z_m(model, data, swept))
        if region is not None:
            regions[swept] = region.union(regions[swept]) if swept in regions else region
    reasons += [f"{arm} arm: its motion would sweep {swept}" for arm, swept in swept_by.items()]
    # no plan keeps off every object: the best one touches one, and the dry run, which
    # simulates that touch, judges whether it moves it too much
    return (plans[0] if plans else None), tuple(reasons), frozenset(swept_by.values()), regions


def sweeps_nothing(model: World, data: mujoco.MjData, handles, plan: PushPlan,
                   moved: str) -> bool:
    """Whether the arm, following `plan` in the model, stays off every object but the pushed
    one (`swept_object` is None)."""
    return swept_object(model, data, handles, plan, moved) is None


def swept_object(model: World, data: mujoco.MjData, handles, plan: PushPlan,
                 moved: str) -> str | None:
    """The first object (scene name) the arm, following `plan` in the model, would touch
    besides the pushed one (the table aside: the hand slides over it), along the joint-space
    moves from the posture to the first waypoint and from the last back, and at every
    waypoint of the push and retreat; None when it stays off them all."""
    from perception.scene import TABLE
    from robot.skills.motion import WorldClearance

    clearance = WorldClearance(model, handles, ignore=(moved, TABLE))
    for pose in motion_poses(data, handles, plan):
        contacts = clearance.contacts(data, pose)
        if contacts:
            world_geom = contacts[0][1]
            geom = model.model.geom(int(world_geom) if world_geom.isdigit() else world_geom)
            return model.model.body(geom.bodyid[0]).name
    return None


_CORNER_SIGNS = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
"""The eight corners of a box from its centre and half sizes."""


def _geom_corners(model: mujoco.MjModel, data: mujoco.MjData, geoms: np.ndarray) -> np.ndarray:
    """World corners of the geoms' bounding boxes (`geom_aabb`, in the geom's frame),
    shape (G, 8, 3)."""
    local = (model.geom_aabb[geoms, None, :3]
             + _CORNER_SIGNS[None] * model.geom_aabb[geoms, None, 3:])
    rotations = data.geom_xmat[geoms].reshape(-1, 3, 3)
    return data.geom_xpos[geoms, None, :] + np.einsum("gij,gkj->gki", rotations, local)


def _top_z_m(model: World, data: mujoco.MjData, body: str) -> float:
    """The highest point of the body's geoms' bounding boxes in `data`."""
    geoms = np.flatnonzero(model.model.geom_bodyid == model.model.body(body).id)
    return float(_geom_corners(model.model, data, geoms)[..., 2].max())


def arm_footprint(model: World, data: mujoco.MjData, handles, plan: PushPlan,
                  below_z_m: float) -> BaseGeometry | None:
    """Where in the horizontal plane the arm's collision geoms pass below `below_z_m` while
    it follows `plan` (the configurations `swept_object` checks, the posture it starts from
    and returns to included): the union of their bounding boxes' outlines seen from above,
    not yet clipped to the table. An object that high touches the arm only inside it (a
    touch by the torso or the other arm, which the plan does not move, is not covered).
    None when nothing passes that low."""
    m = model.model
    geoms = arm_geoms(m, handles, plan.arm)
    if geoms.size == 0:
        return None
    scratch = mujoco.MjData(m)
    scratch.qpos[:] = data.qpos
    corners = []
    for pose in motion_poses(data, handles, plan):
        for name, value in pose.items():
            scratch.qpos[m.joint(name).qposadr[0]] = value
        mujoco.mj_kinematics(m, scratch)
        corners.append(_geom_corners(m, scratch, geoms))
    stacked = np.stack(corners)  # (poses, geoms, 8, 3)
    low = stacked[..., 2].min(axis=2) < below_z_m
    outlines = [shapely.MultiPoint(stacked[p, g, :, :2]).convex_hull
                for p, g in zip(*np.nonzero(low), strict=True)]
    return shapely.union_all(outlines) if outlines else None
