"""The pictures of a `stacktamp run` report: scenes, sampled pushes over a top view,
the support graph, Δq_min against the hand yaw for the first robot push (thesis Figs.
3.5, 5.6, 5.8, 5.10)."""

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from perception.scene import Scene
from planner.abstraction.grounding import DEFAULT_GROUNDING, SIDES, side_region
from planner.action_bindings import bound_or_none
from planner.execution.run_records import RunResult
from planner.refinement.plan_refinement import ActionAttempt, CandidateEvaluation
from robot.skills.push_yaw_profile import YAW_PROFILE_SAMPLES

__all__ = ["draw_candidates", "render_pictures"]


def _plot_xy(points_xy: np.ndarray) -> np.ndarray:
    """World (x, y) -> plot (-y, x): the robot looks up the page, its left is left."""
    points_xy = np.asarray(points_xy, dtype=float).reshape(-1, 2)
    return np.column_stack([-points_xy[:, 1], points_xy[:, 0]])


def _draw_footprint(axes, obj, **style) -> None:
    from matplotlib.patches import Polygon as Patch

    xy = _plot_xy(np.asarray(obj.footprint().exterior.coords)[:, :2])
    axes.add_patch(Patch(xy, closed=True, **style))


def _draw_pushes(axes, evaluations: list[CandidateEvaluation], colour: str,
                 alpha: float) -> None:
    """The pushes of `evaluations` as arrows from where the hand meets the object to the
    push's end, in one call: a few hundred annotations take seconds to draw."""
    if not evaluations:
        return
    ends = np.array([e.candidate.push.end_m[:2] for e in evaluations], dtype=float)
    directions = np.array([e.candidate.push.direction[:2] for e in evaluations], dtype=float)
    travel = np.array([max(e.candidate.travel_m, 0.03) for e in evaluations])
    begins = _plot_xy(ends - directions * travel[:, None])
    arrows = _plot_xy(ends) - begins
    axes.quiver(begins[:, 0], begins[:, 1], arrows[:, 0], arrows[:, 1], color=colour,
                alpha=alpha, angles="xy", scale_units="xy", scale=1.0, width=0.0025,
                headwidth=4, headlength=5)


