"""The report of a `stacktamp run`: `report.json`, `report.html` and its pictures.

    files = write_report(result, Path("out/run"))

Pictures (PNG, beside the HTML):

- ``scene_0.png`` the settled scene, ``scene_K.png`` after push K (MuJoCo, overview camera);
- ``push_K.png`` the sampled pushes of action K over a top view of the table, the chosen
  one and the predicted and observed poses of the pushed object (thesis Figs. 5.6, 5.10);
- ``failed_R_E.png`` the candidates of an action that had none valid (round R, episode E);
- ``support.png`` the perceived support graph at the start;
- ``yaw_profile_K.png`` Δq_min against the hand yaw for each arm, for the run's first
  robot push K (thesis Fig. 5.8; its numbers are `report.json`'s ``yaw_profile``).

Videos (MP4): ``action_K.mp4``, the robot doing action K, seen from beside the table
(`planner.reporting.action_film`; ``videos=False`` or `run --no-videos` leaves them out).

The JSON holds every number the HTML shows; with the same scenario and seed it is the
same except for the timings.
"""

import html
import json
from dataclasses import dataclass
from pathlib import Path

from planner.execution.run_records import RunResult
from planner.reporting.action_film import write_video
from planner.reporting.report_json import report_json, stroke_text, strokes_evidence
from planner.reporting.report_pictures import render_pictures
from planner.scenario.loading import task_text
from robot.skills.push_yaw_profile import YAW_PROFILE_SAMPLES

__all__ = ["ReportFiles", "report_json", "write_report", "write_videos"]


@dataclass(frozen=True)
class ReportFiles:
    json_path: Path
    html_path: Path
    pictures: tuple[Path, ...]
    notes: tuple[str, ...]
    """Pictures that could not be made, and why."""


def _html(result: RunResult, data: dict, pictures: dict, notes: list[str]) -> str:
    # Long by design: the page's template, read top to bottom as the page reads; split
    # into helpers, the order of the page would be scattered over them.
    e = html.escape

    def image(name: str | None, caption: str) -> str:
        if not name:
            return ""
        return (f'<figure><img src="{e(name)}" alt="{e(caption)}">'
                f"<figcaption>{e(caption)}</figcaption></figure>")

    def video(step: int) -> str:
        name = data["videos"].get(str(step))
        if not name:
            return ""
        return (f'<figure><video src="{e(name)}" controls muted loop preload="metadata" '
                f'width="480"></video><figcaption>the robot doing action {step} (real '
                "time)</figcaption></figure>")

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
        f"<p style='font-size:1.2em;color:{colour}'><b>{e(result.outcome)}</b> (scored in "
        f"the true world: {e(result.score.text if result.score else 'not scored')})</p>",
        f"<p>The robot believed: <b>{e(result.status.value)}</b>: {e(result.reason)}. "
        f"Perception: <b>{e(data['options']['perception'])}</b> · executor "
        f"<b>{e(result.options.executor)}</b></p>",
        f"<p>Goal <code>{e(task_text(result.scenario))}</code> · seed {result.seed} · effect "
        f"model <b>{e(result.effects_model)}</b> ({e(result.effects_reason)}) · "
        f"executor: {e(result.executor_note)} · "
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
    parts += _second_looks_html(data["perceptions"], pictures.get("second_looks", {}))
    parts += _perception_notes_html(data["perceptions"])
    parts.append("<h2>Actions</h2>")
    for record, entry in zip(result.executions, data["executions"], strict=True):
        chosen = entry["executed"]
        parts.append(f"<h3>Action {record.step}: <code>{e(str(record.action))}</code>"
                     f"{e(stroke_text(record))}</h3>")
        if chosen is None:  # a lift
            secured = f" Securing hand: {e(entry['secured'])}." if entry["secured"] else ""
            parts.append(f"<p>Executed by {e(record.execution.executor_text)} "
                         f"({e(entry['executor_detail'])}).{secured} {e(record.verdict)}.</p>")
            parts.append(video(record.step))
            parts.append(image(pictures["scenes"].get(record.step),
                               f"after action {record.step}"))
            continue
        if entry["secured"]:
            parts.append(f"<p>Securing hand: {e(entry['secured'])}.</p>")
        if record.refined.strokes:
            parts.append(_strokes_html(record, entry))
        parts.append(
            f"<p>{entry['refinement']['valid']} of {entry['refinement']['candidates']} sampled "
            f"pushes valid (rejected: {e(json.dumps(entry['refinement']['rejections']))}); "
            f"refinement {entry['refinement']['time_s']:.2f} s, of which batched prediction "
            f"{entry['refinement']['prediction_time_s']:.2f} s. Executed: push "
            f"{e(chosen['moved'])} towards {chosen['yaw_deg']:.0f}°, hand stopping at "
            f"({chosen['end_m'][0]:.3f}, {chosen['end_m'][1]:.3f}, {chosen['end_m'][2]:.3f}) m, "
            f"{100 * chosen['travel_m']:.0f} cm, by {e(record.execution.executor_text)} "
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
                           "and the pushed object's predicted (red) and observed (blue) pose"
                           + ("; the planned strokes numbered (purple), with where each "
                              "leaves the object" if record.refined.strokes else "")))
        profile = pictures["yaw_profile"]
        if profile and profile["step"] == record.step:
            parts.append(image(profile["file"], "Δq_min against the hand yaw for each arm "
                               f"(thesis Fig. 5.8), planned again in {profile['time_s']} s "
                               "over finely sampled yaws; gaps: no plan"))
        parts.append(video(record.step))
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
                                          f": {e(b['reason'])}</li>" for b in entry["bans"])
                         + "</ul>")
        if entry["obstructions"]:
            parts.append("<ul>" + "".join(
                f"<li>learned <code>{e(o['fact'])}</code>: {e(o['evidence'])}, "
                "so the plan moves it out of the way first</li>" for o in entry["obstructions"])
                + "</ul>")
    timings = data["timings_s"]
    parts.append("<h2>Timings (s)</h2><ul>" + "".join(
        f"<li>{e(k)}: {e(json.dumps(v))}</li>" for k, v in timings.items()) + "</ul>")
    if notes:
        parts.append("<h2>Notes</h2><ul>" + "".join(f"<li>{e(n)}</li>" for n in notes)
                     + "</ul>")
    parts.append("<p>Full numbers: <a href='report.json'>report.json</a>.</p></body></html>")
    return "\n".join(parts)


