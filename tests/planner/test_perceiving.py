"""The robot's own perception: which fits it cannot believe."""

import dataclasses

import numpy as np

from perception.pose import Pose
from perception.primitives import Cylinder
from perception.scene import Scene, SceneObject
from planner.execution.perceiving import _implausible, _kept, _pass_into
from tests.planner.test_refinement import TABLE, box


def cylinder(name: str, x: float, y: float, z_bottom: float = TABLE.top_z_m) -> SceneObject:
    return SceneObject(name, Cylinder(0.03, 0.10), Pose([x, y, z_bottom + 0.05], [1, 0, 0, 0]),
                       0.1)


def test_a_small_fit_inside_a_large_one_is_the_suspect_and_either_order_agrees() -> None:
    large = box("orange", 0.6, 0.0, size=(0.16, 0.16, 0.12))
    small = cylinder("yellow", 0.62, 0.01)
    assert _pass_into(large, small) and _pass_into(small, large)
    for objects in ((large, small), (small, large)):
        assert _implausible(Scene(TABLE, objects), None) == ["yellow"]


def test_neighbours_and_stacks_do_not_pass_into_each_other() -> None:
    base = box("base", 0.6, 0.0, size=(0.16, 0.16, 0.12))
    beside = cylinder("beside", 0.6, 0.115)  # 1.5 cm gap
    on_top = cylinder("on_top", 0.6, 0.0, z_bottom=TABLE.top_z_m + 0.12)
    touching = dataclasses.replace(beside, pose=Pose([0.6, 0.105, beside.pose.position_m[2]],
                                                     [1, 0, 0, 0]))  # 5 mm into the box
    for other in (beside, on_top, touching):
        assert not _pass_into(base, other)
    assert _implausible(Scene(TABLE, (base, beside, on_top)), None) == []


def test_a_suspect_keeps_its_last_pose_when_the_seen_one_passes_into_a_neighbour() -> None:
    large = box("orange", 0.6, 0.0, size=(0.16, 0.16, 0.12))
    before = cylinder("yellow", 0.6, 0.2)
    seen = cylinder("yellow", 0.62, 0.01)  # its points were the orange box's
    kept = _kept(before, seen, Scene(TABLE, (large, seen)))
    np.testing.assert_allclose(kept.pose.position_m, before.pose.position_m)
    elsewhere = cylinder("yellow", 0.6, 0.3)  # pushed on, seen clear of everything
    kept = _kept(before, elsewhere, Scene(TABLE, (large, elsewhere)))
    np.testing.assert_allclose(kept.pose.position_m[:2], [0.6, 0.3])
