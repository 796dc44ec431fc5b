"""Long pushes rolled out in short segments with the push model (prediction.push.rollout)."""

import numpy as np
import pytest

from perception.pose import Pose
from perception.primitives import Box
from perception.rotations import quat_from_yaw
from perception.scene import Scene, SceneObject, Table
from planner.refinement.effect_models import LearnedEffects, SimulatedEffects
from prediction.push import PushAction
from prediction.push.predictor import PushPredictor
from prediction.push.rollout import rollout_poses, segment_counts

TABLE = Table((1.6, 1.6, 0.04), 0.85, (0.75, 0.0))


def _box(name: str, x: float, y: float, size=(0.1, 0.1, 0.08), yaw: float = 0.0):
    return SceneObject(name, Box(size), Pose([x, y, 0.85 + size[2] / 2], quat_from_yaw(yaw)),
                       mass_kg=0.3)


SCENE = Scene(TABLE, (_box("a", 0.6, 0.0), _box("b", 0.6, 0.35, yaw=0.4)))


@pytest.fixture(scope="module")
def shipped() -> PushPredictor:
    return PushPredictor.load()


def test_segment_counts_cover_the_contact_travel_in_short_pieces() -> None:
    contact = np.array([0.0, 0.01, 0.05, 0.051, 0.30])
    counts = segment_counts(contact, 0.05)
    assert counts.tolist() == [1, 1, 1, 2, 6]
    assert (contact / counts <= 0.05 + 1e-12).all()


def test_a_short_push_is_one_ordinary_prediction(shipped: PushPredictor) -> None:
    directions = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    ends = np.array([[0.57, 0.0, 0.89], [0.6, -0.03, 0.89]])
    rolled = rollout_poses(shipped, SCENE, directions, ends, np.array([0.02, 0.04]))
    once = shipped.predict_poses(SCENE, directions, ends)
    for a, b in zip(rolled, once, strict=True):
        np.testing.assert_allclose(a, b, atol=1e-6)


def test_segments_restart_from_their_own_poses(shipped: PushPredictor) -> None:
    """Two pushes of different length batched together give what each gives alone."""
    directions = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    ends = np.array([[0.70, 0.0, 0.89], [0.85, 0.0, 0.89]])
    contact = np.array([0.15, 0.30])
    both = rollout_poses(shipped, SCENE, directions, ends, contact)
    for i in range(2):
        alone = rollout_poses(shipped, SCENE, directions[i:i + 1], ends[i:i + 1], contact[i:i + 1])
        np.testing.assert_allclose(both[0][i], alone[0][0], atol=1e-5)


def test_rolled_out_long_push_tracks_simulation_better_than_one_shot(shipped) -> None:
    """A 25 cm push of box a along +x: the one-shot prediction extrapolates beyond the
    training pushes (e inside the object), the rollout stays near MuJoCo's outcome."""
    push = PushAction([1.0, 0.0, 0.0], [0.80, 0.0, 0.89])
    simulated = SimulatedEffects().predict(SCENE, [push])[0].object("a").pose.position_m
    rolled = LearnedEffects(shipped).predict(SCENE, [push])[0].object("a").pose.position_m
    once = shipped.predict(SCENE, [(push.direction, push.end_m)])[0].object("a").pose.position_m
    assert simulated[0] - 0.6 > 0.2  # it really went far
    assert np.linalg.norm(rolled[:2] - simulated[:2]) < 0.04
    assert np.linalg.norm(rolled[:2] - simulated[:2]) < np.linalg.norm(once[:2] - simulated[:2])
    b = LearnedEffects(shipped).predict(SCENE, [push])[0].object("b").pose.position_m
    np.testing.assert_allclose(b[:2], SCENE.object("b").pose.position_m[:2], atol=0.01)


def test_the_segment_follows_the_training_data_of_the_model(shipped: PushPredictor) -> None:
    from prediction.push.rollout import LONG_SEGMENT_M, SEGMENT_M, segment_for

    assert shipped.training_profile == "boxes"
    assert segment_for(shipped) == SEGMENT_M == LearnedEffects(shipped).segment_m
    long_pushes = PushPredictor(shipped.model, {**shipped.metadata,
                                                "dataset": {"profile": "mixed"}}, fold=False)
    assert segment_for(long_pushes) == LONG_SEGMENT_M == LearnedEffects(long_pushes).segment_m


def test_the_mixed_profile_weights_read_shapes_and_push_in_long_segments() -> None:
    from perception.primitives import Cylinder
    from prediction.push.rollout import LONG_SEGMENT_M, segment_for
    from prediction.shipped import WEIGHTS_DIR

    mixed = PushPredictor.load(WEIGHTS_DIR / "push_gnn_mixed.pt")
    assert mixed.training_profile == "mixed" and segment_for(mixed) == LONG_SEGMENT_M
    box = _box("a", 0.6, 0.0, size=(0.08, 0.08, 0.1))
    cylinder = SceneObject("a", Cylinder(0.04, 0.1), box.pose, mass_kg=0.3)
    push = [(np.array([1.0, 0.0, 0.0]), np.array([0.7, 0.0, 0.9]))]
    moved = [mixed.predict(Scene(TABLE, (o,)), push)[0].object("a").pose.position_m
             for o in (box, cylinder)]
    assert moved[0][0] > 0.63 and moved[1][0] > 0.63  # both pushed along +x
    assert not np.allclose(moved[0], moved[1], atol=1e-4)  # the shape kind is read
