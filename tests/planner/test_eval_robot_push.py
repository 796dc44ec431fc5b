"""`stacktamp eval robot-push`: records, resumption, bad input."""

import json

import pytest

from planner.cli import main
from planner.commands import eval_robot_push

RECORD_FIELDS = {"index", "seed", "robot", "status", "reason", "objects", "pushed", "push",
                 "before", "table_top_z", "feasible_plans", "time_s"}
EXECUTED_FIELDS = {"arm", "yaw_rad", "lead_m", "min_limit_distance_rad", "skill_status",
                   "end_error_m", "after"}


@pytest.mark.parametrize("arguments", [
    ["--pushes", "0"], ["--pushes", "two"], ["--pushes", "2", "--robot", "armar9"],
    ["--pushes", "2", "--seed", "-1"],
])
def test_bad_arguments_exit_2(arguments, capsys) -> None:
    with pytest.raises(SystemExit) as stop:
        main(["eval", "robot-push", *arguments])
    assert stop.value.code == 2
    assert "robot-push: error: argument" in capsys.readouterr().err


def test_an_out_file_of_another_seed_or_a_folder_is_refused(tmp_path, capsys) -> None:
    out = tmp_path / "pushes.jsonl"
    out.write_text(json.dumps({"index": 0, "seed": 1, "robot": "armar6",
                               "status": "unreachable"}) + "\n")
    assert main(["eval", "robot-push", "--pushes", "2", "--seed", "0", "--out", str(out)]) == 2
    assert "seed 1 with armar6, not of --seed 0" in capsys.readouterr().err
    out.write_text("not json\n")
    assert main(["eval", "robot-push", "--pushes", "2", "--out", str(out)]) == 2
    assert f"{out}:1: not a push record" in capsys.readouterr().err
    with pytest.raises(SystemExit) as stop:
        main(["eval", "robot-push", "--pushes", "2", "--out", str(tmp_path)])
    assert stop.value.code == 2


@pytest.mark.slow
def test_two_pushes_are_recorded_and_resuming_does_not_redo_them(tmp_path, monkeypatch,
                                                                 capsys) -> None:
    out = tmp_path / "pushes.jsonl"
    assert main(["eval", "robot-push", "--pushes", "2", "--seed", "0", "--out", str(out),
                 "--quiet", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    records = [json.loads(line) for line in out.read_text().splitlines()]
    assert [r["index"] for r in records] == [0, 1]
    for record in records:
        assert record.keys() >= RECORD_FIELDS
        assert record["seed"] == 0 and record["robot"] == "armar6"
        assert record["pushed"] in {o["name"] for o in record["objects"]}
        if record["status"] == "executed":
            assert record.keys() >= EXECUTED_FIELDS
            assert set(record["after"]) == {"robot", "paddle", "learned"}
            assert set(record["after"]["robot"]) == set(record["before"])
        else:
            assert record["status"] in ("unreachable", "self-contact", "sweeps")
    assert summary["pushes"] == 2
    assert sum(summary["by_status"].values()) == 2

    done = []

    def counted(seed, index, robot, predictors):
        done.append(index)
        return {"index": index, "seed": seed, "robot": robot, "status": "unreachable"}

    monkeypatch.setattr("planner.evaluation.robot_push_eval.evaluate_push", counted)
    monkeypatch.setattr(eval_robot_push, "_predictors", lambda _path: {})
    assert main(["eval", "robot-push", "--pushes", "2", "--out", str(out), "--quiet"]) == 0
    assert done == []
    assert "resuming: 2 of 2 pushes already" in capsys.readouterr().out
    assert main(["eval", "robot-push", "--pushes", "3", "--out", str(out), "--quiet"]) == 0
    assert done == [2]
    lines = out.read_text().splitlines()
    assert [json.loads(line) for line in lines[:2]] == records  # the old lines untouched
