"""Probabilistic primitive fitting by RANSAC (thesis §3.2, Algorithm 1 modified).

Every iteration j draws one minimal sample set per primitive type and keeps all the
hypotheses with their error ε_j = mean_k min(d_k², δ²) / δ² over all scored points
(a truncated squared distance, so types are comparable and outliers bounded). The type
with the lowest error wins the iteration; P(t) counts the wins (eq. 3.5), over the
iterations in which at least one type gave a valid hypothesis. Per type, hypotheses get
Boltzmann weights w_j ∝ exp(-ε_j / β), which give the mean and covariance of eq. 3.6.
"""

import warnings
from dataclasses import dataclass, replace

import numpy as np

from perception.errors import InputError
from perception.fitting.base import Cloud, HypothesisSet, PrimitiveModel, weighted_mean_covariance
from perception.fitting.box import BoxModel
from perception.fitting.box_one_face import one_face_boxes
from perception.fitting.cylinder import CylinderModel
from perception.fitting.normals import pca_normals_at
from perception.fitting.parameters import DEFAULT_FIT_PARAMETERS, FitParameters
from perception.fitting.probabilistic_object import ProbabilisticObject, StateGaussian
from perception.fitting.sphere import SphereModel

MODELS: tuple[PrimitiveModel, ...] = (BoxModel(), CylinderModel(), SphereModel())
"""The primitive types fitted, in the order of `FitResult.winners`."""


class FittingWarning(RuntimeWarning):
    """Input was repaired (non-finite points dropped) before fitting."""


@dataclass(frozen=True)
class FitResult:
    """The fitted object with every RANSAC hypothesis behind it."""

    object: ProbabilisticObject
    hypotheses: tuple[HypothesisSet, ...]
    """One set per type of `MODELS`, each with j_max rows."""
    winners: np.ndarray
    """Index into `MODELS` of the lowest-error type per iteration (J,), -1 if none valid."""
    cloud: Cloud
    """The (subsampled) points and normals that were scored."""

    def max_inlier_object(self) -> ProbabilisticObject:
        """Classic RANSAC's answer, the hypothesis with the most inliers over all types (ties:
        the lower error), as a distribution of that type only (P = 1), its Gaussian moved to
        that hypothesis: the deterministic fit the thesis's modified RANSAC replaces (§3.2,
        "instead of selecting the primitive parameters which produced the maximum number of
        inliers, we collect all"). The covariance is kept so the scene priors apply as to
        the probabilistic fit."""
        best: tuple[tuple[int, float], str, np.ndarray] | None = None
        for hypotheses in self.hypotheses:
            if hypotheses.states is None or not hypotheses.valid.any():
                continue
            counts = np.where(hypotheses.valid, hypotheses.inlier_counts, -1)
            top = np.flatnonzero(counts == counts.max())
            row = int(top[np.argmin(hypotheses.errors[top])])
            key = (int(counts[row]), -float(hypotheses.errors[row]))
            if best is None or key > best[0]:
                best = (key, hypotheses.shape, hypotheses.states[row])
        assert best is not None  # fit_primitive raises when no type has a valid hypothesis
        _, shape, state = best
        gaussian = replace(self.object.gaussians[shape], mean=state)
        return ProbabilisticObject(type_probabilities={shape: 1.0}, gaussians={shape: gaussian})

    def hypotheses_of(self, shape: str) -> HypothesisSet:
        for hypotheses in self.hypotheses:
            if hypotheses.shape == shape:
                return hypotheses
        raise InputError(
            f"no hypotheses of {shape!r}; fitted: {[h.shape for h in self.hypotheses]}"
        )


def boltzmann_weights(errors: np.ndarray, beta: float) -> np.ndarray:
    """Normalised weights exp(-ε/β) / η over the finite errors (H,); zero elsewhere."""
    finite = np.isfinite(errors)
    weights = np.zeros(len(errors))
    if finite.any():
        shifted = errors[finite] - errors[finite].min()
        raw = np.exp(-shifted / beta)
        weights[finite] = raw / raw.sum()
    return weights


