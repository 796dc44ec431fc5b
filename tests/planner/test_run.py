"""`stacktamp run` end to end (planner.execution.executive, planner.reporting.report,
planner.commands.run)."""

import json
import re
from pathlib import Path

import pytest
import yaml

from planner import cli
from planner.execution.executive import RunOptions, RunStatus, run_scenario
from planner.reporting.report import write_report
from planner.scenario.loading import DEFAULT_SCENARIO, SCENARIOS_DIR, load_scenario

ONE_PUSH = Path(__file__).parent / "scenarios" / "one-push.yaml"


def _without_timings(data: dict) -> dict:
    """The report with wall times (which vary from run to run) left out."""
    if isinstance(data, dict):
        return {k: _without_timings(v) for k, v in data.items()
                if not (k.endswith("time_s") or k in ("timings_s", "decisions"))}
    if isinstance(data, list):
        return [_without_timings(v) for v in data]
    return data


def test_one_push_scene_reaches_its_goal_with_the_robot(tmp_path):
    result = run_scenario(load_scenario(ONE_PUSH), RunOptions())
    assert result.status is RunStatus.SUCCEEDED, result.reason
    (record,) = result.executions
    assert str(record.action) == "(push-to-side cup box right)"
    assert record.execution.executor == "robot"
    assert record.execution.dry_run is not None and record.execution.dry_run.valid
    assert record.goal_holds and record.effects.adds_hold

    files = write_report(result, tmp_path, yaw_samples=9)  # the default 37 take 4 x longer
    data = json.loads(files.json_path.read_text())
    assert data["status"] == "succeeded" and data["seed"] == 0
    assert data["executions"][0]["executor"] == "robot"
    assert data["executions"][0]["refinement"]["candidates"] == 16
    assert len(data["executions"][0]["refinement"]["sampled"]) == 16
    assert set(data["executions"][0]["predicted"]) == {"box", "cup"}
    assert data["perceptions"][0]["support"]["objects"][0] == "table"
    assert data["rounds"][0]["plan"] == ["(push-to-side cup box right)"]
    assert any("Push 1" in line for line in data["decisions"])
    html = files.html_path.read_text()
    assert "push_1.png" in html and "support.png" in html
    for name in ("push_1.png", "support.png"):
        assert (tmp_path / name).stat().st_size > 1000
    # thesis Fig. 5.8 for the robot's push: every yaw sample, the executed arm among them
    profile = data["yaw_profile"]
    assert data["pictures"]["yaw_profile"] == profile["file"] == "yaw_profile_1.png"
    assert (tmp_path / profile["file"]).stat().st_size > 5000 and profile["file"] in html
    assert len(profile["yaws_deg"]) == 9 and set(profile["min_limit_distance_rad"]) == {
        "left", "right"}
    peak = max(v for values in profile["min_limit_distance_rad"].values() for v in values
               if v is not None)
    assert profile["best"]["min_limit_distance_rad"] == pytest.approx(peak)
    assert profile["executed"]["arm"] == record.execution.arm
    # the robot's push filmed: a video of about as many frames as the push took
    assert data["videos"] == {"1": "action_1.mp4"} and "action_1.mp4" in html
    take = result.film.take(1)
    assert take is not None and take.frames > 12
    assert (tmp_path / "action_1.mp4").stat().st_size > 10_000


def test_a_failed_look_after_a_push_still_records_the_push(monkeypatch):
    from planner.execution import executive

    looks = []
    real = executive._Run.perceive

    def perceive_once_then_fail(self, step, looks_allowed=3):
        looks.append(step)
        if step == 0:
            return real(self, step)
        self.perceptions.append(self.perceptions[-1])
        raise executive._Stop(RunStatus.PERCEPTION_FAILED, "the camera did not see cup")

    monkeypatch.setattr(executive._Run, "perceive", perceive_once_then_fail)
    result = run_scenario(load_scenario(ONE_PUSH), RunOptions(executor="hand"))
    assert result.status is RunStatus.PERCEPTION_FAILED and looks == [0, 1]
    (record,) = result.executions
    assert str(record.action) == "(push-to-side cup box right)"
    assert record.verdict == "the camera did not see cup: the run stops"
    assert record.goal_holds  # the push did its job; only the look after it failed


