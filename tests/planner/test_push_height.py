"""The hand's height for a push: on the table as the learned model's data, on another
object above the supporter, as the robot's fingers are."""

import numpy as np
import pytest

from perception.pose import Pose
from perception.primitives import Box
from perception.rotations import quat_from_yaw
from perception.scene import Scene, SceneObject, Table
from planner.pddl.symbolic import GroundAction
from planner.refinement.effect_models import PADDLE_HAND, SimulatedEffects
from planner.refinement.push_sampling import SAMPLING, hand_height_m, sample_candidates
from prediction.push import PushAction
from robot.skills.push import PUSH

TABLE = Table((1.2, 1.6, 0.04), 0.85, (0.75, 0.0))


def _stacked(z0: float, sizes, name="o") -> list[SceneObject]:
    """Boxes stacked centred at (0.6, 0), each on the one before, from height z0."""
    objects, z = [], z0
    for k, size in enumerate(sizes):
        objects.append(SceneObject(f"{name}{k}", Box(tuple(size)),
                                   Pose([0.6, 0.0, z + size[2] / 2], quat_from_yaw(0.0)), 0.2))
        z += size[2]
    return objects


@pytest.mark.parametrize("height_m", [0.02, 0.06, 0.2])
def test_on_the_table_the_hand_is_at_the_push_height(height_m):
    obj = _stacked(TABLE.top_z_m, [(0.06, 0.06, height_m)])[0]
    assert hand_height_m(obj, TABLE.top_z_m) == pytest.approx(obj.bottom_z_m
                                                              + SAMPLING.push_height_m)


@pytest.mark.parametrize("height_m", [0.03, 0.06, 0.2])
@pytest.mark.parametrize("supporter_m", [0.01, 0.04, 0.2])  # above the 5 mm tolerance
def test_on_another_object_the_paddle_clears_the_supporter_and_meets_the_object(
        height_m, supporter_m):
    supporter, obj = _stacked(TABLE.top_z_m, [(0.2, 0.2, supporter_m), (0.06, 0.06, height_m)])
    z = hand_height_m(obj, TABLE.top_z_m)
    lowest, highest = (z + dz for dz in PADDLE_HAND.z_range_m)
    assert lowest >= supporter.top_z_m + PUSH.fingertip_clearance_m - 1e-9
    assert lowest < obj.top_z_m  # the paddle still meets the object's side
    assert highest > obj.bottom_z_m


def test_sampled_pushes_of_a_stacked_object_use_the_raised_hand():
    objects = _stacked(TABLE.top_z_m, [(0.07, 0.19, 0.2), (0.10, 0.22, 0.04), (0.06, 0.06, 0.06)])
    scene = Scene(TABLE, tuple(objects))
    names = {o.name: o.name for o in objects}
    candidates = sample_candidates(GroundAction("push", ("o2", "o1", "left_hand")), scene, names,
                                   np.random.default_rng(0), 16)
    expected = hand_height_m(objects[2], TABLE.top_z_m)
    assert all(c.push.end_m[2] == pytest.approx(expected) for c in candidates)
    assert expected > objects[2].bottom_z_m + SAMPLING.push_height_m


def test_a_push_of_a_box_on_a_tray_moves_the_box_not_the_tray():
    """Physics: at the old height the paddle scraped the tray along; raised, the box slides
    over it and the tray stays (thesis §5.1.3, the small box pushed off the tray's centre)."""
    base, tray, small = _stacked(TABLE.top_z_m, [(0.07, 0.19, 0.2), (0.10, 0.22, 0.04),
                                                 (0.06, 0.06, 0.06)])
    scene = Scene(TABLE, (base, tray, small))
    start = small.pose.position_m
    # along the tray's long side, the hand's face ending 4 cm past the box's rear face
    end = [start[0], start[1] - 0.03 - 0.04, hand_height_m(small, TABLE.top_z_m)]
    after = SimulatedEffects().predict(scene, [PushAction([0.0, -1.0, 0.0], end)])[0]
    moved = {o.name: float(np.linalg.norm(after.object(o.name).pose.position_m[:2]
                                          - o.pose.position_m[:2])) for o in scene.objects}
    assert moved["o2"] > 0.02
    assert moved["o1"] < 0.01 and moved["o0"] < 0.005
