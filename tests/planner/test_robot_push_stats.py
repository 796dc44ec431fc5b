"""Summaries of `stacktamp eval robot-push` records (synthetic records: no simulation)."""

import numpy as np
import pytest

from perception.rotations import quat_from_yaw
from planner.evaluation.robot_push_eval import ROBOT_TABLE
from planner.evaluation.robot_push_stats import compare, facts, orientation_error_rad, summary

TOP = ROBOT_TABLE.top_polygon()
UPRIGHT = [1.0, 0.0, 0.0, 0.0]


def _pose(x: float, y: float, yaw: float = 0.0, z: float = 0.9) -> list[float]:
    return [x, y, z, *quat_from_yaw(yaw)]


def _record(robot: dict, paddle: dict, learned: dict | None = None) -> dict:
    before = {"a": _pose(0.6, 0.0), "b": _pose(0.6, 0.3)}
    return {"status": "executed", "skill_status": "succeeded", "pushed": "a",
            "table_top_z": 0.85,
            "objects": [{"name": "a", "size": [0.1, 0.1, 0.1]},
                        {"name": "b", "size": [0.1, 0.1, 0.1]}],
            "before": before,
            "after": {"robot": {**before, **robot}, "paddle": {**before, **paddle},
                      "learned": {**before, **(learned or paddle)}}}


def test_orientation_error_is_the_rotation_angle_whatever_the_quaternion_sign() -> None:
    a = np.array([quat_from_yaw(0.0), quat_from_yaw(0.3)])
    b = np.array([quat_from_yaw(0.5), -quat_from_yaw(0.3)])
    np.testing.assert_allclose(orientation_error_rad(a, b), [0.5, 0.0], atol=1e-7)


def test_identical_outcomes_have_no_error_and_agree_on_every_fact() -> None:
    moved = {"a": _pose(0.7, 0.0, 0.2)}
    result = compare([_record(moved, moved)], "paddle", "robot", TOP)
    assert result["pushed"]["position_m"] == {"median": 0.0, "mean": 0.0}
    assert result["pushed"]["orientation_rad"]["median"] == pytest.approx(0.0, abs=1e-7)
    assert result["pushed"]["motion_m"]["mean"] == pytest.approx(0.1)
    assert all(share == 1.0 for share in result["agreement"].values())


def test_errors_are_relative_to_the_references_mean_motion() -> None:
    # the robot moves a by 10 cm, then by 20 cm; the paddle 3 cm short each time
    records = [_record({"a": _pose(0.6 + t, 0.0)}, {"a": _pose(0.57 + t, 0.0)})
               for t in (0.1, 0.2)]
    result = compare(records, "paddle", "robot", TOP)
    assert result["pushed"]["position_m"]["median"] == pytest.approx(0.03)
    assert result["pushed"]["relative_position"] == pytest.approx(0.03 / 0.15)
    # over all objects: b never moved, so the mean error halves with the mean motion
    assert result["all"]["objects"] == 4
    assert result["all"]["relative_position"] == pytest.approx(0.03 / 0.15)
    assert result["all"]["position_m"]["median"] == pytest.approx(0.015)


def test_facts_see_a_topple_a_small_push_and_a_disturbed_neighbour() -> None:
    toppled = [0.6, 0.0, 0.9, *np.array([np.cos(0.4), np.sin(0.4), 0.0, 0.0])]  # 46° tilt
    record = _record({"a": toppled, "b": _pose(0.6, 0.35)}, {"a": _pose(0.61, 0.0)})
    assert facts(record, "robot", TOP) == {"pushed_moved": False, "something_fell": True,
                                           "other_disturbed": True}
    assert facts(record, "paddle", TOP) == {"pushed_moved": False, "something_fell": False,
                                            "other_disturbed": False}
    off_table = _record({"a": _pose(1.5, 0.0)}, {})
    assert facts(off_table, "robot", TOP)["something_fell"]
    result = compare([record], "paddle", "robot", TOP)
    assert result["agreement"] == {"pushed_moved": 1.0, "something_fell": 0.0,
                                   "other_disturbed": 0.0, "all_facts": 0.0}


def test_summary_counts_skips_and_judges_against_the_models_own_error() -> None:
    close = _record({"a": _pose(0.70, 0.0)}, {"a": _pose(0.695, 0.0)},
                    learned={"a": _pose(0.68, 0.0)})
    skipped = {"status": "unreachable"}
    result = summary([close, skipped, {"status": "sweeps"}], TOP)
    assert result["by_status"] == {"executed": 1, "unreachable": 1, "sweeps": 1}
    assert [(c["predicted"], c["reference"]) for c in result["comparisons"]] == [
        ("paddle", "robot"), ("learned", "robot"), ("learned", "paddle")]
    # paddle 0.5 cm from the robot, learned 1.5 cm from the paddle: within
    assert result["within_prediction_error"]["pushed_position_m"]
    far = _record({"a": _pose(0.80, 0.0)}, {"a": _pose(0.70, 0.0)},
                  learned={"a": _pose(0.69, 0.0)})
    assert not summary([far], TOP)["within_prediction_error"]["pushed_position_m"]
