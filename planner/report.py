"""The report of a `stacktamp run`: `report.json`, `report.html` and its pictures.

    files = write_report(result, Path("out/run"))

Pictures (PNG, beside the HTML):

- ``scene_0.png`` the settled scene, ``scene_K.png`` after push K (MuJoCo, overview camera);
- ``push_K.png`` the sampled pushes of action K over a top view of the table, the chosen
  one and the predicted and observed poses of the pushed object (thesis Figs. 5.6, 5.10);
- ``failed_R_E.png`` the candidates of an action that had none valid (round R, episode E);
- ``support.png`` the perceived support graph at the start.

The JSON holds every number the HTML shows; with the same scenario and seed it is the
same except for the timings.
"""

import html
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from perception.scene import Scene
from planner.run_records import ExecutionRecord, RunResult
from planner.grounding import DEFAULT_GROUNDING, SIDES, side_region
from planner.refinement import ActionAttempt, CandidateEvaluation, PlanRefinement
from planner.scenario import task_text

__all__ = ["ReportFiles", "report_json", "write_report"]

REPORT_VERSION = 1


@dataclass(frozen=True)
class ReportFiles:
    json_path: Path
    html_path: Path
    pictures: tuple[Path, ...]
    notes: tuple[str, ...]
    """Pictures that could not be made, and why."""


def _r(value: float, digits: int = 4) -> float:
    return round(float(value), digits) + 0.0


def _object_json(obj) -> dict:
    return {
        "name": obj.name, "shape": obj.primitive.shape,
        "size": [_r(s) for s in obj.primitive.to_size_list()],
        "pos": [_r(v) for v in obj.pose.position_m],
        "yaw_deg": _r(np.degrees(obj.pose.yaw_rad), 2),
        "quat": [_r(v) for v in obj.pose.quat_wxyz],
    }


def _scene_json(scene: Scene) -> list[dict]:
    return [_object_json(obj) for obj in scene.objects]


def _poses(scene: Scene) -> dict:
    return {obj.name: {"pos": [_r(v) for v in obj.pose.position_m],
                       "yaw_deg": _r(np.degrees(obj.pose.yaw_rad), 2)} for obj in scene.objects}


def _position_errors(predicted: Scene, observed: Scene) -> dict:
    errors = {}
    for obj in observed.objects:
        try:
            expected = predicted.object(obj.name)
        except KeyError:
            continue
        errors[obj.name] = _r(np.linalg.norm(obj.pose.position_m[:2]
                                             - expected.pose.position_m[:2]))
    return errors


def _attempt_json(attempt: ActionAttempt, with_candidates: bool) -> dict:
    entry = {
        "action": str(attempt.action), "index": attempt.index, "moved": attempt.moved,
        "candidates": len(attempt.evaluations), "valid": attempt.valid_count,
        "rejections": attempt.rejection_counts(), "blamed": attempt.blamed_counts(),
        "prediction_time_s": _r(attempt.predict_time_s, 3), "time_s": _r(attempt.time_s, 3),
    }
    if with_candidates:
        entry["sampled"] = [e.to_json() for e in attempt.evaluations]
    return entry


def _refined_json(refined) -> dict:
    if refined.lift is not None:
        return refined.lift.to_json()
    return _attempt_json(refined.attempt, False) | {"chosen": refined.chosen.to_json(),
                                                     "rank": refined.rank}


def _refinement_json(refinement: PlanRefinement | None) -> dict | None:
    if refinement is None:
        return None
    entry = {
        "status": refinement.status.value, "reason": refinement.reason,
        "plan": [str(a) for a in refinement.plan], "backtracks": refinement.backtracks,
        "time_s": _r(refinement.time_s, 3), "events": list(refinement.events),
        "actions": [_refined_json(a) for a in refinement.actions],
    }
    if refinement.failed_at is not None:
        entry["failed_at"] = refinement.failed_at
        entry["failing"] = _attempt_json(refinement.failing_attempt, False)
    return entry


