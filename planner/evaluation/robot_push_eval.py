"""One push of `stacktamp eval robot-push`: the robot's arm in MuJoCo against the predictors.

Push k of seed S draws a scene of the push generator (`prediction.push.datagen`: 1-5
upright boxes, sizes, masses and frictions as in the model's training data) in a region
the robot reaches, on the scenarios' table, settles it in the robot's world (a scene whose
objects move more than 5 mm while settling is drawn again), and draws a push the
generator's way (`sample_push`: a random direction, ending inside a random object). The
push is a candidate as refinement samples them: the paddle's front face stops at e, its
frame `push_height_m` above the object's bottom. The robot plans it as `stacktamp run`
does (`planner.execution.robot_push_plan`: TCP endpoint, the best Δq_min among the plans that sweep
no other object), planned in the true world itself, and executes it; where it cannot, the
push is skipped and recorded as such. The paddle simulation and the learned model predict
the same push from the same settled scene (true geometry and physics: no perception).
Every random choice derives from (S, k), so pushes can be done in any order.
"""

import copy
import dataclasses
import time
from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np
import shapely

from perception.scene import Scene, SceneObject, Table
from planner.execution.robot_push_plan import (
    candidate_plans_and_self_blocks,
    first_clear_plan,
    push_end_m,
)
from planner.refinement.push_sampling import SAMPLING
from prediction.push import PushAction
from prediction.push.datagen import DATAGEN, DatagenConfig, sample_push, sample_scene, scene_rng
from robot.models.robot_data import RobotName
from robot.scene_world import build_robot_world, new_robot_data
from robot.settle import REST, settle
from robot.skills.push_execution import execute_push_plan
from robot.world import World

__all__ = ["REACH_REGIONS", "ROBOT_TABLE", "EvalPush", "draw_push", "evaluate_push",
           "reach_config"]

ROBOT_TABLE = Table(size_m=(1.2, 1.6, 0.04), top_z_m=0.85, center_xy_m=(0.75, 0.0))
"""The scenarios' table: its front edge 15 cm before the robot."""

REACH_REGIONS: dict[str, tuple[tuple[float, float], tuple[float, float]]] = {
    "armar6": ((0.6, 0.0), (0.4, 0.7)),
    "armar3": ((0.5, 0.0), (0.25, 0.5)),
}
"""Robot -> (centre, size) of the region the objects' centres are drawn in [m]: where its
hands reach fingers down (`robot.scene_world`: ARMAR-6 x 0.3-0.9 m, ARMAR-III x 0.3-0.7 m,
y within 0.3 m of the midline), less the room the hand needs behind an object."""

STABLE_TOLERANCE_M = DATAGEN.stable_tolerance_m


def reach_config(robot: RobotName) -> DatagenConfig:
    """The generator's ranges with the objects in `robot`'s region."""
    centre, size = REACH_REGIONS[robot]
    return dataclasses.replace(DATAGEN, region_center_m=centre, region_size_m=size)


@dataclass(frozen=True)
class EvalPush:
    """A settled scene with the robot in it and the push to evaluate there."""

    scene: Scene
    """The objects settled in the robot's world (true geometry and physics)."""
    push: PushAction
    """The candidate push: the paddle's front face stops at `end_m`."""
    pushed: str
    """The object the push ends in."""
    world: World = dataclasses.field(repr=False)
    """The robot world the scene was settled in."""
    data: mujoco.MjData = dataclasses.field(repr=False)
    """Its data, settled, the robot at its start posture."""


def _target(scene: Scene, end_m: np.ndarray) -> SceneObject:
    """The object whose footprint holds (or lies nearest to) the push's end."""
    point = shapely.Point(*end_m[:2])
    return min(scene.objects, key=lambda obj: obj.footprint().distance(point))


