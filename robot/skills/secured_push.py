"""A push while the second hand secures an object that may fall: Algorithm 5 with a push.

Thesis §5.1.2-5.1.3 (Fig. 5.3): a small box on a tray holds the tray down (top-down
support, SUPP(box, tray)); pushing the box away may make the tray fall. The securing hand
first slides its palm under the part of the tray that overhangs its supporters
(`robot.skills.secure`, arm only, so that the torso stays where the push was planned),
then the other arm pushes (`robot.skills.push`) while the securing hand's wrist force
along gravity is recorded; `detect_fall` and `apply_fall_outcome` update the support
graph as for a lift (`robot.skills.bimanual`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import mujoco
import numpy as np

from perception.parameters import FALL_DETECTION, FallDetectionParameters
from perception.support_graph import SupportGraph
from robot.models.robot_data import RobotName, Side
from robot.scene_world import RobotHandles
from robot.skills.bimanual import (
    BimanualOutcome,
    BimanualStatus,
    SecuringHandWatch,
    choose_hands,
)
from robot.skills.motion import MOTION, WorldClearance, hold, hold_on_target
from robot.skills.push import PUSH, PushOptions, push_plans
from robot.skills.push_execution import execute_push_plan
from robot.skills.secure import SECURE, SecureOptions, execute_secure_plan, plan_secure
from robot.skills.self_clearance import SelfClearance, motion_poses
from robot.world import World

__all__ = ["SECURED_PUSH", "SecuredPushOptions", "execute_secured_push"]


@dataclass(frozen=True)
class SecuredPushOptions:
    push: PushOptions = dataclasses.replace(PUSH, use_torso=False)
    """The torso stays still: the second hand holds an object meanwhile."""
    secure: SecureOptions = SECURE
    fall: FallDetectionParameters = FALL_DETECTION
    settle_s: float = 0.5
    """Secure pose held (its sag corrected) before the push and the recording."""
    record_after_s: float = 1.0
    """Recording continues this long after the push."""
    move_check_steps: int = 100
    """Configurations checked along the arm's joint-space move to the push start (the hand
    sweeps tens of cm; a coarse check missed a 6 cm box)."""
    move_margin_m: float = 0.005


SECURED_PUSH = SecuredPushOptions()


def _hand_orders(target_position_m: np.ndarray) -> list[tuple[Side, Side]]:
    first = choose_hands(target_position_m)
    return [first, (first[1], first[0])]


def _move_clear(world: World, data: mujoco.MjData, handles: RobotHandles, push,
                options: SecuredPushOptions) -> bool:
    """The joint-space move from the arm's posture to the push's first waypoint keeps the
    arm `options.move_margin_m` off the world."""
    q_now = handles.q_of(data, push.joint_names)
    return WorldClearance(world, handles).joint_move_clear(
        data, push.joint_names, q_now, push.joint_waypoints[0], options.move_check_steps,
        options.move_margin_m)


def _push_plan(robot: RobotName, world: World, data: mujoco.MjData, handles: RobotHandles,
               obj, direction, end_m, arm: Side, options: SecuredPushOptions):
    """The push plan of `arm` with the largest Δq_min (§5.2.3) among those that keep the
    arm off the robot's own body (`robot.skills.self_clearance`), or None and why not."""
    plans = push_plans(robot, world, obj, direction, end_m, handles.posture(data),
                       options.push, arms=(arm,))
    if not plans:
        return None, "reaches no push trajectory"
    clearance = SelfClearance(world.model, handles, arm, options.push.gripper_closed_m)
    for plan in plans:
        contact = clearance.first_contact(data, motion_poses(data, handles, plan))
        if contact is None:
            return plan, ""
    return None, f"drives into the robot's own {contact[1]} on every push trajectory"


def execute_secured_push(
    world: World,
    data: mujoco.MjData,
    robot: RobotName,
    target: str,
    secured: str,
    direction,
    end_m,
    graph: SupportGraph,
    options: SecuredPushOptions = SECURED_PUSH,
    model: tuple[World, mujoco.MjData] | None = None,
) -> BimanualOutcome:
    """Secure `secured` with one hand, push `target` along `direction` to `end_m` with the
    other, detect a fall into the securing hand and correct `graph` (Algorithm 5); planned
    in `model` (the robot's model of the scene, posed as `data`) when given."""
    handles = RobotHandles.from_model(world.model, robot)
    plan_world, plan_data = model or (world, data)
    scene = plan_world.current_scene(plan_data)
    misses = []
    for action_hand, securing_hand in _hand_orders(scene.object(target).pose.position_m):
        push, why = _push_plan(robot, plan_world, plan_data, handles, scene.object(target),
                               direction, end_m, action_hand, options)
        if push is None:
            misses.append(f"the {action_hand} arm {why}")
            continue
        if not _move_clear(plan_world, plan_data, handles, push, options):
            # no dry run precedes a secured push: a move that sweeps the arm through the
            # pile flings objects off the table
            misses.append(f"the {action_hand} arm's move to the push start would hit the pile")
            continue
        secure, _status, why = plan_secure(robot, plan_world, plan_data, securing_hand, secured,
                                           options.secure, with_torso=False)
        if secure is None:
            misses.append(f"the {securing_hand} hand cannot secure {secured}: {why}")
            continue
        break
    else:
        status = BimanualStatus.NO_SECURE_POSE if any("secure" in m for m in misses) \
            else BimanualStatus.NO_GRASP
        return BimanualOutcome(status, None, None, "; ".join(misses))
    execute_secure_plan(world, data, robot, secure, options.secure)
    hold_on_target(world, data, handles, secure.joint_names, secure.joint_waypoints[-1],
                   options.settle_s, MOTION)
    watch = SecuringHandWatch(world.model, securing_hand)
    pushed = execute_push_plan(world, data, robot, push, options.push, watch)
    hold(world, data, options.record_after_s, MOTION, watch)
    status = BimanualStatus.EXECUTED if pushed.success else BimanualStatus.ACTION_FAILED
    rate_hz = 1.0 / (world.model.opt.timestep * options.push.control_every_steps)
    return watch.outcome(status, action_hand, pushed.reason, graph, target, secured, rate_hz,
                         options.fall)
