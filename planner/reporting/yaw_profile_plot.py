"""Thesis Fig. 5.8 for one push of a run: Δq_min against the hand yaw, one curve per arm.

The push is the first the robot made in the run, planned again in the model of the scene
it perceived before it (the arms at the start posture, where every push returns them)
over finely sampled yaws (`robot.skills.push_yaw_profile`). Yaws where an arm has no plan
are gaps in its curve; the arm and yaw the robot executed are marked, and so is the
largest Δq_min over the fine samples (§5.2.3's choice at that resolution; the robot
chose among `PUSH.yaw_samples` yaws and only motions that sweep no other object).
"""

from pathlib import Path

import numpy as np

from planner.execution.run_records import ExecutionRecord, RunResult
from robot.skills.push_yaw_profile import YAW_PROFILE_SAMPLES, YawProfile

__all__ = ["draw_yaw_profile", "first_robot_push", "profile_of"]

_COLOURS = {"left": "tab:blue", "right": "tab:orange"}


def first_robot_push(result: RunResult) -> ExecutionRecord | None:
    """The run's first push by the robot's arm when every action before it was a push
    (so that the arms stood at the start posture); None otherwise."""
    from planner.refinement.lift_refinement import SECURED_ACTIONS

    for record in result.executions:
        execution = record.execution
        if execution.candidate is None or record.action.name in SECURED_ACTIONS:
            return None  # a lift or a secured action came first: the arms moved
        if execution.executor == "robot" and execution.arm is not None:
            return record
    return None


def profile_of(result: RunResult, record: ExecutionRecord,
               yaw_samples: int = YAW_PROFILE_SAMPLES) -> YawProfile:
    """The yaw profile of `record`'s push, in the model of the scene perceived before it."""
    from planner.execution.robot_push_plan import push_end_m
    from robot.scene_world import RobotHandles, build_robot_world, new_robot_data
    from robot.skills.push_yaw_profile import yaw_profile

    robot = result.scenario.robot
    perceived = [p for p in result.perceptions if p.step == record.step - 1][-1].scene
    candidate = record.execution.candidate.candidate
    obj = perceived.object(candidate.moved)
    world = build_robot_world(perceived, robot)
    data = new_robot_data(world)
    posture = RobotHandles.from_model(world.model, robot).posture(data)
    return yaw_profile(robot, world, obj, np.asarray(candidate.push.direction),
                       push_end_m(robot, candidate.push, obj), posture, yaw_samples)


def draw_yaw_profile(profile: YawProfile, path: Path, title: str,
                     executed: tuple[str, float] | None = None) -> None:
    """Draws `profile` to `path`; `executed` = (arm, yaw [rad]) the robot pushed with."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(7.0, 4.2), dpi=110)
    yaws = profile.yaws_rad
    top = max([float(np.nanmax(v)) for v in profile.min_limit_distance_rad.values()
               if np.isfinite(v).any()] or [0.3])
    for row, (arm, values) in enumerate(profile.min_limit_distance_rad.items()):
        feasible = np.isfinite(values)
        colour = _COLOURS.get(arm)
        axes.plot(yaws, values, "-", color=colour, lw=1.8,
                  label=f"{arm} arm ({int(feasible.sum())}/{len(yaws)} yaws feasible)")
        axes.plot(yaws[feasible], values[feasible], ".", color=colour, ms=4)
        # a rug of the yaws where this arm has no plan, under the curves
        axes.plot(yaws[~feasible], np.full(int((~feasible).sum()), -(0.04 + 0.05 * row) * top),
                  "|", color=colour, ms=7, label=f"{arm} arm: no plan")
    if profile.best is not None:
        best = profile.best
        axes.plot([best.yaw_rad], [best.min_limit_distance_rad], "*", ms=14, color="gold",
                  markeredgecolor="black",
                  label=f"largest Δq_min: {best.arm}, {np.degrees(best.yaw_rad):.0f}°")
    if executed is not None:
        arm, yaw = executed
        values = profile.min_limit_distance_rad.get(arm)
        k = int(np.argmin(np.abs(yaws - yaw)))
        label = f"executed: {arm}, {np.degrees(yaw):.0f}°"
        if values is not None and np.isfinite(values[k]):
            axes.plot([yaw], [values[k]], "o", ms=11, mfc="none", mec="red", mew=2,
                      label=label)
        else:
            axes.axvline(yaw, color="red", ls="--", lw=1.2, label=label)
    axes.set_xlim(-np.pi / 2 - 0.05, np.pi / 2 + 0.05)
    axes.set_xticks(np.linspace(-np.pi / 2, np.pi / 2, 7))
    axes.set_xticklabels([f"{d:.0f}°" for d in np.linspace(-90, 90, 7)])
    axes.set_xlabel("hand yaw relative to the push direction")
    axes.set_ylabel("Δq_min: least distance to a joint limit (rad)")
    axes.set_ylim(bottom=-0.15 * top)
    axes.axhline(0.0, color="black", lw=0.6)
    axes.grid(alpha=0.3)
    axes.legend(fontsize=7, loc="best")
    axes.set_title(title, fontsize=9)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, bbox_inches="tight")
    plt.close(figure)
