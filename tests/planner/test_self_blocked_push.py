"""A push plan that would drive the arm into the robot's own body is not offered
(`planner.execution.robot_push_plan.candidate_plans`)."""

import copy

import numpy as np

from planner.evaluation.robot_push_eval import draw_push
from planner.execution.robot_push_plan import (
    candidate_plans_and_self_blocks,
    clear_plan_and_reasons,
    push_end_m,
    self_contact,
)
from planner.refinement.push_sampling import PushCandidate
from robot.scene_world import RobotHandles
from robot.skills.push import PushStatus, push_plans
from robot.skills.push_execution import execute_push_plan


def test_a_push_plan_into_the_hip_is_not_feasible() -> None:
    """`stacktamp eval robot-push --robot armar3`, push 4 of seed 0: the plan with the
    largest joint-limit distance (right arm, hand yaw 45°) drives the hand into the hip,
    and followed in MuJoCo it stalls there, the box unmoved. Every plan of that push
    touches the body, so `candidate_plans` offers none: the robot does not try it."""
    case = draw_push(0, 4, "armar3")
    obj = case.scene.object(case.pushed)
    handles = RobotHandles.from_model(case.world.model, "armar3")
    model_data = copy.deepcopy(case.data)
    unchecked = push_plans("armar3", case.world, obj, np.asarray(case.push.direction),
                           push_end_m("armar3", case.push, obj), handles.posture(model_data))
    assert unchecked
    assert self_contact(case.world, model_data, handles, unchecked[0])[1] == "Hip Yaw"
    before = obj.pose.position_m
    outcome = execute_push_plan(case.world, case.data, "armar3", unchecked[0])
    after = case.world.current_scene(case.data).object(case.pushed).pose.position_m
    assert outcome.status is PushStatus.TRACKING_FAILED
    assert np.linalg.norm((after - before)[:2]) < 0.005
    plans, self_blocks = candidate_plans_and_self_blocks("armar3", case.world, model_data, obj,
                                                         case.push)
    assert plans == []
    assert set(self_blocks) == {"left", "right"} and "Hip Yaw" in self_blocks.values()
    # and the robot says so, arm by arm, instead of blaming its IK
    candidate = PushCandidate(0, case.pushed, case.push, 0.1, (0.0, 0.0))
    plan, reasons, swept, _ = clear_plan_and_reasons(
        "armar3", case.world, model_data, plans, candidate,
        push_end_m("armar3", case.push, obj), self_blocks)
    assert plan is None and swept == frozenset()
    assert all("into the robot's own" in reason for reason in reasons) and len(reasons) == 2


def test_a_secured_push_does_not_drive_the_arm_into_the_hip() -> None:
    """The same push as a secured push (the torso still): every plan of the right arm
    drives the fingers into the hip, so the secured push refuses that arm and says why,
    instead of following the best of them into a stall."""
    from robot.skills.secured_push import SECURED_PUSH, _push_plan

    case = draw_push(0, 4, "armar3")
    obj = case.scene.object(case.pushed)
    handles = RobotHandles.from_model(case.world.model, "armar3")
    model_data = copy.deepcopy(case.data)
    end = push_end_m("armar3", case.push, obj)
    unchecked = push_plans("armar3", case.world, obj, np.asarray(case.push.direction), end,
                           handles.posture(model_data), SECURED_PUSH.push, arms=("right",))
    assert unchecked and all(self_contact(case.world, model_data, handles, plan) is not None
                             for plan in unchecked)
    plan, why = _push_plan("armar3", case.world, model_data, handles, obj,
                           case.push.direction, end, "right", SECURED_PUSH)
    assert plan is None and why == "drives into the robot's own Hip Yaw on every push trajectory"


def test_a_grasp_path_into_the_hip_is_refused() -> None:
    """The grasp planner's body check (`robot.skills.grasp`): an arm path through the hip
    (that push's right-arm plan, taken as a grasp path, fingers open) touches the robot's
    own body; the arm held at its posture does not."""
    from robot.skills.grasp import GraspPlan, _touches_own_body
    from robot.skills.grasp_poses import GraspCandidate, GraspKind
    from robot.skills.motion import WorldClearance

    case = draw_push(0, 4, "armar3")
    obj = case.scene.object(case.pushed)
    handles = RobotHandles.from_model(case.world.model, "armar3")
    model_data = copy.deepcopy(case.data)
    (into_hip, *_) = push_plans("armar3", case.world, obj, np.asarray(case.push.direction),
                                push_end_m("armar3", case.push, obj),
                                handles.posture(model_data), arms=("right",))
    candidate = GraspCandidate(GraspKind.TOP, "right", obj.pose.position_m, np.eye(3),
                               np.array([0.0, 0.0, -1.0]), 0.05)
    clearance = (model_data, WorldClearance(case.world, handles))

    def grasp(waypoints: np.ndarray) -> GraspPlan:
        return GraspPlan(candidate, into_hip.joint_names, waypoints, into_hip.waypoints_m, 0,
                         into_hip.min_limit_distance_rad)

    assert _touches_own_body(case.world, clearance, grasp(into_hip.joint_waypoints))
    at_posture = np.repeat(handles.q_of(model_data, into_hip.joint_names)[None], 2, axis=0)
    assert not _touches_own_body(case.world, clearance, grasp(at_posture))
