"""The robot's arm motion for a candidate push (§5.2.3), planned in a model world.

A candidate push a = (d, e) names the point e where the hand's front face stops, with the
hand frame at the paddle's height (`planner.refinement.push_sampling.hand_height_m`, the convention
of `prediction.push.PushAction`). The robot's push skill wants the TCP instead:
`push_end_m` puts it `PUSH.hand_half_width_m` behind e and at the height that keeps the
closed fingers `fingertip_clearance_m` over the object's bottom. Of every arm, hand yaw and
IK solution (`robot.skills.push.push_plans`) the robot takes the largest Δq_min among the
plans whose whole motion keeps off every other object of the model (`first_clear_plan`);
where every plan touches one, the best of them, for the dry run to judge what the touch does.
"""

import mujoco
import numpy as np

from perception.scene import SceneObject
from prediction.push import PushAction
from robot.models.robot_data import RobotName
from robot.skills.push import PUSH, PushOptions, PushPlan, push_plans, push_tcp_height_m
from robot.world import World

__all__ = ["SWEEP_CHECK_STEPS", "candidate_plans", "clear_plan_and_reasons",
           "first_clear_plan", "push_end_m", "swept_object", "sweeps_nothing"]

SWEEP_CHECK_STEPS = 40
"""Configurations checked along the move from the posture to the push start."""


def push_end_m(robot: RobotName, push: PushAction, obj: SceneObject) -> np.ndarray:
    """The TCP endpoint, shape (3,), for the candidate `push` of `obj`."""
    d = np.asarray(push.direction)
    end = np.asarray(push.end_m) - d * PUSH.hand_half_width_m
    end[2] = obj.bottom_z_m + push_tcp_height_m(robot)
    return end


def candidate_plans(robot: RobotName, model: World, data: mujoco.MjData, obj: SceneObject,
                    push: PushAction, options: PushOptions = PUSH) -> list[PushPlan]:
    """Every feasible plan for the candidate `push` of `obj` in `model` (the robot posed as
    in `data`), over arms, yaw samples and IK solutions, best Δq_min first."""
    from robot.scene_world import RobotHandles

    handles = RobotHandles.from_model(model.model, robot)
    return push_plans(robot, model, obj, np.asarray(push.direction),
                      push_end_m(robot, push, obj), handles.posture(data), options)


def first_clear_plan(robot: RobotName, model: World, data: mujoco.MjData,
                     plans: list[PushPlan], moved: str) -> PushPlan | None:
    """The first of `plans` whose motion sweeps no object but `moved`; None when each does."""
    from robot.scene_world import RobotHandles

    handles = RobotHandles.from_model(model.model, robot)
    return next((plan for plan in plans if sweeps_nothing(model, data, handles, plan, moved)),
                None)


def clear_plan_and_reasons(robot: RobotName, model: World, data: mujoco.MjData,
                           plans: list[PushPlan], candidate, end_m: np.ndarray
                           ) -> tuple[PushPlan | None, tuple[str, ...], frozenset[str]]:
    """`first_clear_plan` for the push `candidate` (a `PushCandidate`, TCP endpoint `end_m`);
    for each arm it did not use, why: no plan at any hand yaw (with where the hand would
    have gone), or the first object its motions would sweep; and those swept objects. When
    every plan sweeps an object, the best of them (largest Δq_min) with those objects: a
    touching plan, for the dry run to judge; None only when no arm has a plan."""
    from robot.models.robot_data import SIDES
    from robot.scene_world import RobotHandles

    handles = RobotHandles.from_model(model.model, robot)
    start = end_m - np.asarray(candidate.push.direction) * (candidate.travel_m
                                                            + PUSH.approach_offset_m)
    reasons = [f"{arm} arm: no IK solution along the push at any of {PUSH.yaw_samples} "
               f"hand yaws (hand from ({start[0]:.2f}, {start[1]:.2f}) to ({end_m[0]:.2f}, "
               f"{end_m[1]:.2f}) m)" for arm in SIDES if all(p.arm != arm for p in plans)]
    swept_by: dict[str, str] = {}
    for plan in plans:
        swept = swept_object(model, data, handles, plan, candidate.moved)
        if swept is None:
            return plan, tuple(reasons), frozenset()
        swept_by.setdefault(plan.arm, swept)
    reasons += [f"{arm} arm: its motion would sweep {swept}" for arm, swept in swept_by.items()]
    # no plan keeps off every object: the best one touches one, and the dry run, which
    # simulates that touch, judges whether it moves it too much
    return (plans[0] if plans else None), tuple(reasons), frozenset(swept_by.values())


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
    q_now = handles.q_of(data, plan.joint_names)
    names = plan.joint_names
    moves = ((q_now, plan.joint_waypoints[0]), (plan.joint_waypoints[-1], q_now))
    poses = [dict(zip(names, start + (end - start) * t, strict=True)) for start, end in moves
             for t in np.linspace(0.0, 1.0, SWEEP_CHECK_STEPS + 2)[1:]]
    poses += [dict(zip(names, q, strict=True)) for q in plan.joint_waypoints]
    for pose in poses:
        contacts = clearance.contacts(data, pose)
        if contacts:
            world_geom = contacts[0][1]
            geom = model.model.geom(int(world_geom) if world_geom.isdigit() else world_geom)
            return model.model.body(geom.bodyid[0]).name
    return None