def _execution_json(record: ExecutionRecord) -> dict:
    attempt = record.refined.attempt
    executed = record.execution.candidate
    expected = record.execution.expected
    return {
        "step": record.step, "round": record.round, "plan_index": record.plan_index,
        "action": str(record.action), "executor": record.execution.executor,
        "executor_detail": record.execution.detail, "executor_success": record.execution.success,
        "execution_time_s": _r(record.execution.time_s, 3),
        "refinement": None if attempt is None else _attempt_json(attempt, True),
        "chosen": None if record.refined.chosen is None else record.refined.chosen.to_json(),
        "executed": None if executed is None else executed.to_json(),
        "secured": record.execution.fall,
        "predicted": _poses(expected), "observed": _poses(record.after),
        "perceived": _poses(record.perception.scene),
        "prediction_error_m": _position_errors(expected, record.after),
        "robot_dry_run": None if record.execution.dry_run is None else {
            "predicted": _poses(record.execution.dry_run.predicted),
            "error_m": _position_errors(record.execution.dry_run.predicted, record.after)},
        "robot_could_not": list(record.execution.rejected),
        "effects_hold": record.effects.adds_hold, "effects": record.effects.describe(),
        "goal_holds": record.goal_holds, "verdict": record.verdict,
    }


def _rounds_json(result: RunResult) -> list[dict]:
    rounds = []
    for planning_round in result.rounds:
        task = planning_round.task
        entry = {
            "kind": planning_round.kind, "step": planning_round.step,
            "status": task.status.value, "reason": task.reason,
            "plan": [str(a) for a in task.plan], "time_s": _r(task.time_s, 3),
            "bans": [ban.to_json() for ban in task.bans],
        }
        if planning_round.kind == "plan":
            entry["replans"] = task.replans
            entry["episodes"] = [{
                "planner_status": e.plan_result.status.value,
                "planner_reason": e.plan_result.reason,
                "planning_time_s": _r(e.plan_result.planning_time_s, 3),
                "plan": [str(a) for a in e.plan],
                "refinement": _refinement_json(e.refinement),
            } for e in task.episodes]
        else:
            entry["refinement"] = _refinement_json(task.refinement)
        rounds.append(entry)
    return rounds


def _timings(result: RunResult) -> dict:
    planning = [e.plan_result.planning_time_s for r in result.rounds for e in r.task.episodes]
    refinement, seen = [], set()
    for planning_round in result.rounds:
        refinements = ([e.refinement for e in planning_round.task.episodes] or
                       [planning_round.task.refinement])
        for r in refinements:
            if r is None:
                continue
            attempts = [a.attempt for a in r.actions if a.attempt is not None]
            if r.failing_attempt is not None:
                attempts.append(r.failing_attempt)
            # a replanned episode repeats the attempts of the prefix it kept
            refinement += [a.time_s for a in attempts if id(a) not in seen]
            seen |= {id(a) for a in attempts}
    return {
        "total": _r(result.time_s, 3),
        "perception": [_r(p.time_s, 3) for p in result.perceptions],
        "planning": [_r(t, 3) for t in planning],
        "refinement_per_action": [_r(t, 3) for t in refinement],
        "execution": [_r(e.execution.time_s, 3) for e in result.executions],
    }


