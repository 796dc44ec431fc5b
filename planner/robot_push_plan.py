"""The robot's arm motion for a candidate push (§5.2.3), planned in a model world.

A candidate push a = (d, e) names the point e where the hand's front face stops, with the
hand frame `SamplingConfig.push_height_m` above the pushed object's bottom (the paddle's
convention, `prediction.push.PushAction`). The robot's push skill wants the TCP instead:
`push_end_m` puts it `PUSH.hand_half_width_m` behind e and at the height that keeps the
closed fingers `fingertip_clearance_m` over the object's bottom. Of every arm, hand yaw and
IK solution (`robot.skills.push.push_plans`) the robot takes the largest Δq_min among the
plans whose whole motion keeps off every other object of the model (`first_clear_plan`).
"""

import mujoco
import numpy as np

from perception.scene import SceneObject
from prediction.push import PushAction
from robot.models.robot_data import RobotName
from robot.skills.push import PUSH, PushOptions, PushPlan, push_plans, push_tcp_height_m
from robot.world import World

__all__ = ["SWEEP_CHECK_STEPS", "candidate_plans", "first_clear_plan", "push_end_m",
           "sweeps_nothing"]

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


def sweeps_nothing(model: World, data: mujoco.MjData, handles, plan: PushPlan,
                   moved: str) -> bool:
    """Whether the arm, following `plan` in the model, stays off every object but the pushed
    one (the table aside: the hand slides over it): along the joint-space moves from the
    posture to the first waypoint and from the last back, and at every waypoint of the push
    and retreat."""
    from perception.scene import TABLE
    from robot.skills.motion import WorldClearance

    clearance = WorldClearance(model, handles, ignore=(moved, TABLE))
    q_now = handles.q_of(data, plan.joint_names)
    for start, end in ((q_now, plan.joint_waypoints[0]), (plan.joint_waypoints[-1], q_now)):
        if not clearance.joint_move_clear(data, plan.joint_names, start, end,
                                          SWEEP_CHECK_STEPS):
            return False
    return not any(clearance.contacts(data, dict(zip(plan.joint_names, q, strict=True)))
                   for q in plan.joint_waypoints)
