"""Support extraction: deterministic on concrete primitives (thesis §3.3.1) and Monte-Carlo
over geometry distributions (§3.3.2)."""

from collections.abc import Mapping

import numpy as np

from perception.errors import InputError
from perception.parameters import SUPPORT, SupportParameters
from perception.pose import Pose
from perception.scene import Scene, Table
from perception.support.act import act_support
from perception.support.contacts import contact_model_for
from perception.support.distribution import GeometryDistribution
from perception.support.estimate import SupportEstimate
from perception.support.polygon import add_top_down_support
from perception.support.samples import PosedPrimitive, SceneSamples
from perception.support.strategy import DEFAULT_STRATEGY, ExtractionStrategy
from perception.support_graph import SupportGraph


def support_codes(
    samples: SceneSamples,
    strategy: ExtractionStrategy = DEFAULT_STRATEGY,
    params: SupportParameters = SUPPORT,
) -> np.ndarray:
    """Per-sample support codes (m, N, N) (see `act.py`): contacts, ACT, optionally SPA."""
    field = contact_model_for(samples, params.contact_margin_m).detect(samples)
    center_z = np.zeros((samples.sample_count, len(samples.names) + 1))
    for i, object_samples in enumerate(samples.geometry):
        center_z[:, i + 1] = [posed.pose.position_m[2] for posed in object_samples]
    kinds = act_support(field, center_z, strategy, params)
    if strategy.support_polygon:
        kinds = add_top_down_support(kinds, samples, params.support_area_ratio_min,
                                     params.centre_of_mass_margin_m,
                                     params.holders_beyond_tipping_line)
    return kinds


def support_from_samples(
    samples: SceneSamples,
    strategy: ExtractionStrategy = DEFAULT_STRATEGY,
    params: SupportParameters = SUPPORT,
) -> SupportEstimate:
    """Support probabilities counted over the given scene samples (thesis Alg. 4)."""
    return SupportEstimate.from_samples(samples.nodes, support_codes(samples, strategy, params))


def deterministic_support(
    scene: Scene,
    strategy: ExtractionStrategy = DEFAULT_STRATEGY,
    params: SupportParameters = SUPPORT,
) -> SupportEstimate:
    """The support relation of the scene's exact geometry; every probability is 0 or 1."""
    return support_from_samples(SceneSamples.from_scene(scene), strategy, params)


def extract_support(
    scene: Scene,
    strategy: ExtractionStrategy | str = DEFAULT_STRATEGY,
    params: SupportParameters = SUPPORT,
) -> SupportGraph:
    """Deterministic support graph of a scene (edge probabilities 1.0); `strategy` may be a
    CLI name such as `a10n+spa`."""
    if isinstance(strategy, str):
        strategy = ExtractionStrategy.from_name(strategy)
    return deterministic_support(scene, strategy, params).graph()


def _posed(name: str, item: object) -> PosedPrimitive:
    """A `PosedPrimitive`, or a `(Primitive, Pose)` pair as `ProbabilisticObject` samples."""
    if isinstance(item, PosedPrimitive):
        return item
    if isinstance(item, tuple) and len(item) == 2 and isinstance(item[1], Pose):
        return PosedPrimitive(item[0], item[1])
    raise InputError(f"distribution of {name!r} sampled {item!r}, not a (Primitive, Pose)")


def probabilistic_support(
    table: Table,
    distributions: Mapping[str, GeometryDistribution],
    rng: np.random.Generator,
    samples: int | None = None,
    strategy: ExtractionStrategy = DEFAULT_STRATEGY,
    params: SupportParameters = SUPPORT,
) -> SupportEstimate:
    """Monte-Carlo estimate of P(SUPP) from per-object geometry distributions (thesis Alg. 4).

    `samples` defaults to `params.monte_carlo_samples`; objects are sampled in mapping order,
    so the same `rng` seed gives the same estimate.
    """
    m = params.monte_carlo_samples if samples is None else samples
    if not isinstance(m, int | np.integer) or m < 1:
        raise InputError(f"the number of Monte-Carlo samples must be an integer >= 1; got {m!r}")
    return support_from_samples(draw_scene_samples(table, distributions, rng, int(m)), strategy,
                                params)


def draw_scene_samples(table: Table, distributions: Mapping[str, GeometryDistribution],
                       rng: np.random.Generator, m: int) -> SceneSamples:
    """m concrete geometries of every object (thesis Alg. 3), sampled in mapping order."""
    geometry = []
    for name, distribution in distributions.items():
        drawn = tuple(_posed(name, item) for item in distribution.sample(rng, m))
        if len(drawn) != m:
            raise InputError(f"distribution of {name!r} returned {len(drawn)} samples, not {m}")
        geometry.append(drawn)
    return SceneSamples(table, tuple(distributions), tuple(geometry))
