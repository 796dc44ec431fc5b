"""Summary of `stacktamp eval robot-push` records: prediction errors and agreement.

For each comparison (predicted against reference: paddle against robot, learned against
robot, learned against paddle) and over the pushed object and over all objects: median and
mean position error [m] and orientation error [rad, angle of R_refᵀ R_pred], and the mean
of each divided by the reference's mean motion from the start (the thesis compares its
errors with the mean motion, Table 4.2). Agreement: how often the two outcomes agree on
the facts refinement's validity checks read (`planner.refinement.candidate_judging`): the pushed
object moved at least `pushed_min_m`; some object toppled or left the table; another
object moved more than `max_other_motion_m` or turned more than `max_other_rotation_rad`.
"""

from collections.abc import Sequence

import numpy as np
import shapely

from perception.rotations import rotation_from_quat
from planner.refinement.refinement_context import RefinementConfig

__all__ = ["COMPARISONS", "FACTS", "compare", "facts", "orientation_error_rad", "summary"]

COMPARISONS: tuple[tuple[str, str], ...] = (("paddle", "robot"), ("learned", "robot"),
                                            ("learned", "paddle"))
"""(predicted, reference) pairs; learned against paddle is the model's own error."""
FACTS = ("pushed_moved", "something_fell", "other_disturbed")
_CONFIG = RefinementConfig()


def orientation_error_rad(quat_a: np.ndarray, quat_b: np.ndarray) -> np.ndarray:
    """Angle of the rotation between unit quaternions [w, x, y, z], shapes (N, 4) -> (N,)."""
    dot = np.abs(np.sum(np.asarray(quat_a) * np.asarray(quat_b), axis=-1))
    return 2.0 * np.arccos(np.clip(dot, 0.0, 1.0))


def _arrays(poses: dict[str, list[float]], names: Sequence[str]) -> np.ndarray:
    return np.array([poses[name] for name in names], dtype=float).reshape(-1, 7)


def _down(qpos: np.ndarray, size_m: Sequence[float], top_z_m: float,
          table_polygon: shapely.Polygon) -> bool:
    """Whether a box at `qpos` (7,) toppled, sank below the table top or left it (as
    refinement judges it)."""
    rotation = rotation_from_quat(qpos[3:])
    tilt = float(np.arccos(np.clip(abs(rotation[2, 2]), 0.0, 1.0)))
    bottom = qpos[2] - float(np.abs(rotation[2]) @ np.asarray(size_m)) / 2
    return (tilt > _CONFIG.max_tilt_rad or bottom < top_z_m - 0.02
            or not table_polygon.covers(shapely.Point(qpos[0], qpos[1])))


def facts(record: dict, outcome: str, table_polygon: shapely.Polygon) -> dict[str, bool]:
    """The validity-relevant facts of `record["after"][outcome]` (see the module doc)."""
    names = [o["name"] for o in record["objects"]]
    before, after = _arrays(record["before"], names), _arrays(record["after"][outcome], names)
    moved = np.linalg.norm(after[:, :2] - before[:, :2], axis=1)
    turned = orientation_error_rad(before[:, 3:], after[:, 3:])
    sizes = [o["size"] for o in record["objects"]]
    fell = any(_down(q, size, record["table_top_z"], table_polygon)
               for q, size in zip(after, sizes, strict=True))
    pushed = names.index(record["pushed"])
    others = [i for i in range(len(names)) if i != pushed]
    return {
        "pushed_moved": bool(moved[pushed] >= _CONFIG.pushed_min_m),
        "something_fell": bool(fell),
        "other_disturbed": bool(any(moved[i] > _CONFIG.max_other_motion_m
                                    or turned[i] > _CONFIG.max_other_rotation_rad
                                    for i in others)),
    }


def _stats(values: list[float]) -> dict[str, float | None]:
    if not values:
        return {"median": None, "mean": None}
    return {"median": float(np.median(values)), "mean": float(np.mean(values))}


