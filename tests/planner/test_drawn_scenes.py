"""Scenes drawn from the perception's uncertainty for the robot's dry runs
(planner.refinement.drawn_scenes)."""

import numpy as np
import pytest

from perception.errors import InputError
from perception.pose import Pose
from perception.primitives import Box
from perception.rotations import quat_from_yaw
from perception.scene import Scene, SceneObject, Table
from perception.support import GaussianGeometry, GeometryNoise
from planner.execution.run_records import RunOptions
from planner.refinement.drawn_scenes import SampledDryRuns, drawn_scenes, scenes_close

TABLE = Table((1.2, 1.6, 0.04), 0.85, (0.75, 0.0))
NOISE = GeometryNoise(position_std_m=0.01, yaw_std_rad=0.05, size_std_m=0.005)


def box(name: str, x: float, y: float, mass: float = 0.3) -> SceneObject:
    return SceneObject(name, Box((0.1, 0.08, 0.06)),
                       Pose([x, y, TABLE.top_z_m + 0.03], quat_from_yaw(0.0)), mass)


SCENE = Scene(TABLE, (box("a", 0.6, 0.1), box("b", 0.6, -0.1, mass=0.5)))
DISTRIBUTIONS = {obj.name: GaussianGeometry.from_object(obj, NOISE) for obj in SCENE.objects}


def test_drawn_scenes_keep_names_masses_and_the_table():
    scenes = drawn_scenes(SCENE, DISTRIBUTIONS, np.random.default_rng(0), 5)
    assert len(scenes) == 5
    for scene in scenes:
        assert scene.table == SCENE.table
        assert scene.names == SCENE.names
        assert [o.mass_kg for o in scene.objects] == [o.mass_kg for o in SCENE.objects]


def test_drawn_scenes_spread_as_the_distributions_and_repeat_under_a_seed():
    first = drawn_scenes(SCENE, DISTRIBUTIONS, np.random.default_rng(3), 200)
    again = drawn_scenes(SCENE, DISTRIBUTIONS, np.random.default_rng(3), 200)
    xs = np.array([s.object("a").pose.position_m[0] for s in first])
    assert xs.tolist() == [s.object("a").pose.position_m[0] for s in again]
    assert abs(xs.mean() - 0.6) < 0.003 and 0.007 < xs.std() < 0.013


def test_objects_without_a_distribution_stay_as_perceived():
    scenes = drawn_scenes(SCENE, {"a": DISTRIBUTIONS["a"], "gone": DISTRIBUTIONS["b"]},
                          np.random.default_rng(0), 3)
    assert all(s.object("b") == SCENE.object("b") for s in scenes)
    assert any(s.object("a") != SCENE.object("a") for s in scenes)
    assert drawn_scenes(SCENE, {}, np.random.default_rng(0), 3) == []
    assert drawn_scenes(SCENE, DISTRIBUTIONS, np.random.default_rng(0), 0) == []


def test_scenes_close_within_the_tolerances_only():
    moved = SCENE.with_poses({"a": Pose([0.615, 0.1, TABLE.top_z_m + 0.03],
                                        quat_from_yaw(0.0))})
    turned = SCENE.with_poses({"a": Pose([0.6, 0.1, TABLE.top_z_m + 0.03],
                                         quat_from_yaw(0.3))})
    assert scenes_close(SCENE, SCENE, 0.0, 0.0)
    assert scenes_close(SCENE, moved, 0.02, 0.17) and not scenes_close(SCENE, moved, 0.01, 0.17)
    assert not scenes_close(SCENE, turned, 0.02, 0.17) and scenes_close(SCENE, turned, 0.02, 0.4)
    assert not scenes_close(Scene(TABLE, SCENE.objects[:1]), SCENE, 0.02, 0.17)


def test_a_push_is_robust_until_something_falls_in_a_judged_scene():
    assert SampledDryRuns(4, 3, ()).robust
    fell = SampledDryRuns(4, 3, ("cereal_box toppled or left the table",))
    assert not fell.robust
    assert fell.describe().startswith("in 1 of 3 scenes drawn")


def test_negative_drawn_scenes_are_bad_input():
    with pytest.raises(InputError, match="--drawn-scenes"):
        RunOptions(drawn_scenes=-1)


def test_only_drawn_scenes_that_rest_on_their_own_are_kept():
    from planner.refinement.drawn_scenes import resting_drawn_scenes

    pole = SceneObject("pole", Box((0.02, 0.02, 0.30)),
                       Pose([0.6, 0.0, TABLE.top_z_m + 0.15], quat_from_yaw(0.0)), 0.2)
    scene = Scene(TABLE, (pole,))
    exact = {"pole": GaussianGeometry.from_object(pole)}
    kept = resting_drawn_scenes(scene, exact, np.random.default_rng(0), 2, 0.02, 0.17)
    assert len(kept) == 2 and scenes_close(scene, kept[0], 0.002, 0.01)
    # tilted by ~0.3 rad a 30 cm pole on a 2 cm base falls over: such a draw says nothing
    wobbly = {"pole": GaussianGeometry.from_object(pole, GeometryNoise(tilt_std_rad=0.3))}
    assert len(resting_drawn_scenes(scene, wobbly, np.random.default_rng(0), 4, 0.02,
                                    0.17)) < 2


def test_refusals_are_printed_where_they_happened():
    from types import SimpleNamespace

    from planner.commands.run import _summary
    from planner.execution.run_records import RunStatus

    def executed(step):
        return SimpleNamespace(step=step, round=0, action=f"(push a{step})", verdict="done",
                               execution=SimpleNamespace(fall=None, executor_text="the robot",
                                                         executor="robot", time_s=0.25),
                               refined=SimpleNamespace(strokes=()), stroke=1,
                               strokes_planned=1)

    result = SimpleNamespace(executions=[executed(1), executed(2)],
                             refusals=((1, "no push stands"), (2, "still none")),
                             succeeded=False, status=RunStatus.REFINEMENT_FAILED,
                             reason="gave up", replans=2, time_s=1.0, effects_model="learned",
                             score=None, outcome="refinement failed", rounds=(),
                             perceptions=(SimpleNamespace(time_s=0.125),))
    lines = _summary(result)
    assert [line.split(":")[0] for line in lines[:4]] == [
        "action 1", "after 1 actions, refused", "action 2", "after 2 actions, refused"]
    assert lines[1].endswith("; replanning without it")
    # a refusal after which the action was done in strokes is no replan
    from planner.execution.run_records import STROKES_INSTEAD

    result.refusals = ((1, f"no arm can do it; {STROKES_INSTEAD}"),)
    lines = _summary(result)
    assert lines[1] == f"after 1 actions, refused: no arm can do it; {STROKES_INSTEAD}"
