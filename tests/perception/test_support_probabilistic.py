"""Monte-Carlo support probabilities (thesis §3.3.2, Alg. 4)."""

from dataclasses import dataclass

import numpy as np
import pytest

from perception.errors import InputError
from perception.parameters import SupportParameters
from perception.pose import Pose
from perception.primitives import Box, Cylinder
from perception.scene import TABLE, Scene
from perception.support import (
    GaussianGeometry,
    GeometryDistribution,
    GeometryNoise,
    PosedPrimitive,
    benchmark_support,
    deterministic_support,
    probabilistic_support,
)
from perception.support.strategy import ExtractionStrategy
from tests.perception.test_support_scenes import ALL_SCENES, overhang_scene, placed, top_of

NOISE = GeometryNoise(position_std_m=0.004, yaw_std_rad=0.03, tilt_std_rad=0.01, size_std_m=0.003)


def noisy(built: Scene, noise: GeometryNoise = NOISE) -> dict[str, GaussianGeometry]:
    return {obj.name: GaussianGeometry.from_object(obj, noise) for obj in built.objects}


@pytest.mark.parametrize("name", sorted(ALL_SCENES))
@pytest.mark.parametrize("strategy", ["a0", "a10s", "a10n+spa"])
def test_zero_noise_equals_deterministic(name: str, strategy: str) -> None:
    built = ALL_SCENES[name]()
    parsed = ExtractionStrategy.from_name(strategy)
    estimate = probabilistic_support(
        built.table, noisy(built, GeometryNoise()), np.random.default_rng(3), 8, parsed
    )
    exact = deterministic_support(built, parsed)
    assert set(np.unique(estimate.probability)) <= {0.0, 1.0}
    np.testing.assert_array_equal(estimate.probability, exact.probability)
    assert estimate.graph() == exact.graph()


def test_same_seed_same_estimate() -> None:
    built = overhang_scene()
    first = probabilistic_support(built.table, noisy(built), np.random.default_rng(7), 50)
    second = probabilistic_support(built.table, noisy(built), np.random.default_rng(7), 50)
    np.testing.assert_array_equal(first.probability, second.probability)
    np.testing.assert_array_equal(first.joint_probability, second.joint_probability)
    assert first.graph().to_json() == second.graph().to_json()


def test_probabilities_are_consistent() -> None:
    built = ALL_SCENES["bridge"]()
    estimate = probabilistic_support(built.table, noisy(built), np.random.default_rng(0), 60)
    p, joint = estimate.probability, estimate.joint_probability
    assert estimate.sample_count == 60
    assert np.all((p >= 0.0) & (p <= 1.0))
    np.testing.assert_array_equal(joint, joint.T)
    assert np.all(joint <= np.minimum(p, p.T) + 1e-12)
    assert np.all(p[:, 0] == 0.0)  # the table is never supported
    assert np.all(estimate.top_down_probability <= joint + 1e-12)


def test_borderline_overhang_gives_fractional_top_down_support() -> None:
    # A rests on C with 70 % of its footprint (r_s,min = 0.7): noise decides either way.
    c = placed("C", Box((0.34, 0.14, 0.10)), 0.47, 0.0)  # x in [0.30, 0.64]
    a = placed("A", Box((0.40, 0.10, 0.05)), 0.56, 0.0, top_of(c))  # x in [0.36, 0.76]
    b = placed("B", Box((0.08, 0.08, 0.08)), 0.45, 0.0, top_of(a))
    built = Scene(overhang_scene().table, (c, a, b))
    small = GeometryNoise(position_std_m=0.002, yaw_std_rad=0.01, size_std_m=0.001)
    as_printed = SupportParameters(centre_of_mass_margin_m=None)
    estimate = probabilistic_support(
        built.table, noisy(built, small), np.random.default_rng(1), 100, params=as_printed
    )
    assert estimate.p("A", "B") > 0.95 and estimate.p("C", "A") > 0.95
    assert 0.1 < estimate.p("B", "A") < 0.9
    assert estimate.joint("A", "B") == pytest.approx(estimate.p("B", "A"))


@dataclass(frozen=True)
class BoxOrCylinder:
    """A distribution whose primitive type changes from sample to sample (like RANSAC's)."""

    pose: Pose
    p_box: float

    def sample(self, rng: np.random.Generator, m: int) -> list[PosedPrimitive]:
        boxes = rng.random(m) < self.p_box
        return [
            PosedPrimitive(Box((0.1, 0.1, 0.1)) if is_box else Cylinder(0.05, 0.1), self.pose)
            for is_box in boxes
        ]


def test_primitive_type_may_change_between_samples() -> None:
    base = placed("base", Box((0.1, 0.1, 0.1)), 0.6, 0.0)
    top = placed("top", Box((0.1, 0.1, 0.1)), 0.6, 0.0, top_of(base))
    distributions: dict[str, GeometryDistribution] = {
        "base": BoxOrCylinder(base.pose, 0.5),
        "top": BoxOrCylinder(top.pose, 0.3),
    }
    assert all(isinstance(d, GeometryDistribution) for d in distributions.values())
    estimate = probabilistic_support(
        overhang_scene().table, distributions, np.random.default_rng(0), 40
    )
    assert estimate.p(TABLE, "base") == 1.0
    assert estimate.p("base", "top") == 1.0


def test_primitive_pose_pairs_are_accepted() -> None:
    built = overhang_scene()

    class Pairs:
        def __init__(self, obj) -> None:
            self.obj = obj

        def sample(self, rng: np.random.Generator, m: int) -> list:
            return [(self.obj.primitive, self.obj.pose)] * m

    pairs = {o.name: Pairs(o) for o in built.objects}
    estimate = probabilistic_support(built.table, pairs, np.random.default_rng(0), 3)
    assert estimate.graph() == deterministic_support(built).graph()


def test_bad_sample_counts_are_input_errors() -> None:
    built = overhang_scene()
    with pytest.raises(InputError, match="samples"):
        probabilistic_support(built.table, noisy(built), np.random.default_rng(0), 0)

    class Short:
        def sample(self, rng: np.random.Generator, m: int) -> list[PosedPrimitive]:
            return []

    with pytest.raises(InputError, match="returned 0 samples"):
        probabilistic_support(built.table, {"x": Short()}, np.random.default_rng(0), 5)


def test_ten_objects_hundred_samples_within_half_a_second() -> None:
    result = benchmark_support(n_objects=10, samples=100, seed=0, repeats=3)
    assert result["edges_with_p_above_0"] >= 10  # each of the 10 objects has a supporter
    assert result["median_s"] <= 0.5
