"""`report.json` of a `stacktamp run`: every number the HTML report shows, and the
plain-language account of each decision."""

import math

import numpy as np

from perception.scene import Scene
from planner.execution.run_records import ExecutionRecord, RunResult
from planner.execution.stroke_following import horizontal_offsets_m
from planner.refinement.plan_refinement import ActionAttempt, PlanRefinement
from planner.reporting.refined_attempts import candidates_judged, refinement_times_s
from planner.scenario.loading import task_text

__all__ = ["REPORT_VERSION", "decisions", "report_json", "stroke_text", "strokes_evidence",
           "time_summary", "timings"]

REPORT_VERSION = 1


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
    return {name: _r(d) for name, d in horizontal_offsets_m(predicted, observed).items()}


def stroke_text(record: ExecutionRecord) -> str:
    """" (stroke k of n)" for a push of an action planned in several strokes, else ""."""
    if record.strokes_planned < 2:
        return ""
    return f" (stroke {record.stroke} of {record.strokes_planned})"


def strokes_evidence(record: ExecutionRecord) -> str:
    """Why the record's action was planned in several strokes ("" when it was not)."""
    refined = record.refined
    if not refined.strokes:
        return ""
    attempt = refined.attempt
    rejected = ", ".join(f"{n} {why}" for why, n in attempt.rejection_counts().items())
    return (f"no single straight push was valid (0 of {len(attempt.evaluations)}; rejected: "
            f"{rejected}), so {len(refined.strokes)} strokes were planned, "
            f"{len(attempt.sequences)} sequences valid")


def _attempt_json(attempt: ActionAttempt, with_candidates: bool) -> dict:
    entry = {
        "action": str(attempt.action), "index": attempt.index, "moved": attempt.moved,
        "candidates": len(attempt.evaluations), "valid": attempt.valid_count,
        "rejections": attempt.rejection_counts(), "blamed": attempt.blamed_counts(),
        "prediction_time_s": _r(attempt.predict_time_s, 3), "time_s": _r(attempt.time_s, 3),
    }
    if attempt.stroke_search is not None:  # no single push was valid: several strokes
        entry["stroke_search"] = attempt.stroke_search.to_json() | {
            "valid_sequences": len(attempt.sequences)}
    if with_candidates:
        entry["sampled"] = [e.to_json() for e in attempt.evaluations]
        if attempt.sequences:
            entry["stroke_sequences"] = [s.to_json() for s in attempt.sequences]
    return entry


def _refined_json(refined) -> dict:
    if refined.lift is not None:
        return refined.lift.to_json()
    entry = _attempt_json(refined.attempt, False) | {"chosen": refined.chosen.to_json(),
                                                      "rank": refined.rank}
    if refined.strokes:
        entry["strokes"] = [e.to_json() for e in refined.strokes]
    return entry


def _strokes_json(record: ExecutionRecord) -> dict:
    """Which stroke of its action the record is, the strokes planned, and why several."""
    entry = {"stroke": record.stroke, "strokes_planned": record.strokes_planned}
    refined = record.refined
    if refined.strokes:
        attempt = refined.attempt
        entry["planned_strokes"] = [e.to_json() for e in refined.strokes]
        entry["why_strokes"] = {
            "single_push_candidates": len(attempt.evaluations),
            "single_push_valid": attempt.valid_count,
            "single_push_rejections": attempt.rejection_counts(),
            "search": attempt.stroke_search.to_json() | {
                "valid_sequences": len(attempt.sequences)},
        }
    return entry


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
        "arm": record.execution.arm, "hand_yaw_deg": None if record.execution.yaw_rad is None
        else _r(math.degrees(record.execution.yaw_rad), 1),
        "believed_done": record.believed_done,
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
        "effects_hold": record.effects.achieved, "effects": record.effects.describe(),
        "goal_holds": record.goal_holds, "verdict": record.verdict,
    } | _strokes_json(record)


