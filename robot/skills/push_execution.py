"""Executing a push (thesis §5.2.3) in MuJoCo: plan it (`robot.skills.push`), then feed the
interpolated joint waypoints as position-actuator targets and let the objects settle."""

from __future__ import annotations

import mujoco
import numpy as np

from robot.models.robot_data import SIDES, RobotName, Side
from robot.scene_world import RobotHandles
from robot.settle import RestCriteria, settle
from robot.skills.motion import follow, hold, set_gripper, track
from robot.skills.push import (
    PUSH,
    PushOptions,
    PushOutcome,
    PushPlan,
    PushStatus,
    motion_options,
    plan_push,
    plan_push_by,
)
from robot.world import World

__all__ = ["execute_push", "execute_push_by", "execute_push_plan"]


def execute_push(
    world: World,
    data: mujoco.MjData,
    robot: RobotName,
    object_name: str,
    direction,
    end_m,
    options: PushOptions = PUSH,
    arms: tuple[Side, ...] = SIDES,
    on_step=None,
    model: tuple[World, mujoco.MjData] | None = None,
) -> PushOutcome:
    """Plan (§5.2.3) and execute a push of `object_name` in `data` (a robot world's data)
    with one of `arms`; `on_step(data)` each control period. The motion is planned in
    `model` (the robot's own model of the scene, its posture that of `data`) when given,
    else in `world` itself (a simulation that is its own model)."""
    handles = RobotHandles.from_model(world.model, robot)
    plan_world, plan_data = model or (world, data)
    obj = plan_world.current_scene(plan_data).object(object_name)
    plan = plan_push(robot, plan_world, obj, direction, end_m, handles.posture(data), options,
                     arms)
    return execute_push_plan(world, data, robot, plan, options, on_step)


def execute_push_by(
    world: World,
    data: mujoco.MjData,
    robot: RobotName,
    object_name: str,
    direction,
    distance_m: float,
    options: PushOptions = PUSH,
) -> PushOutcome:
    """Plan (`plan_push_by`) and execute a push that moves `object_name` by `distance_m`."""
    handles = RobotHandles.from_model(world.model, robot)
    obj = world.current_scene(data).object(object_name)
    plan = plan_push_by(robot, world, obj, direction, distance_m, handles.posture(data), options)
    return execute_push_plan(world, data, robot, plan, options)


def execute_push_plan(
    world: World,
    data: mujoco.MjData,
    robot: RobotName,
    plan: PushPlan | None,
    options: PushOptions = PUSH,
    on_step=None,
) -> PushOutcome:
    """Follow `plan` with the position actuators, return to the posture, let objects settle."""
    handles = RobotHandles.from_model(world.model, robot)
    if plan is None:
        return PushOutcome(False, PushStatus.NO_TRAJECTORY, None, None, world.object_poses(data),
                           "no arm and hand yaw reach every waypoint")
    motion = motion_options(options)
    set_gripper(data, handles, plan.arm, options.gripper_closed_m)
    q_home = handles.q_of(data, plan.joint_names)
    track(world, data, handles, plan.joint_names, q_home, plan.joint_waypoints[0],
          options.move_time_s, motion, on_step)
    e, k, last = plan.end_index, plan.pre_index, len(plan.waypoints_m) - 1 - plan.pre_index
    names, qs, ps = plan.joint_names, plan.joint_waypoints, plan.waypoints_m
    if k:
        follow(world, data, handles, names, qs[:k + 1], ps[:k + 1], options.transit_speed_m_s,
               motion, on_step)
    follow(world, data, handles, names, qs[k:e + 1], ps[k:e + 1], options.speed_m_s, motion,
           on_step)
    hold(world, data, options.hold_s, motion, on_step)
    end_error = float(np.linalg.norm(data.site(f"tcp_{plan.arm}").xpos - ps[e]))
    follow(world, data, handles, names, qs[e:last + 1], ps[e:last + 1], options.speed_m_s,
           motion, on_step)
    if k:
        follow(world, data, handles, names, qs[last:], ps[last:], options.transit_speed_m_s,
               motion, on_step)
    track(world, data, handles, names, qs[-1], q_home, options.move_time_s, motion, on_step)
    settle(world, data, RestCriteria(max_time_s=2.0))
    poses = world.object_poses(data)
    if end_error > options.tracking_tolerance_m:
        return PushOutcome(False, PushStatus.TRACKING_FAILED, plan.arm, plan.yaw_rad, poses,
                           f"TCP stopped {end_error} m from the endpoint", end_error)
    return PushOutcome(True, PushStatus.SUCCEEDED, plan.arm, plan.yaw_rad, poses,
                       f"pushed with the {plan.arm} arm, yaw {plan.yaw_rad:.3f} rad, "
                       f"Δq_min {plan.min_limit_distance_rad:.3f} rad", end_error)