def draw_candidates(
    attempt: ActionAttempt, path: Path, title: str, chosen: CandidateEvaluation | None = None,
    observed: Scene | None = None, strokes: Sequence[CandidateEvaluation] = (),
) -> None:
    """Top view of the sampled pushes: grey rejected, green valid, red the chosen one with
    the predicted pose of the pushed object; blue dashed where it really ended; `strokes`
    (a push planned in several): each numbered, purple, with where it leaves the object."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    start = attempt.start
    figure, axes = plt.subplots(figsize=(7.6, 6.0), dpi=110)
    bound = bound_or_none(attempt.action)
    reference, side = (bound.reference, bound.side) if bound is not None else (None, None)
    names = {obj.name.lower(): obj.name for obj in start.objects}
    if reference in names and side in SIDES:
        region = side_region(start.object(names[reference]), side, DEFAULT_GROUNDING)
        xy = _plot_xy(np.asarray(region.exterior.coords)[:, :2])
        axes.fill(xy[:, 0], xy[:, 1], color="tab:green", alpha=0.12, lw=0,
                  label=f"region({reference}, {side})")
    for obj in start.objects:
        _draw_footprint(axes, obj, facecolor=obj.rgba[:3], alpha=0.55, edgecolor="black", lw=1)
        centre = _plot_xy(obj.pose.position_m[:2])[0]
        axes.text(*centre, obj.name, ha="center", va="center", fontsize=8)
    _draw_pushes(axes, [e for e in attempt.evaluations if not e.valid], "gray", 0.25)
    _draw_pushes(axes, [e for e in attempt.evaluations if e.valid], "tab:green", 0.55)
    if chosen is not None:
        c = chosen.candidate
        end = np.asarray(c.push.end_m[:2])
        begin = end - np.asarray(c.push.direction[:2]) * max(c.travel_m, 0.03)
        (u0, v0), (u1, v1) = _plot_xy(begin)[0], _plot_xy(end)[0]
        axes.annotate("", xy=(u1, v1), xytext=(u0, v0),
                      arrowprops={"arrowstyle": "-|>", "color": "red", "lw": 2.4})
        _draw_footprint(axes, chosen.predicted.object(c.moved), fill=False, edgecolor="red",
                        lw=2, label=f"{c.moved} predicted")
        if observed is not None:
            _draw_footprint(axes, observed.object(c.moved), fill=False, edgecolor="tab:blue",
                            lw=1.6, linestyle="--", label=f"{c.moved} observed")
    _draw_strokes(axes, strokes)
    shown = [obj.footprint() for obj in start.objects]
    shown += [s.predicted.object(s.candidate.moved).footprint() for s in strokes]
    corners = np.concatenate([np.asarray(f.exterior.coords)[:, :2] for f in shown])
    xs, ys = corners[:, 0], corners[:, 1]
    margin = 0.25
    axes.set_xlim(-max(ys) - margin, -min(ys) + margin)
    axes.set_ylim(min(xs) - margin, max(xs) + margin)
    axes.set_aspect("equal")
    axes.set_xlabel("-y (m): robot's right →")
    axes.set_ylabel("x (m): away from the robot ↑")
    axes.plot([], [], color="gray", label="rejected push")
    axes.plot([], [], color="tab:green", label="valid push")
    if chosen is not None:
        axes.plot([], [], color="red", lw=2.4, label="chosen push")
    if strokes:
        axes.plot([], [], color="tab:purple", lw=2.0, label="planned strokes")
    axes.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7, frameon=False)
    axes.set_title(title, fontsize=9)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, bbox_inches="tight")
    plt.close(figure)


def _draw_strokes(axes, strokes: Sequence[CandidateEvaluation]) -> None:
    """The planned strokes in order: arrows numbered 1, 2, ... and the pushed object's
    predicted footprint after each (dotted)."""
    for number, stroke in enumerate(strokes, start=1):
        c = stroke.candidate
        end = np.asarray(c.push.end_m[:2])
        begin = end - np.asarray(c.push.direction[:2]) * max(c.travel_m, 0.03)
        (u0, v0), (u1, v1) = _plot_xy(begin)[0], _plot_xy(end)[0]
        axes.annotate("", xy=(u1, v1), xytext=(u0, v0),
                      arrowprops={"arrowstyle": "-|>", "color": "tab:purple", "lw": 2.0})
        axes.text((u0 + u1) / 2, (v0 + v1) / 2, str(number), color="tab:purple",
                  fontsize=10, fontweight="bold", ha="center", va="center")
        _draw_footprint(axes, stroke.predicted.object(c.moved), fill=False,
                        edgecolor="tab:purple", lw=1.2, linestyle=":")


class _Renderer:
    """Renders scenes of one scenario (the robot-less world) from the overview camera."""

    def __init__(self, result: RunResult) -> None:
        from robot.world import build_world

        self.world = build_world(result.scenario.scene)
        self.data = self.world.new_data()

    def save(self, scene: Scene, path: Path, title: str) -> None:
        import mujoco

        from robot.render import render_world, save_picture

        poses = {obj.name: obj.pose for obj in scene.objects}
        for index, name in enumerate(self.world.scene.names):
            if name in poses:
                address = self.world.qpos_addresses[index]
                self.data.qpos[address:address + 3] = poses[name].position_m
                self.data.qpos[address + 3:address + 7] = poses[name].quat_wxyz
        mujoco.mj_forward(self.world.model, self.data)
        save_picture(render_world(self.world, self.data, width=720, height=540), path, title)


def render_pictures(result: RunResult, out_dir: Path,
                    yaw_samples: int = YAW_PROFILE_SAMPLES) -> tuple[dict, list[Path], list[str]]:
    names: dict = {"scenes": {}, "pushes": {}, "failed": {}, "support": None,
                   "yaw_profile": None}
    written: list[Path] = []
    notes: list[str] = []
    try:
        renderer = _Renderer(result)
        scenes = [(0, result.initial_scene, "before the first push")]
        scenes += [(e.step, e.after, f"after push {e.step}: {e.action}")
                   for e in result.executions]
        for step, scene, title in scenes:
            path = out_dir / f"scene_{step}.png"
            renderer.save(scene, path, title)
            names["scenes"][step] = path.name
            written.append(path)
    except Exception as error:  # no OpenGL context on this machine, and the like
        notes.append(f"scene pictures not rendered ({type(error).__name__}: {error}; on a "
                     "machine without a display set MUJOCO_GL=egl)")
    for record in result.executions:
        path = out_dir / f"push_{record.step}.png"
        attempt = record.refined.attempt
        if attempt is None:  # a lift: no sampled pushes to draw
            continue
        strokes = record.refined.strokes
        counted = (f"0/{len(attempt.evaluations)} single pushes valid, stroke "
                   f"{record.stroke} of {record.strokes_planned}" if strokes else
                   f"{attempt.valid_count}/{len(attempt.evaluations)} valid")
        draw_candidates(attempt, path, f"push {record.step}: {record.action} — {counted}",
                        record.execution.candidate, record.after, strokes)
        names["pushes"][record.step] = path.name
        written.append(path)
    for r, planning_round in enumerate(result.rounds):
        refinements = ([e.refinement for e in planning_round.task.episodes]
                       or [planning_round.task.refinement])
        for e, refinement in enumerate(refinements):
            if refinement is None or refinement.failing_attempt is None:
                continue
            attempt = refinement.failing_attempt
            path = out_dir / f"failed_{r}_{e}.png"
            draw_candidates(attempt, path, f"no valid push for action {attempt.index + 1} "
                            f"{attempt.action} (0/{len(attempt.evaluations)})")
            names["failed"][(r, e)] = path.name
            written.append(path)
    names["yaw_profile"] = _yaw_profile(result, out_dir, written, yaw_samples) \
        if yaw_samples else None
    for k, perception in enumerate(result.perceptions):
        if perception.second_look_views:
            path = out_dir / f"second_look_{k}.png"
            _draw_views(perception, path)
            names.setdefault("second_looks", {})[k] = path.name
            written.append(path)
    if result.perceptions:
        from planner.reporting.support_plot import draw_support_graph

        path = out_dir / "support.png"
        first = result.perceptions[0]
        draw_support_graph(first.support, first.scene, path, "perceived support: supporter → "
                           "supported, P(SUPP)")
        names["support"] = path.name
        written.append(path)
    return names, written, notes


def _draw_views(perception, path: Path) -> None:
    """The colour images of a look's two views side by side."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    first, second = perception.second_look_views
    figure, axes = plt.subplots(1, 2, figsize=(10, 3.9))
    titles = ("first view: the head camera",
              f"second view: {perception.second_look.get('view', '')}")
    for ax, image, title in zip(axes, (first, second), titles, strict=True):
        ax.imshow(image)
        ax.set_title(title, fontsize=9)
        ax.axis("off")
    figure.suptitle(f"second look after {perception.step} actions", fontsize=10)
    figure.savefig(path, bbox_inches="tight")
    plt.close(figure)