def _second_looks_html(perceptions: list[dict], pictures: dict[int, str]) -> list[str]:
    """The looks that found support in doubt: what, from where the robot looked again, the
    support edges the second view changed, and both views' pictures."""
    e = html.escape
    items = []
    for k, p in enumerate(perceptions):
        look = p.get("second_look")
        if not look or not look["doubts"]:
            continue
        doubts = "; ".join(f"{d['object']} ({', '.join(d['reasons'])})" for d in look["doubts"])
        if look["looked_again"]:
            changes = ", ".join(f"{c['supporter']} → {c['supported']} P {c['p_before']:.2f} → "
                                f"{c['p_after']:.2f}" for c in look["changed_edges"]) or "none"
            what = (f"looked again ({e(look['view'])}, camera at {look['eye_m']}): doubtful space "
                    f"seen {look['doubtful_region_seen_first']:.0%} → "
                    f"{look['doubtful_region_seen_best']:.0%}; edges changed: {e(changes)}")
        else:
            what = "no reachable view sees more of it; one view kept"
        picture = (f"<br><img src='{e(pictures[k])}' alt='both views'>" if k in pictures
                   else "")
        items.append(f"<li>after {p['step']} actions, in doubt: {e(doubts)}. {what} "
                     f"({look['seconds']:.2f} s).{picture}</li>")
    return ["<h2>Second looks</h2><ul>", *items, "</ul>"] if items else []


def _perception_notes_html(perceptions: list[dict]) -> list[str]:
    """What each look noted: where the head turned, fits looked at again or kept, objects
    nothing perceived holds up."""
    items = [f"<li>after {p['step']} actions: {html.escape(note)}</li>"
             for p in perceptions for note in p["warnings"]]
    return ["<h2>Perception notes</h2><ul>", *items, "</ul>"] if items else []


def _strokes_html(record, entry: dict) -> str:
    """The strokes planned for the record's action, and why several."""
    e = html.escape
    items = "".join(
        f"<li>stroke {k + 1}: push {e(s['moved'])} {100 * s['travel_m']:.0f} cm towards "
        f"{s['yaw_deg']:.0f}°, hand stopping at ({s['end_m'][0]:.3f}, {s['end_m'][1]:.3f}) m"
        f"{' (executed now)' if k == 0 else ''}</li>"
        for k, s in enumerate(entry["planned_strokes"]))
    return (f"<p>{e(strokes_evidence(record))}. Planned:</p><ol>{items}</ol>"
            "<p>After each stroke the robot looks again and refines the action anew from "
            "what it sees.</p>")


def write_videos(result: RunResult, out_dir: Path) -> tuple[dict[str, str], list[Path],
                                                             list[str]]:
    """`action_K.mp4` for every executed action the world filmed: {step: file name}, the
    files, and notes on those that could not be made."""
    videos, written, notes = {}, [], []
    if result.film is None:
        return videos, written, notes
    for record in result.executions:
        take = result.film.take(record.step)
        if take is None:
            continue
        path = out_dir / f"action_{record.step}.mp4"
        try:
            written.append(write_video(result.film, take, path))
        except Exception as error:  # noqa: BLE001 (no GL, no encoder: the report goes on)
            notes.append(f"no video of action {record.step}: {type(error).__name__}: {error}")
            continue
        videos[str(record.step)] = path.name
    return videos, written, notes


def write_report(result: RunResult, out_dir: Path,
                 yaw_samples: int = YAW_PROFILE_SAMPLES, videos: bool = True) -> ReportFiles:
    """Writes `out_dir/report.json`, `out_dir/report.html`, the pictures and (`videos`) one
    video per action; the yaw profile over `yaw_samples` yaws (0: none)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    data = report_json(result)
    pictures, written, notes = render_pictures(result, out_dir, yaw_samples)
    films, filmed, film_notes = write_videos(result, out_dir) if videos else ({}, [], [])
    data["videos"] = films
    written, notes = [*written, *filmed], [*notes, *film_notes]
    data["pictures"] = {
        "scenes": {str(k): v for k, v in pictures["scenes"].items()},
        "pushes": {str(k): v for k, v in pictures["pushes"].items()},
        "failed": {f"{r}_{e}": v for (r, e), v in pictures["failed"].items()},
        "support": pictures["support"],
        "yaw_profile": pictures["yaw_profile"] and pictures["yaw_profile"]["file"],
        "second_looks": {str(k): v for k, v in pictures.get("second_looks", {}).items()},
    }
    data["yaw_profile"] = pictures["yaw_profile"]
    data["notes"] = notes
    json_path = out_dir / "report.json"
    json_path.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    html_path = out_dir / "report.html"
    html_path.write_text(_html(result, data, pictures, notes), encoding="utf-8")
    return ReportFiles(json_path, html_path, tuple(written), tuple(notes))