def _rounds_json(result: RunResult) -> list[dict]:
    rounds = []
    for planning_round in result.rounds:
        task = planning_round.task
        entry = {
            "kind": planning_round.kind, "step": planning_round.step,
            "status": task.status.value, "reason": task.reason,
            "plan": [str(a) for a in task.plan], "time_s": _r(task.time_s, 3),
            "bans": [ban.to_json() for ban in task.bans],
            "obstructions": [o.to_json() for o in task.obstructions],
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


def timings(result: RunResult) -> dict:
    """Where the run's time went [s]: in all, and each look, planning call, action refined
    (attempts kept from an earlier round counted once) and action executed."""
    planning = [e.plan_result.planning_time_s for r in result.rounds for e in r.task.episodes]
    refinement = refinement_times_s(r.task for r in result.rounds)
    return {
        "total": _r(result.time_s, 3),
        "perception": [_r(p.time_s, 3) for p in result.perceptions],
        "planning": [_r(t, 3) for t in planning],
        "refinement_per_action": [_r(t, 3) for t in refinement],
        "execution": [_r(e.execution.time_s, 3) for e in result.executions],
    }


def time_summary(result: RunResult) -> str:
    """One line of `timings`, e.g. "time: 39.8 s; perception 5.6 s (4 looks), ..."."""
    times = timings(result)

    def part(name: str, key: str, unit: str) -> str:
        values = times[key]
        return (f"{name} {sum(values):.1f} s ({len(values)} {unit}"
                f"{'' if len(values) == 1 else 's'})")

    return (f"time: {times['total']:.1f} s; " + ", ".join([
        part("perception", "perception", "look"), part("planning", "planning", "call"),
        part("refinement", "refinement_per_action", "action"),
        part("execution", "execution", "action")]))


def decisions(result: RunResult) -> list[str]:
    """The run told in plain language, one sentence per decision."""
    # Long by design: one sentence per kind of decision, in the order the run took them;
    # a list of cases, not an algorithm.
    lines = []
    scenario = result.scenario
    checked = (f", its best candidates checked in MuJoCo {result.options.check_top_k} at a "
               "time" if result.effects_model == "learned" and result.options.check_top_k
               else "")
    lines.append(f"Task: {task_text(scenario)} in scenario {scenario.name!r} (seed {result.seed}); "
                 f"effects predicted by the {result.effects_model} model{checked} "
                 f"({result.effects_reason}); pushes executed by {result.executor_note}.")
    judged = candidates_judged([r.task for r in result.rounds], result.effects_model)
    if judged["attempts"] and result.effects_model == "learned":
        lines.append(f"The learned model judged {judged['predicted']} candidate pushes and "
                     f"strokes; MuJoCo simulated {judged['checked_in_mujoco']} of them to check "
                     f"them, and judged every candidate in {judged['attempts_judged_by_mujoco']}"
                     f" of {judged['attempts']} actions refined.")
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
    # rounds by position, never `.index`: rounds hold arrays (no truth value) and may repeat
    for round_index, planning_round in enumerate(result.rounds):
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
            earlier = {id(b) for r in result.rounds[:round_index]
                       for b in r.task.bans}
            lines += [f"Forbidden: {b.describe()}." for b in task.bans if id(b) not in earlier]
            lines += [f"Learned: {o.describe()}; so the plan moves {o.obstacle} out of the "
                      "way first (clear-path)." for o in task.obstructions]
        elif planning_round.kind == "strokes after refusal":
            lines.append(f"After {planning_round.step} actions, the robot refused every "
                         "straight push of the next action it tried, so that action (in "
                         "strokes only) and the rest of the plan were refined again: "
                         f"{task.reason}.")
            if task.refinement is not None:
                lines += [f"Refinement: {e}." for e in task.refinement.events]
        elif planning_round.kind == "next stroke":
            lines.append(f"After push {planning_round.step}, a stroke that was not its "
                         "action's last, the action and the rest of the plan were refined "
                         f"again from the perceived scene: {task.reason}.")
            if task.refinement is not None:
                lines += [f"Refinement: {e}." for e in task.refinement.events]
        else:
            lines.append(f"After push {planning_round.step}, the rest of the plan was refined "
                         f"again from the perceived scene: {task.reason}.")
            if task.refinement is not None:
                lines += [f"Refinement: {e}." for e in task.refinement.events]
        for record in result.executions:
            if record.round == round_index and \
                    record.execution.candidate is None:
                lines.append(f"Action {record.step}: {record.action} by the robot "
                             f"({record.execution.detail}). "
                             + (f"Securing hand: {record.execution.fall}. "
                                if record.execution.fall else "")
                             + f"{record.verdict[0].upper()}{record.verdict[1:]}.")
            elif record.round == round_index:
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
                    f"Push {record.step}: {record.action}{stroke_text(record)} by "
                    f"{record.execution.executor_text} "
                    f"({record.execution.detail}); {moved} predicted at ({predicted[0]:.2f}, "
                    f"{predicted[1]:.2f}){dry_text}, truly ended at ({observed[0]:.2f}, "
                    f"{observed[1]:.2f}) ({100 * error:.1f} cm from the prediction). "
                    f"{record.verdict[0].upper()}{record.verdict[1:]}.")
    lines.append(f"The robot believed: {result.status.value}: {result.reason}.")
    if result.score is not None:
        lines.append(f"Scored after the run: {result.outcome} ({result.score.text}).")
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
        "outcome": result.outcome, "believed_done": result.believed_done,
        "score": None if result.score is None else {
            "goal_holds": result.score.goal_holds, "text": result.score.text},
        "identity_notes": list(result.identity_notes),
        "failed_at": result.failed_at,
        "options": {"effects": result.effects_model,
                    "effects_reason": result.effects_reason,
                    "check_top_k": result.options.check_top_k if result.effects_model ==
                    "learned" else 0,
                    "samples_per_action": result.samples_per_action,
                    "executor": result.options.executor,
                    "perception": ("oracle (ground_truth)" if scenario.perception.mode ==
                                   "ground_truth" else result.options.perception),
                    "drawn_scenes": result.options.drawn_scenes,
                    "time_limit_s": result.options.time_limit_s},
        "executor": result.executor_note,
        "replans": result.replans,
        "refusals": [{"after_actions": step, "reason": why} for step, why in result.refusals],
        "refinement_replans": sum(r.task.replans for r in result.rounds if r.kind == "plan"),
        "timings_s": timings(result),
        "candidates_judged": candidates_judged([r.task for r in result.rounds],
                                               result.effects_model),
        "initial_scene": _scene_json(result.initial_scene),
        "final_scene": _scene_json(result.final_scene),
        "perceptions": [{
            "step": p.step, "mode": p.mode, "time_s": _r(p.time_s, 3),
            "objects": _scene_json(p.scene), "skipped": list(p.skipped),
            "warnings": list(p.warnings), "identity": list(p.identity),
            "estimated_physics": {o.name: {"mass_kg": _r(o.mass_kg, 3),
                                           "friction": _r(o.friction, 2)}
                                  for o in p.scene.objects},
            "support": p.support.to_json(),
            "second_look": None if p.second_look is None else dict(p.second_look),
        } for p in result.perceptions],
        "rounds": _rounds_json(result),
        "executions": [_execution_json(e) for e in result.executions],
        "decisions": decisions(result),
    }


# --- pictures -------------------------------------------------------------------------------
