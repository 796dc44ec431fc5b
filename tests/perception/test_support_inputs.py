"""Degenerate and invalid input to the support extraction."""

import numpy as np
import pytest

from perception.errors import InputError
from perception.pose import Pose
from perception.primitives import Box, Sphere
from perception.scene import TABLE, Scene, SceneObject
from perception.support import (
    GeometryNoise,
    PosedPrimitive,
    SceneSamples,
    bimanual_need,
    deterministic_support,
    extract_support,
    safe_order,
)
from perception.support.strategy import ExtractionStrategy
from tests.perception.test_support_scenes import STANDARD_TABLE, placed, scene


def test_single_object_stands_on_the_table() -> None:
    graph = extract_support(scene(placed("only", Box((0.1, 0.1, 0.1)), 0.6, 0.0)))
    assert graph.to_json() == {
        "objects": [TABLE, "only"],
        "support": [{"supporter": TABLE, "supported": "only", "p": 1.0, "kind": "act"}],
        "order": ["only"],
    }


def test_empty_scene() -> None:
    support = deterministic_support(Scene(STANDARD_TABLE, ()))
    assert support.nodes == (TABLE,) and support.graph().edges == ()
    assert safe_order(support) == []


def test_objects_touching_only_the_table() -> None:
    objects = [placed(f"o{i}", Sphere(0.03), 0.4 + 0.1 * i, 0.0) for i in range(4)]
    support = deterministic_support(scene(*objects))
    assert {(e.supporter, e.supported) for e in support.graph().edges} == {
        (TABLE, f"o{i}") for i in range(4)
    }
    assert safe_order(support) == ["o0", "o1", "o2", "o3"]
    assert not bimanual_need(support, "o1").needed


def test_floating_object_has_no_support() -> None:
    floating = placed("kite", Box((0.1, 0.1, 0.1)), 0.6, 0.0, bottom_z=1.2)
    assert extract_support(scene(floating)).edges == ()


def test_nan_in_a_pose_is_an_input_error() -> None:
    good = placed("good", Box((0.1, 0.1, 0.1)), 0.6, 0.0)
    bad = SceneObject(
        "bad", Box((0.1, 0.1, 0.1)), Pose(np.array([0.5, np.nan, 0.9]), [1, 0, 0, 0]), 0.2
    )
    with pytest.raises(InputError, match="bad.*position_m"):
        extract_support(scene(good, bad))
    nan_quat = bad.with_pose(Pose(np.array([0.5, 0.0, 0.9]), [np.nan, 0, 0, 0]))
    with pytest.raises(InputError, match="quat_wxyz"):
        extract_support(scene(good, nan_quat))


def test_other_invalid_input() -> None:
    box = placed("box", Box((0.1, 0.1, 0.1)), 0.6, 0.0)
    with pytest.raises(InputError, match="unique"):
        extract_support(scene(box, box))
    with pytest.raises(InputError, match="reserved"):
        extract_support(scene(SceneObject(TABLE, box.primitive, box.pose, 0.2)))
    flat = SceneObject("flat", Box((0.1, 0.0, 0.1)), box.pose, 0.2)
    with pytest.raises(InputError, match="size must be positive"):
        extract_support(scene(flat))
    with pytest.raises(InputError, match="valid strategies"):
        ExtractionStrategy.from_name("a20")
    with pytest.raises(InputError, match="same number"):
        SceneSamples(STANDARD_TABLE, ("a", "b"), ((PosedPrimitive(box.primitive, box.pose),), ()))
    with pytest.raises(InputError, match=">= 0"):
        GeometryNoise(position_std_m=-1.0)
    with pytest.raises(KeyError, match="objects"):
        bimanual_need(deterministic_support(scene(box)), "missing")