def _yaw_profile(result: RunResult, out_dir: Path, written: list[Path],
                 yaw_samples: int) -> dict | None:
    """Fig. 5.8 for the run's first robot push (`planner.reporting.yaw_profile_plot`): the picture
    and its numbers, or None when the robot made no push with the arms at the start."""
    from planner.reporting.yaw_profile_plot import draw_yaw_profile, first_robot_push, profile_of

    record = first_robot_push(result)
    if record is None:
        return None
    profile = profile_of(result, record, yaw_samples)
    arm, yaw = record.execution.arm, float(record.execution.yaw_rad or 0.0)
    path = out_dir / f"yaw_profile_{record.step}.png"
    draw_yaw_profile(profile, path, f"push {record.step}: {record.action} — Δq_min against "
                     f"the hand yaw, {len(profile.yaws_rad)} yaws (planned in "
                     f"{profile.time_s:.1f} s)", (arm, yaw))
    written.append(path)
    best = profile.best

    def rounded(values: np.ndarray) -> list[float | None]:
        return [None if not np.isfinite(v) else round(float(v), 4) for v in values]

    return {"step": record.step, "file": path.name, "time_s": round(profile.time_s, 2),
            "yaws_deg": [round(float(np.degrees(y)), 2) for y in profile.yaws_rad],
            "min_limit_distance_rad": {a: rounded(v) for a, v in
                                       profile.min_limit_distance_rad.items()},
            "best": None if best is None else {
                "arm": best.arm, "yaw_deg": round(float(np.degrees(best.yaw_rad)), 2),
                "min_limit_distance_rad": round(best.min_limit_distance_rad, 4)},
            "executed": {"arm": arm, "yaw_deg": round(float(np.degrees(yaw)), 2)}}