def decisions(result: RunResult) -> list[str]:
    """The run told in plain language, one sentence per decision."""
    lines = []
    scenario = result.scenario
    lines.append(f"Task: {task_text(scenario)} in scenario {scenario.name!r} (seed {result.seed}); "
                 f"effects predicted by the {result.effects_model} model; pushes executed by "
                 f"{result.executor_note}.")
    for record in result.perceptions[:1]:
        how = ("the true geometry" if record.mode == "ground_truth" else
               f"the depth camera ({scenario.perception.noise} noise) and primitive fitting")
        objects = ", ".join(f"{o.name} at ({o.pose.position_m[0]:.2f}, "
                            f"{o.pose.position_m[1]:.2f})" for o in record.scene.objects)
        lines.append(f"Perceived with {how} in {record.time_s:.1f} s: {objects}.")
        strong = [e for e in record.support.edges if e.probability >= 0.5
                  and e.supporter != "table"]
        if strong:
            lines.append("Support: " + "; ".join(
                f"{e.supporter} supports {e.supported} (P = {e.probability:.2f}, {e.kind})"
                for e in strong) + ".")
        else:
            lines.append("Support: every object stands on the table (no P(SUPP) between "
                         "objects reaches 0.5), so each push needs one hand only.")
    for planning_round in result.rounds:
        task = planning_round.task
        if planning_round.kind == "plan":
            when = "At the start" if planning_round.step == 0 else \
                f"After push {planning_round.step}"
            told: tuple[str, ...] = ()
            for number, episode in enumerate(task.episodes):
                plan = " ".join(str(a) for a in episode.plan) or "(none)"
                verb = "planned" if number == 0 else "replanned"
                lines.append(f"{when}, {verb} with {episode.plan_result.engine} in "
                             f"{episode.plan_result.planning_time_s:.1f} s: {plan}.")
                if episode.refinement is None:
                    lines.append(f"The planner found no plan: {episode.plan_result.reason}.")
                    continue
                events = episode.refinement.events
                # a replanned episode repeats the events of the prefix it kept
                same = 0
                while same < min(len(told), len(events)) and told[same] == events[same]:
                    same += 1
                lines += [f"Refinement: {e}." for e in events[same:]]
                told = events
            earlier = {id(b) for r in result.rounds[:result.rounds.index(planning_round)]
                       for b in r.task.bans}
            lines += [f"Forbidden: {b.describe()}." for b in task.bans if id(b) not in earlier]
        else:
            lines.append(f"After push {planning_round.step}, the rest of the plan was refined "
                         f"again from the perceived scene: {task.reason}.")
            if task.refinement is not None:
                lines += [f"Refinement: {e}." for e in task.refinement.events]
        for record in result.executions:
            if record.round == result.rounds.index(planning_round) and \
                    record.execution.candidate is None:
                lines.append(f"Action {record.step}: {record.action} by the robot "
                             f"({record.execution.detail}). "
                             + (f"Securing hand: {record.execution.fall}. "
                                if record.execution.fall else "")
                             + f"{record.verdict[0].upper()}{record.verdict[1:]}.")
            elif record.round == result.rounds.index(planning_round):
                executed = record.execution.candidate
                moved = executed.candidate.moved
                predicted = executed.predicted.object(moved).pose.position_m
                observed = record.after.object(moved).pose.position_m
                error = np.linalg.norm(observed[:2] - predicted[:2])
                dry = record.execution.dry_run
                dry_text = ""
                if dry is not None:
                    where = dry.predicted.object(moved).pose.position_m
                    dry_text = (f", by the robot's dry run at ({where[0]:.2f}, "
                                f"{where[1]:.2f})")
                lines.append(
                    f"Push {record.step}: {record.action} by the {record.execution.executor} "
                    f"({record.execution.detail}); {moved} predicted at ({predicted[0]:.2f}, "
                    f"{predicted[1]:.2f}){dry_text}, ended at ({observed[0]:.2f}, "
                    f"{observed[1]:.2f}) ({100 * error:.1f} cm from the prediction). "
                    f"{record.verdict[0].upper()}{record.verdict[1:]}.")
    lines.append(f"Result: {result.status.value}: {result.reason}.")
    return lines


