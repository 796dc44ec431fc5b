"""Support relations (thesis §3.3, §5.1): contacts, ACT, support polygon analysis,
Monte-Carlo probabilities, and the decisions made from them."""

from perception.support.bench import benchmark_scene, benchmark_support
from perception.support.decisions import (
    BimanualNeed,
    SecuredObject,
    bimanual_need,
    safe_order,
    unsupported_notes,
    unsupported_objects,
)
from perception.support.depth_view import DepthView, DepthViews
from perception.support.distribution import (
    SINGLE_VIEW_NOISE,
    GaussianGeometry,
    GeometryDistribution,
    GeometryNoise,
)
from perception.support.estimate import SupportEstimate
from perception.support.extraction import (
    deterministic_support,
    draw_scene_samples,
    extract_support,
    probabilistic_support,
    support_codes,
    support_from_samples,
)
from perception.support.polygon import support_area_ratio
from perception.support.resting import RESTING, RestingParameters, rest_hidden_bottoms
from perception.support.samples import PosedPrimitive, SceneSamples
from perception.support.strategy import DEFAULT_STRATEGY, ExtractionStrategy, VerticalPlanePolicy

__all__ = [
    "SINGLE_VIEW_NOISE",
    "DEFAULT_STRATEGY",
    "RESTING",
    "BimanualNeed",
    "DepthView",
    "DepthViews",
    "ExtractionStrategy",
    "GaussianGeometry",
    "GeometryDistribution",
    "GeometryNoise",
    "PosedPrimitive",
    "RestingParameters",
    "SceneSamples",
    "SecuredObject",
    "SupportEstimate",
    "VerticalPlanePolicy",
    "benchmark_scene",
    "benchmark_support",
    "bimanual_need",
    "deterministic_support",
    "draw_scene_samples",
    "extract_support",
    "probabilistic_support",
    "rest_hidden_bottoms",
    "safe_order",
    "support_area_ratio",
    "support_codes",
    "support_from_samples",
    "unsupported_notes",
    "unsupported_objects",
]