def compare(records: Sequence[dict], predicted: str, reference: str,
            table_polygon: shapely.Polygon) -> dict:
    """Errors of `predicted` against `reference` over the executed `records`, the
    reference's motion, the errors relative to it, and the facts' agreement."""
    parts: dict[str, dict[str, list[float]]] = {
        which: {"position": [], "orientation": [], "motion": [], "turn": []}
        for which in ("pushed", "all")}
    agree = {fact: 0 for fact in (*FACTS, "all_facts")}
    for record in records:
        names = [o["name"] for o in record["objects"]]
        before = _arrays(record["before"], names)
        ref = _arrays(record["after"][reference], names)
        pred = _arrays(record["after"][predicted], names)
        position = np.linalg.norm(pred[:, :3] - ref[:, :3], axis=1)
        orientation = orientation_error_rad(pred[:, 3:], ref[:, 3:])
        motion = np.linalg.norm(ref[:, :3] - before[:, :3], axis=1)
        turn = orientation_error_rad(ref[:, 3:], before[:, 3:])
        pushed = names.index(record["pushed"])
        for which, index in (("pushed", [pushed]), ("all", list(range(len(names))))):
            parts[which]["position"] += position[index].tolist()
            parts[which]["orientation"] += orientation[index].tolist()
            parts[which]["motion"] += motion[index].tolist()
            parts[which]["turn"] += turn[index].tolist()
        a = facts(record, predicted, table_polygon)
        b = facts(record, reference, table_polygon)
        for fact in FACTS:
            agree[fact] += a[fact] == b[fact]
        agree["all_facts"] += a == b
    result: dict = {"predicted": predicted, "reference": reference, "pushes": len(records)}
    for which, lists in parts.items():
        motion, turn = _stats(lists["motion"]), _stats(lists["turn"])
        position, orientation = _stats(lists["position"]), _stats(lists["orientation"])
        result[which] = {
            "objects": len(lists["position"]),
            "position_m": position, "orientation_rad": orientation,
            "motion_m": motion, "turn_rad": turn,
            "relative_position": _ratio(position["mean"], motion["mean"]),
            "relative_orientation": _ratio(orientation["mean"], turn["mean"]),
        }
    result["agreement"] = {fact: (count / len(records) if records else None)
                           for fact, count in agree.items()}
    return result


def _ratio(error: float | None, motion: float | None) -> float | None:
    return None if error is None or not motion else error / motion


def summary(records: Sequence[dict], table_polygon: shapely.Polygon) -> dict:
    """Counts by status, the comparisons (`COMPARISONS`) over the executed pushes, paddle
    against robot over the pushes whose hand reached its endpoint, and whether the
    paddle's median errors against the robot are within the learned model's against the
    paddle."""
    executed = [r for r in records if r["status"] == "executed"]
    counts: dict[str, int] = {}
    for record in records:
        counts[record["status"]] = counts.get(record["status"], 0) + 1
    skill: dict[str, int] = {}
    for record in executed:
        skill[record["skill_status"]] = skill.get(record["skill_status"], 0) + 1
    comparisons = [compare(executed, p, r, table_polygon) for p, r in COMPARISONS
                   if all(p in rec["after"] and r in rec["after"] for rec in executed)]
    tracked = [r for r in executed if r["skill_status"] == "succeeded"]
    result = {"pushes": len(records), "by_status": counts, "skill": skill,
              "comparisons": comparisons,
              "paddle_vs_tracked_robot": compare(tracked, "paddle", "robot", table_polygon)
              if tracked and all("paddle" in r["after"] for r in tracked) else None}
    by_pair = {(c["predicted"], c["reference"]): c for c in comparisons}
    paddle, model = by_pair.get(("paddle", "robot")), by_pair.get(("learned", "paddle"))
    if executed and paddle and model:
        result["within_prediction_error"] = {
            f"{which}_{quantity}": paddle[which][quantity]["median"]
            <= model[which][quantity]["median"]
            for which in ("pushed", "all") for quantity in ("position_m", "orientation_rad")}
    return result