def draw_push(seed: int, index: int, robot: RobotName) -> EvalPush:
    """Push `index` of `seed`: a settled scene in the robot's world and a push in it."""
    rng = scene_rng(seed, index)
    config = reach_config(robot)
    while True:
        drawn = sample_scene(rng, config)
        scene = Scene(ROBOT_TABLE, drawn.objects)
        world = build_robot_world(scene, robot)
        data = new_robot_data(world)
        before = world.object_qpos(data)
        result = settle(world, data, REST)
        moved = np.linalg.norm(world.object_qpos(data)[:, :3] - before[:, :3], axis=1)
        if result.at_rest and np.all(moved < STABLE_TOLERANCE_M):
            break
    settled = world.current_scene(data)
    action = sample_push(rng, settled)
    target = _target(settled, action.end_m)
    end = np.array(action.end_m, dtype=float)
    end[2] = target.bottom_z_m + SAMPLING.push_height_m
    return EvalPush(settled, PushAction(action.direction, end), target.name, world, data)


def _poses(scene: Scene) -> dict[str, list[float]]:
    """Object -> [x, y, z, qw, qx, qy, qz]."""
    return {obj.name: [round(float(v), 6) for v in (*obj.pose.position_m, *obj.pose.quat_wxyz)]
            for obj in scene.objects}


def _case_json(case: EvalPush, tcp_end_m: np.ndarray) -> dict:
    return {
        "objects": [{"name": o.name, "size": [round(float(s), 4) for s in
                                              o.primitive.to_size_list()],
                     "mass": round(o.mass_kg, 4), "friction": round(o.friction, 4)}
                    for o in case.scene.objects],
        "table_top_z": case.scene.table.top_z_m,
        "pushed": case.pushed,
        "push": {"direction": [round(float(v), 6) for v in case.push.direction],
                 "end": [round(float(v), 6) for v in case.push.end_m],
                 "tcp_end": [round(float(v), 6) for v in tcp_end_m]},
        "before": _poses(case.scene),
    }


def evaluate_push(seed: int, index: int, robot: RobotName,
                  predictors: Mapping[str, object]) -> dict:
    """The record of push `index`: what the robot did, and what each of `predictors`
    (name -> `planner.refinement.effect_models.EffectModel`) foresaw; a push the robot cannot do is
    recorded as skipped (`status` "unreachable", "self-contact" or "sweeps"), without
    predictions."""
    t0 = time.perf_counter()
    case = draw_push(seed, index, robot)
    obj = case.scene.object(case.pushed)
    record = {"index": index, "seed": seed, "robot": robot,
              **_case_json(case, push_end_m(robot, case.push, obj))}
    t1 = time.perf_counter()
    model_data = copy.deepcopy(case.data)  # the robot plans in a copy: its model of the world
    plans, self_blocks = candidate_plans_and_self_blocks(robot, case.world, model_data, obj,
                                                         case.push)
    plan = first_clear_plan(robot, case.world, model_data, plans, case.pushed)
    timings = {"scene_s": t1 - t0, "plan_s": time.perf_counter() - t1}
    if plan is None:
        status = "sweeps" if plans else "self-contact" if self_blocks else "unreachable"
        reason = (f"each of the {len(plans)} plans sweeps another object" if plans
                  else "every plan drives an arm into the robot's own "
                  + ", ".join(sorted(set(self_blocks.values()))) if self_blocks
                  else "no arm and hand yaw reach the whole trajectory")
        return {**record, "status": status, "reason": reason, "feasible_plans": len(plans),
                "time_s": _rounded(timings)}
    t2 = time.perf_counter()
    outcome = execute_push_plan(case.world, case.data, robot, plan)
    timings["robot_s"] = time.perf_counter() - t2
    after = {"robot": _poses(case.world.current_scene(case.data))}
    for name, predictor in predictors.items():
        t3 = time.perf_counter()
        after[name] = _poses(predictor.predict(case.scene, [case.push])[0])
        timings[f"{name}_s"] = time.perf_counter() - t3
    return {
        **record, "status": "executed", "reason": outcome.reason,
        "feasible_plans": len(plans), "arm": plan.arm, "yaw_rad": round(plan.yaw_rad, 6),
        "lead_m": round(plan.lead_m, 5), "min_limit_distance_rad":
            round(plan.min_limit_distance_rad, 5),
        "skill_status": outcome.status.value,
        "end_error_m": None if outcome.end_error_m is None else round(outcome.end_error_m, 5),
        "after": after, "time_s": _rounded(timings),
    }


def _rounded(timings: dict[str, float]) -> dict[str, float]:
    return {k: round(v, 3) for k, v in timings.items()}
