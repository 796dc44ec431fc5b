"""Probabilistic geometric primitive fitting (thesis §3.2) and its normality check
(Appendix C), on segmented point clouds (N, 3)."""

from perception.fitting.base import Cloud, HypothesisSet, PrimitiveModel
from perception.fitting.benchmark import benchmark_fitting, synthetic_scene
from perception.fitting.box import BoxModel
from perception.fitting.cylinder import CylinderModel
from perception.fitting.normality import NormalityResult, henze_zirkler, hypothesis_normality
from perception.fitting.normals import estimate_normals, pca_normals
from perception.fitting.parameters import FitParameters
from perception.fitting.probabilistic_object import ProbabilisticObject, StateGaussian
from perception.fitting.ransac import (
    MODELS,
    FitResult,
    FittingWarning,
    boltzmann_weights,
    fit_primitive,
    prepare_cloud,
)
from perception.fitting.sphere import SphereModel
from perception.fitting.synthetic import surface_samples, visible_surface_points

__all__ = [
    "MODELS",
    "BoxModel",
    "Cloud",
    "CylinderModel",
    "FitParameters",
    "FitResult",
    "FittingWarning",
    "HypothesisSet",
    "NormalityResult",
    "PrimitiveModel",
    "ProbabilisticObject",
    "SphereModel",
    "StateGaussian",
    "benchmark_fitting",
    "boltzmann_weights",
    "estimate_normals",
    "fit_primitive",
    "henze_zirkler",
    "hypothesis_normality",
    "pca_normals",
    "prepare_cloud",
    "surface_samples",
    "synthetic_scene",
    "visible_surface_points",
]