def prepare_cloud(
    points_m: np.ndarray,
    normals: np.ndarray | None,
    rng: np.random.Generator,
    parameters: FitParameters,
    viewpoint_m: np.ndarray | None = None,
) -> Cloud:
    """Validates a segment, drops non-finite rows (with a `FittingWarning`), subsamples
    to `parameters.max_points` and estimates normals of the subsample (from the whole
    segment, `pca_normals_at`) when none are given, oriented toward `viewpoint_m`: one
    camera position (3,), or one per point (N, 3) for a cloud fused from several views."""
    points = np.asarray(points_m, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3:
        raise InputError(f"points must have shape (N, 3), got {points.shape}")
    finite = np.all(np.isfinite(points), axis=1)
    if normals is not None:
        normals = np.asarray(normals, dtype=float)
        if normals.shape != points.shape:
            raise InputError(
                f"normals must have the points' shape {points.shape}, got {normals.shape}"
            )
        lengths = np.linalg.norm(np.where(np.isfinite(normals), normals, 0.0), axis=1)
        finite &= np.all(np.isfinite(normals), axis=1) & (lengths > 1e-9)
    if not finite.all():
        warnings.warn(
            f"dropped {int((~finite).sum())} of {len(points)} points with non-finite "
            "coordinates or normals",
            FittingWarning,
            stacklevel=3,
        )
    points = points[finite]
    full = points
    if viewpoint_m is not None and np.ndim(viewpoint_m) == 2:  # one viewpoint per point
        viewpoint_m = np.asarray(viewpoint_m, dtype=float)[finite]
    if len(points) < parameters.min_points:
        raise InputError(
            f"segment has {len(points)} usable points; at least {parameters.min_points} needed"
        )
    if len(points) > parameters.max_points:
        keep = np.sort(rng.choice(len(points), size=parameters.max_points, replace=False))
        points = points[keep]
        if viewpoint_m is not None and np.ndim(viewpoint_m) == 2:
            viewpoint_m = viewpoint_m[keep]
        normals = None if normals is None else normals[finite][keep]
    elif normals is not None:
        normals = normals[finite]
    # Normals and edge variation from full-resolution neighbourhoods of a metric radius.
    estimated, variation = pca_normals_at(points, full, parameters.normal_neighbours,
                                          parameters.normal_radius_m, viewpoint_m)
    if normals is None:
        normals = estimated
    else:
        normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    # Edge points: PCA variation well above the segment's typical (smooth-surface) level.
    smooth = variation <= max(parameters.edge_variation_ratio * np.median(variation),
                              parameters.min_edge_variation)
    return Cloud(points_m=points, normals=normals, smooth=smooth)


def fit_primitive(
    points_m: np.ndarray,
    normals: np.ndarray | None = None,
    *,
    rng: np.random.Generator,
    parameters: FitParameters = DEFAULT_FIT_PARAMETERS,
    viewpoint_m: np.ndarray | None = None,
) -> FitResult:
    """P(t, x | o) of one segment: points (N, 3) [m], optional normals (N, 3).

    Raises `InputError` for malformed input, too few finite points, or when no type
    yields a valid hypothesis (e.g. colinear or coplanar segments).
    """
    cloud = prepare_cloud(points_m, normals, rng, parameters, viewpoint_m)
    delta_sq = parameters.inlier_threshold_m**2
    scored: list[HypothesisSet] = []
    for model in MODELS:
        indices, ok = model.sample(cloud, parameters.iterations, rng, parameters)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            hypotheses = model.propose(cloud, indices, ok, parameters)
            if (model.shape == "box" and parameters.one_face_boxes
                    and not hypotheses.valid.any()):
                hypotheses = one_face_boxes(cloud, parameters.iterations, rng, parameters)
        valid = hypotheses.valid
        errors = np.full(len(valid), np.inf)
        inliers = np.zeros(len(valid), dtype=np.int64)
        if valid.any():
            subset = _rows(hypotheses, valid)
            distances = model.distances_m(subset, cloud.points_m)
            errors[valid] = np.minimum(distances**2, delta_sq).mean(axis=1) / delta_sq
            inliers[valid] = (distances < parameters.inlier_threshold_m).sum(axis=1)
        weights = boltzmann_weights(errors, parameters.beta)
        hypotheses = replace(hypotheses, errors=errors, inlier_counts=inliers, weights=weights)
        scored.append(hypotheses)

    all_errors = np.stack([h.errors for h in scored])  # (T, J)
    any_valid = np.isfinite(all_errors).any(axis=0)
    if not any_valid.any():
        raise InputError(
            f"no valid box, cylinder or sphere hypothesis in {parameters.iterations} "
            f"iterations for {len(cloud.points_m)} points (degenerate segment: colinear, "
            "coplanar or too small?)"
        )
    winners = np.where(any_valid, np.argmin(all_errors, axis=0), -1)
    wins = np.bincount(winners[any_valid], minlength=len(MODELS))
    probabilities = {m.shape: wins[k] / any_valid.sum() for k, m in enumerate(MODELS)}

    gaussians: dict[str, StateGaussian] = {}
    final: list[HypothesisSet] = []
    for model, hypotheses in zip(MODELS, scored, strict=True):
        if hypotheses.valid.any():
            states, mean_rotation = model.states(hypotheses, hypotheses.weights)
            valid = hypotheses.valid
            mean, covariance = weighted_mean_covariance(states[valid], hypotheses.weights[valid])
            gaussians[model.shape] = StateGaussian(
                model=model,
                mean=mean,
                covariance=covariance,
                mean_rotation=mean_rotation,
                effective_sample_size=1.0 / float(np.sum(hypotheses.weights**2)),
                min_size_m=parameters.min_size_m,
            )
            hypotheses = replace(hypotheses, states=states)
        final.append(hypotheses)
    return FitResult(
        object=ProbabilisticObject(type_probabilities=probabilities, gaussians=gaussians),
        hypotheses=tuple(final),
        winners=winners,
        cloud=cloud,
    )


def _rows(hypotheses: HypothesisSet, rows: np.ndarray) -> HypothesisSet:
    return HypothesisSet(
        shape=hypotheses.shape,
        sample_indices=hypotheses.sample_indices[rows],
        centres_m=hypotheses.centres_m[rows],
        rotations=hypotheses.rotations[rows],
        sizes_m=hypotheses.sizes_m[rows],
        valid=hypotheses.valid[rows],
    )