def report_json(result: RunResult) -> dict:
    scenario = result.scenario
    return {
        "stacktamp_run_report": REPORT_VERSION,
        "scenario": {"name": scenario.name, "path": str(scenario.source_path),
                     "robot": scenario.robot, "domain": scenario.task.domain_path.name,
                     "goal": task_text(scenario), "perception": scenario.perception.mode},
        "seed": result.seed,
        "status": result.status.value, "succeeded": result.succeeded, "reason": result.reason,
        "failed_at": result.failed_at,
        "options": {"effects": result.effects_model,
                    "samples_per_action": result.samples_per_action,
                    "executor": result.options.executor,
                    "time_limit_s": result.options.time_limit_s},
        "executor": result.executor_note,
        "replans": result.replans,
        "refinement_replans": sum(r.task.replans for r in result.rounds if r.kind == "plan"),
        "timings_s": _timings(result),
        "initial_scene": _scene_json(result.initial_scene),
        "final_scene": _scene_json(result.final_scene),
        "perceptions": [{
            "step": p.step, "mode": p.mode, "time_s": _r(p.time_s, 3),
            "objects": _scene_json(p.scene), "skipped": list(p.skipped),
            "warnings": list(p.warnings), "support": p.support.to_json(),
        } for p in result.perceptions],
        "rounds": _rounds_json(result),
        "executions": [_execution_json(e) for e in result.executions],
        "decisions": decisions(result),
    }


# --- pictures -------------------------------------------------------------------------------


def _plot_xy(points_xy: np.ndarray) -> np.ndarray:
    """World (x, y) -> plot (-y, x): the robot looks up the page, its left is left."""
    points_xy = np.asarray(points_xy, dtype=float).reshape(-1, 2)
    return np.column_stack([-points_xy[:, 1], points_xy[:, 0]])


def _draw_footprint(axes, obj, **style) -> None:
    from matplotlib.patches import Polygon as Patch

    xy = _plot_xy(np.asarray(obj.footprint().exterior.coords)[:, :2])
    axes.add_patch(Patch(xy, closed=True, **style))


