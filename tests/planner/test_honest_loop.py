"""The robot decides only from what it senses: the true state is read after the run, by the
scorer, and nowhere in the deciding code (issue 17)."""

import inspect
from pathlib import Path

import pytest
import yaml

from planner.execution import executive
from planner.execution.executive import RunOptions, run_scenario
from planner.execution.sim_world import SimWorld
from planner.scenario.loading import load_scenario
from robot.world import World

ONE_PUSH = Path(__file__).parent / "scenarios" / "one-push.yaml"

# Who may read the simulated world's true state: the world itself (its camera copy, its
# recorder), the scorer after the run, and the oracle ablation when asked for.
ALLOWED = ("planner.execution.sim_world", "planner.execution.scorer", "planner.execution.oracle")
# The skills fill their outcomes' `object_poses` from the world they execute in; the
# robot body strips them before the executive sees an outcome.
OUTCOME_FIELDS = ("robot.skills.",)
# The world's own accessors compose one another (current_scene reads object_poses).
WORLD_ITSELF = ("robot.world",)


class PrivilegedRead(AssertionError):
    """Deciding code read the true world state."""


def _caller_module() -> str:
    frame = inspect.currentframe().f_back.f_back  # the caller of the guarded method
    return frame.f_globals.get("__name__", "")


def _camera_one_push(tmp_path: Path) -> Path:
    data = yaml.safe_load(ONE_PUSH.read_text())
    data["perception"] = {"mode": "camera", "noise": "kinect", "support_samples": 20}
    path = tmp_path / "one-push-camera.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def install_guards(monkeypatch) -> list[SimWorld]:
    """Makes every true-state accessor of the run's world raise when deciding code calls
    it; the worlds built from then on."""
    worlds: list[SimWorld] = []
    init = SimWorld.__init__

    def recording_init(self, *args, **kwargs):
        init(self, *args, **kwargs)
        worlds.append(self)

    monkeypatch.setattr(SimWorld, "__init__", recording_init)

    def guard(cls, name, allowed, real_world_only):
        real = getattr(cls, name)

        def checked(self, *args, **kwargs):
            caller = _caller_module()
            is_real = not real_world_only or any(self is w.world for w in worlds)
            if is_real and caller.startswith(("planner.", "robot.")) \
                    and not caller.startswith(allowed):
                raise PrivilegedRead(f"{caller} called {cls.__name__}.{name}")
            return real(self, *args, **kwargs)

        monkeypatch.setattr(cls, name, checked)

    guard(SimWorld, "scene", ALLOWED, False)
    guard(SimWorld, "visible_scene", ALLOWED, False)
    guard(World, "current_scene", ALLOWED, True)
    guard(World, "object_poses", ALLOWED + OUTCOME_FIELDS + WORLD_ITSELF, True)
    guard(World, "object_qpos", ALLOWED + WORLD_ITSELF, True)
    return worlds


def _decisions(result):
    return ([(str(r.action), r.verdict, r.execution.executor) for r in result.executions],
            list(result.refusals), result.status, result.reason)


@pytest.mark.slow
def test_the_run_makes_the_same_decisions_with_every_true_state_accessor_raising(
        tmp_path, monkeypatch):
    scenario = load_scenario(_camera_one_push(tmp_path))
    options = RunOptions(drawn_scenes=1)
    free = run_scenario(scenario, options)
    monkeypatch.setattr(SimWorld, "push_with_hand", lambda *a: pytest.fail("floating hand"))
    worlds = install_guards(monkeypatch)
    result = run_scenario(scenario, options)
    assert len(worlds) == 1
    assert _decisions(result) == _decisions(free)
    assert result.score is not None and result.executions
    assert all(r.execution.executor == "robot" for r in result.executions)
    assert result.perceptions[0].mode == "robot"


def test_the_guard_fails_when_the_executive_reads_the_truth(tmp_path, monkeypatch):
    """The boundary test can fail: an executive that peeks at the world is caught."""
    real = executive._Run.believed_done
    # a goal check that peeks at the world, compiled as code of planner.execution.executive
    source = ("def peeking(self, perception, looks=3):\n"
              "    self.body._world.visible_scene()\n"
              "    return real(self, perception, looks)\n")
    namespace: dict = {}
    exec(source, vars(executive) | {"real": real}, namespace)  # noqa: S102
    monkeypatch.setattr(executive._Run, "believed_done", namespace["peeking"])
    install_guards(monkeypatch)
    with pytest.raises(PrivilegedRead, match="planner.execution.executive"):
        run_scenario(load_scenario(_camera_one_push(tmp_path)), RunOptions(drawn_scenes=0))


def test_the_executive_holds_no_true_state_accessor():
    from planner.execution.robot_body import RobotBody

    public = {name for name in dir(RobotBody) if not name.startswith("_")}
    assert not public & {"scene", "visible_scene", "world", "data", "trace", "object_poses"}


def test_the_robot_acts_and_perceives_by_itself_unless_told_otherwise():
    from planner.cli import build_parser

    assert RunOptions().executor == "robot" and RunOptions().perception == "robot"
    args = build_parser().parse_args(["run", str(ONE_PUSH)])
    assert args.executor == "robot" and args.perception == "robot"
    bench = build_parser().parse_args(["bench", "run"])
    assert bench.executor == "robot" and bench.perception == "robot"
    with pytest.raises(Exception, match="--executor"):
        RunOptions(executor="auto")  # the old fallback to the floating hand is gone