def test_same_seed_same_report(tmp_path):
    scenario = load_scenario(ONE_PUSH)
    reports = []
    for run in ("a", "b"):
        result = run_scenario(scenario, RunOptions(executor="hand", seed=3))
        assert result.succeeded, result.reason
        assert "floating hand" in result.executions[0].execution.detail
        reports.append(json.loads(write_report(result, tmp_path / run).json_path.read_text()))
    assert _without_timings(reports[0]) == _without_timings(reports[1])


def _scenario_file(tmp_path: Path, source: Path, **changes) -> Path:
    data = yaml.safe_load(source.read_text())
    for key, value in changes.items():
        section, field = key.split("__")
        data[section][field] = value
    path = tmp_path / source.name
    path.write_text(yaml.safe_dump(data))
    return path


def test_cli_success_and_report(tmp_path, capsys):
    out = tmp_path / "report"
    assert cli.main(["run", str(ONE_PUSH), "--executor", "hand", "--samples", "12",
                     "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "succeeded" in printed
    assert (out / "report.json").is_file() and (out / "report.html").is_file()
    # where the time went: the parts are sequential pieces of the run
    line = next(text for text in printed.splitlines() if text.startswith("time: "))
    total, *parts = (float(x) for x in re.findall(r"([0-9.]+) s\b", line))
    assert len(parts) == 4 and 0 < sum(parts) <= total + 0.1


def test_cli_unreachable_goal_fails_with_a_reason(tmp_path, capsys):
    path = _scenario_file(tmp_path, ONE_PUSH, task__goal="(on-side cup cup right)")
    assert cli.main(["run", str(path), "--executor", "hand"]) == 1
    printed = capsys.readouterr().out
    assert "planning failed" in printed and "Traceback" not in printed


def test_cli_time_limit(tmp_path, capsys):
    assert cli.main(["run", str(ONE_PUSH), "--executor", "hand", "--time-limit", "0.01"]) == 1
    assert "time limit" in capsys.readouterr().out


@pytest.mark.parametrize("arguments", [
    ["run", "no/such/scenario.yaml"],
    ["run", str(ONE_PUSH), "--seed", "-1"],
    ["run", str(ONE_PUSH), "--effects", "learned", "--model", "no/such/weights.pt"],
])
def test_cli_bad_input_exits_2(arguments, capsys):
    assert cli.main(arguments) == 2
    assert "error" in capsys.readouterr().err


def test_cli_scenario_without_task_exits_2(tmp_path, capsys):
    text = ONE_PUSH.read_text(encoding="utf-8")
    no_task = tmp_path / "no-task.yaml"
    no_task.write_text(text[:text.index("task:")], encoding="utf-8")
    assert cli.main(["run", str(no_task)]) == 2
    assert "clear_table" in capsys.readouterr().err


@pytest.mark.parametrize("arguments", [["run", str(ONE_PUSH), "--samples", "0"],
                                       ["run", str(ONE_PUSH), "--executor", "legs"],
                                       ["run", str(ONE_PUSH), "--yaw-profile", "1"]])
def test_cli_bad_options_exit_2(arguments):
    with pytest.raises(SystemExit) as stopped:
        cli.main(arguments)
    assert stopped.value.code == 2


def test_default_scenario_is_the_default():
    parser = cli.build_parser()
    assert parser.parse_args(["run"]).scenario == DEFAULT_SCENARIO


@pytest.mark.long
@pytest.mark.slow
def test_default_scenario_end_to_end(tmp_path):
    """The thesis's §5.2.4 scene with the camera and the robot: the sponge is pushed off
    small_box's right side first, then large_box reaches it (~2 min on 2 cores)."""
    result = run_scenario(load_scenario(DEFAULT_SCENARIO), RunOptions(samples_per_action=128))
    assert result.status is RunStatus.SUCCEEDED, result.reason
    assert str(result.executions[0].action) == "(make-side-free sponge small_box right)"
    write_report(result, tmp_path)
    assert (tmp_path / "report.html").is_file()


@pytest.mark.slow
@pytest.mark.parametrize("path, falls", [
    (SCENARIOS_DIR / "coffee-filters-top-down.yaml", True),
    pytest.param(SCENARIOS_DIR / "experiments" / "coffee-filters-hidden-mass.yaml", False,
                 marks=pytest.mark.xfail(strict=False, reason=(
                     "with the honest loop the container fell into the securing hand "
                     "(0.53 N) though its hidden mass should hold it: not yet diagnosed"))),
], ids=["top-down", "hidden-mass"])
def test_coffee_filters_are_lifted_with_the_second_hand_securing(path, falls):
    result = run_scenario(load_scenario(path))
    assert result.succeeded, result.reason
    (record,) = result.executions
    assert record.action.name == "lift-secured" and record.action.args[:2] == (
        "coffee_filters", "container")
    assert ("fell into" in record.execution.fall) is falls
    assert "coffee_filters" in result.final_scene.names


@pytest.mark.slow
def test_visibly_supported_container_lets_one_hand_lift_the_filters():
    """The base box turned by 45° carries the container past its centre: the camera sees
    it, so the planner lifts with one hand (ARMAR-III needs its torso to reach)."""
    result = run_scenario(load_scenario(SCENARIOS_DIR / "coffee-filters-no-support.yaml"))
    assert result.succeeded, result.reason
    (record,) = result.executions
    assert record.action.name == "lift" and record.action.args[0] == "coffee_filters"
    assert "torso" in record.execution.detail


@pytest.mark.slow
def test_a_knife_edge_push_is_not_chosen_and_the_stack_stays_standing():
    """cereal-push-supported, seed 2: pushes valid in the perceived scene that topple the
    stack in scenes drawn from the perception's uncertainty are rejected (once a single
    such push toppled the stack in the world), the best push is always tried there, and
    the pushes done keep everything standing (~30 s)."""
    scenario = load_scenario(SCENARIOS_DIR / "cereal-push-supported.yaml")
    result = run_scenario(scenario, RunOptions(seed=2))
    assert result.succeeded, result.reason
    attempts = [record.refined.attempt for record in result.executions]
    assert any(e.in_drawn_scene for attempt in attempts for e in attempt.evaluations)
    assert all(attempt.evaluations[attempt.ranked[0]].tried_in_drawn_scenes
               for attempt in attempts)
    table_top_m = scenario.scene.table.top_z_m
    for obj in result.final_scene.objects:  # upright, on the table or the stack
        assert obj.pose.rotation[2, 2] > 0.95 and obj.bottom_z_m > table_top_m - 0.01


@pytest.mark.long
@pytest.mark.slow
def test_the_arm_a_load_leaves_free_is_refused_and_the_load_handed_over(tmp_path):
    """The clear-table pile with the goal (lifted board): the left hand lifts the cup off
    the board; the right arm cannot reach the board, so that lift is refused and the
    replan hands the cup over first (~45 s)."""
    data = yaml.safe_load((SCENARIOS_DIR / "clear-table.yaml").read_text())
    data["task"] = {"domain": "robot-actions", "goal": "(lifted board)"}
    path = tmp_path / "pile-board.yaml"
    path.write_text(yaml.safe_dump(data))
    result = run_scenario(load_scenario(path))
    assert result.status is RunStatus.SUCCEEDED, result.reason
    actions = [record.action for record in result.executions]
    assert [a.name for a in actions] == ["lift", "hand-over", "lift"]
    assert actions[0].args[0] == "cup" and actions[1].args[0] == "cup"
    assert actions[2].args[0] == "board"
    ((_, reason),) = result.refusals
    assert "cannot (lift board" in reason


@pytest.mark.slow
def test_clearing_the_table_puts_every_object_down_in_a_place_region():
    """Both boxes lifted, the top one first, and put down at rest in the default place
    regions; none is removed from the world (~20 s)."""
    from planner.scenario.place_regions import in_place_region

    scenario = load_scenario(Path(__file__).parent / "scenarios" / "clear-two.yaml")
    result = run_scenario(scenario)
    assert result.succeeded, (result.reason, result.score)
    lifted = [record.action.args[0] for record in result.executions]
    assert lifted == ["top", "base"]
    final = {obj.name: obj for obj in result.final_scene.objects}
    assert set(final) == {"top", "base"}
    regions = scenario.task.place_regions
    for obj in final.values():
        assert in_place_region(obj, regions)
        assert obj.bottom_z_m == pytest.approx(scenario.scene.table.top_z_m, abs=0.005)
    assert "put down" in result.reason