def draw_candidates(
    attempt: ActionAttempt, path: Path, title: str, chosen: CandidateEvaluation | None = None,
    observed: Scene | None = None,
) -> None:
    """Top view of the sampled pushes: grey rejected, green valid, red the chosen one with
    the predicted pose of the pushed object; blue dashed where it really ended."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    start = attempt.start
    figure, axes = plt.subplots(figsize=(7.6, 6.0), dpi=110)
    reference = attempt.action.args[1] if len(attempt.action.args) > 1 else None
    names = {obj.name.lower(): obj.name for obj in start.objects}
    if reference in names and len(attempt.action.args) > 2 and attempt.action.args[2] in SIDES:
        region = side_region(start.object(names[reference]), attempt.action.args[2],
                             DEFAULT_GROUNDING)
        xy = _plot_xy(np.asarray(region.exterior.coords)[:, :2])
        axes.fill(xy[:, 0], xy[:, 1], color="tab:green", alpha=0.12, lw=0,
                  label=f"region({reference}, {attempt.action.args[2]})")
    for obj in start.objects:
        _draw_footprint(axes, obj, facecolor=obj.rgba[:3], alpha=0.55, edgecolor="black", lw=1)
        centre = _plot_xy(obj.pose.position_m[:2])[0]
        axes.text(*centre, obj.name, ha="center", va="center", fontsize=8)
    for evaluation in attempt.evaluations:
        c = evaluation.candidate
        end = np.asarray(c.push.end_m[:2])
        begin = end - np.asarray(c.push.direction[:2]) * max(c.travel_m, 0.03)
        (u0, v0), (u1, v1) = _plot_xy(begin)[0], _plot_xy(end)[0]
        colour, alpha, width = (("tab:green", 0.55, 0.8) if evaluation.valid
                                else ("gray", 0.25, 0.5))
        axes.annotate("", xy=(u1, v1), xytext=(u0, v0),
                      arrowprops={"arrowstyle": "->", "color": colour, "alpha": alpha,
                                  "lw": width})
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
    xs = [p for obj in start.objects for p in np.asarray(obj.footprint().exterior.coords)[:, 0]]
    ys = [p for obj in start.objects for p in np.asarray(obj.footprint().exterior.coords)[:, 1]]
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
    axes.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7, frameon=False)
    axes.set_title(title, fontsize=9)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, bbox_inches="tight")
    plt.close(figure)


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


def _pictures(result: RunResult, out_dir: Path) -> tuple[dict, list[Path], list[str]]:
    names: dict = {"scenes": {}, "pushes": {}, "failed": {}, "support": None}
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
        draw_candidates(attempt, path, f"push {record.step}: {record.action} — "
                        f"{attempt.valid_count}/{len(attempt.evaluations)} valid",
                        record.execution.candidate, record.after)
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
    if result.perceptions:
        from planner.support_plot import draw_support_graph

        path = out_dir / "support.png"
        first = result.perceptions[0]
        draw_support_graph(first.support, first.scene, path, "perceived support: supporter → "
                           "supported, P(SUPP)")
        names["support"] = path.name
        written.append(path)
    return names, written, notes


def _html(result: RunResult, data: dict, pictures: dict, notes: list[str]) -> str:
    e = html.escape

    def image(name: str | None, caption: str) -> str:
        if not name:
            return ""
        return (f'<figure><img src="{e(name)}" alt="{e(caption)}">'
                f"<figcaption>{e(caption)}</figcaption></figure>")

    colour = "#1a7f37" if result.succeeded else "#b42318"
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'>",
        f"<title>stacktamp run: {e(result.scenario.name)}</title>",
        "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.45}"
        "figure{display:inline-block;margin:.4em;vertical-align:top}"
        "img{max-width:520px;border:1px solid #ccc}figcaption{font-size:.85em;color:#555}"
        "table{border-collapse:collapse;font-size:.9em}td,th{border:1px solid #ccc;"
        "padding:.2em .5em;text-align:right}th{background:#f3f3f3}td.l{text-align:left}"
        "li{margin:.2em 0}</style></head><body>",
        f"<h1>stacktamp run: {e(result.scenario.name)}</h1>",
        f"<p style='font-size:1.2em;color:{colour}'><b>{e(result.status.value)}</b>: "
        f"{e(result.reason)}</p>",
        f"<p>Goal <code>{e(task_text(result.scenario))}</code> · seed {result.seed} · effect "
        f"model <b>{e(result.effects_model)}</b> · executor: {e(result.executor_note)} · "
        f"{len(result.executions)} pushes · {data['refinement_replans']} replans in "
        f"refinement, {result.replans} after execution · {result.time_s:.1f} s</p>",
        "<h2>What happened</h2><ol>",
        *[f"<li>{e(line)}</li>" for line in data["decisions"]],
        "</ol>",
        "<h2>Scene and support</h2>",
        image(pictures["scenes"].get(0), "the settled scene before the first push"),
        image(pictures["support"], "perceived support graph"),
    ]
    if data["perceptions"]:
        parts.append("<table><tr><th>object</th><th>shape</th><th>size (m)</th><th>x</th>"
                     "<th>y</th><th>z</th><th>yaw (°)</th></tr>")
        for obj in data["perceptions"][0]["objects"]:
            parts.append(f"<tr><td class=l>{e(obj['name'])}</td><td class=l>{obj['shape']}</td>"
                         f"<td>{' × '.join(f'{s:.3f}' for s in obj['size'])}</td>"
                         + "".join(f"<td>{v:.3f}</td>" for v in obj["pos"])
                         + f"<td>{obj['yaw_deg']:.1f}</td></tr>")
        parts.append("</table><p>Perceived at the start.</p>")
    parts.append("<h2>Actions</h2>")
    for record, entry in zip(result.executions, data["executions"], strict=True):
        chosen = entry["executed"]
        parts.append(f"<h3>Action {record.step}: <code>{e(str(record.action))}</code></h3>")
        if chosen is None:  # a lift
            secured = f" Securing hand: {e(entry['secured'])}." if entry["secured"] else ""
            parts.append(f"<p>Executed by the {e(entry['executor'])} "
                         f"({e(entry['executor_detail'])}).{secured} {e(record.verdict)}.</p>")
            parts.append(image(pictures["scenes"].get(record.step),
                               f"after action {record.step}"))
            continue
        if entry["secured"]:
            parts.append(f"<p>Securing hand: {e(entry['secured'])}.</p>")
        parts.append(
            f"<p>{entry['refinement']['valid']} of {entry['refinement']['candidates']} sampled "
            f"pushes valid (rejected: {e(json.dumps(entry['refinement']['rejections']))}); "
            f"refinement {entry['refinement']['time_s']:.2f} s, of which batched prediction "
            f"{entry['refinement']['prediction_time_s']:.2f} s. Executed: push "
            f"{e(chosen['moved'])} towards {chosen['yaw_deg']:.0f}°, hand stopping at "
            f"({chosen['end_m'][0]:.3f}, {chosen['end_m'][1]:.3f}, {chosen['end_m'][2]:.3f}) m, "
            f"{100 * chosen['travel_m']:.0f} cm, by the {e(entry['executor'])} "
            f"({e(entry['executor_detail'])}).</p>")
        parts.append("<table><tr><th>object</th><th>predicted x, y</th><th>observed x, y</th>"
                     "<th>error (cm)</th></tr>")
        for name, predicted in entry["predicted"].items():
            observed = entry["observed"].get(name)
            if observed is None:
                continue
            error = entry["prediction_error_m"].get(name, float("nan"))
            parts.append(f"<tr><td class=l>{e(name)}</td><td>{predicted['pos'][0]:.3f}, "
                         f"{predicted['pos'][1]:.3f}</td><td>{observed['pos'][0]:.3f}, "
                         f"{observed['pos'][1]:.3f}</td><td>{100 * error:.1f}</td></tr>")
        parts.append(f"</table><p>{e(entry['effects'])}. {e(record.verdict)}.</p>")
        parts.append(image(pictures["pushes"].get(record.step),
                           "sampled pushes (grey rejected, green valid), the chosen one (red) "
                           "and the pushed object's predicted (red) and observed (blue) pose"))
        parts.append(image(pictures["scenes"].get(record.step), f"after push {record.step}"))
    if pictures["failed"]:
        parts.append("<h2>Actions without a valid push</h2>")
        for (r, ep), name in pictures["failed"].items():
            parts.append(image(name, f"round {r}, planning episode {ep + 1}"))
    parts.append("<h2>Plans</h2>")
    for entry in data["rounds"]:
        parts.append(f"<p><b>{e(entry['kind'])}</b> after {entry['step']} pushes: "
                     f"{e(entry['status'])} — <code>{e(' '.join(entry['plan']))}</code>"
                     f" ({e(entry['reason'])})</p>")
        if entry["bans"]:
            parts.append("<ul>" + "".join(f"<li>forbidden {e(b['action'])} where "
                                          f"{e(', '.join(b['context']) or 'nothing relates')}"
                                          "</li>" for b in entry["bans"]) + "</ul>")
    timings = data["timings_s"]
    parts.append("<h2>Timings (s)</h2><ul>" + "".join(
        f"<li>{e(k)}: {e(json.dumps(v))}</li>" for k, v in timings.items()) + "</ul>")
    if notes:
        parts.append("<h2>Notes</h2><ul>" + "".join(f"<li>{e(n)}</li>" for n in notes)
                     + "</ul>")
    parts.append("<p>Full numbers: <a href='report.json'>report.json</a>.</p></body></html>")
    return "\n".join(parts)


def write_report(result: RunResult, out_dir: Path) -> ReportFiles:
    """Writes `out_dir/report.json`, `out_dir/report.html` and the pictures."""
    out_dir.mkdir(parents=True, exist_ok=True)
    data = report_json(result)
    pictures, written, notes = _pictures(result, out_dir)
    data["pictures"] = {
        "scenes": {str(k): v for k, v in pictures["scenes"].items()},
        "pushes": {str(k): v for k, v in pictures["pushes"].items()},
        "failed": {f"{r}_{e}": v for (r, e), v in pictures["failed"].items()},
        "support": pictures["support"],
    }
    data["notes"] = notes
    json_path = out_dir / "report.json"
    json_path.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    html_path = out_dir / "report.html"
    html_path.write_text(_html(result, data, pictures, notes), encoding="utf-8")
    return ReportFiles(json_path, html_path, tuple(written), tuple(notes))
