"""The perception evaluation protocol: generated scenes, settled in MuJoCo, rendered by
the head camera, segmented (oracle and auto) and fitted; per-object records and the
aggregate numbers `stacktamp eval perception` reports."""

import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from perception.depth_noise import noise_model
from perception.errors import InputError
from perception.fitting import FitParameters, FitResult, hypothesis_normality
from perception.fitting.parameters import DEFAULT_FIT_PARAMETERS
from perception.primitives import Box
from perception.scene import TABLE, Scene
from perception.segmentation import (
    DEFAULT_SEGMENTATION_PARAMETERS,
    SegmentationParameters,
    match_segments,
)
from planner.evaluation.perception_benchmark.metrics import (
    face_coverage,
    match_axes,
    visible_extents,
)
from planner.evaluation.perception_benchmark.scenes import (
    SceneGeneratorConfig,
    generate_scene,
    touching_pairs,
)
from planner.execution.perception_pipeline import auto_segments, fit_segment_results
from robot.depth_camera import BACKGROUND, head_camera, render_depth
from robot.settle import build_and_settle

MAX_OBJECTS = 8


@dataclass(frozen=True)
class PerceptionEvalConfig:
    """What to evaluate; scene k has 1 + k mod 8 objects and its own seeds (seed, k)."""

    scenes: int = 48
    seed: int = 0
    noise: str = "kinect"
    min_points: int = 200
    """Objects with fewer oracle points are not scored (too little of them is seen)."""
    iou_threshold: float = 0.8
    width_px: int = 640
    height_px: int = 480
    fit: FitParameters = DEFAULT_FIT_PARAMETERS
    segmentation: SegmentationParameters = DEFAULT_SEGMENTATION_PARAMETERS
    generator: SceneGeneratorConfig = field(default_factory=SceneGeneratorConfig)

    def __post_init__(self) -> None:
        noise_model(self.noise)  # validates the mode
        if self.scenes < 1 or self.min_points < 1 or not 0.0 < self.iou_threshold <= 1.0:
            raise InputError(f"PerceptionEvalConfig: need scenes >= 1, min_points >= 1 and "
                             f"0 < iou_threshold <= 1; got {self}")


def fit_all(
    segments: dict[str, np.ndarray], viewpoint_m: np.ndarray, rng: np.random.Generator,
    parameters: FitParameters,
) -> tuple[dict[str, FitResult], float]:
    """The pipeline's fit of every segment with at least `MIN_POINTS` points, and the wall
    time of fitting them all [s]."""
    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        results, _ = fit_segment_results(segments, viewpoint_m, rng, parameters)
    return results, time.perf_counter() - start


def _box_record(result: FitResult, truth: Box, true_pose, points, camera) -> dict:
    gaussian = result.object.gaussians["box"]
    fitted, pose = result.object.mean_primitive("box")
    pairing = match_axes(true_pose.rotation, pose.rotation)
    std = np.sqrt(np.diag(gaussian.covariance)[6:9])[pairing]
    visible = visible_extents(face_coverage(truth, true_pose, camera, points))
    return {
        "extent_error_m": np.abs(np.asarray(fitted.size_m)[pairing]
                                 - np.asarray(truth.size_m)).tolist(),
        "extent_std_m": std.tolist(),
        "extent_visible": visible.tolist(),
    }


def _object_record(name: str, scene: Scene, points: np.ndarray, result: FitResult | None,
                   camera: np.ndarray) -> dict:
    obj = scene.object(name)
    record: dict = {"name": name, "shape": obj.primitive.shape, "points": len(points)}
    if result is None:
        return record
    fitted = result.object
    record["predicted"] = fitted.most_probable_shape
    record["p_true_type"] = float(fitted.type_probabilities.get(obj.primitive.shape, 0.0))
    _, pose = fitted.mean_primitive()
    record["centre_error_m"] = float(np.linalg.norm(pose.position_m - obj.pose.position_m))
    if obj.primitive.shape in fitted.gaussians:
        _, pose = fitted.mean_primitive(obj.primitive.shape)
        record["centre_error_true_type_m"] = float(
            np.linalg.norm(pose.position_m - obj.pose.position_m))
    if isinstance(obj.primitive, Box) and "box" in fitted.gaussians:
        record.update(_box_record(result, obj.primitive, obj.pose, points, camera))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            normality = hypothesis_normality(result.hypotheses_of(fitted.most_probable_shape))
            record["hz"] = normality.statistic
            record["hz_p"] = normality.p_value
        except InputError:
            pass
    return record


def evaluate_scene(index: int, config: PerceptionEvalConfig) -> dict:
    """Records of one generated scene: its objects (oracle fits, auto-segmentation overlap
    and auto fits of the matched segments) and timings."""
    n_objects = 1 + index % MAX_OBJECTS
    scene = with_colours(generate_scene(n_objects, np.random.default_rng([config.seed, index]),
                                        config.generator),
                         np.random.default_rng([config.seed, index, 5]))
    world, data, _ = build_and_settle(scene)
    settled = world.current_scene(data)
    touching = touching_pairs(world, data)
    view = head_camera(world)
    image = render_depth(world, data, view, config.width_px, config.height_px,
                         noise_model(config.noise), np.random.default_rng([config.seed, index, 1]))
    camera = np.asarray(view.eye_m, dtype=float)
    cloud = image.point_cloud(keep_table=False)
    segments = {name: cloud.of(name) for name in settled.names}
    oracle, fit_time_s = fit_all(segments, cloud.viewpoint_m,
                                 np.random.default_rng([config.seed, index, 2]), config.fit)
    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        full, segmentation, matches = auto_segments(
            image, np.random.default_rng([config.seed, index, 3]), config.segmentation)
    segmentation_time_s = time.perf_counter() - start
    objects = np.array([i for i, n in enumerate(image.label_names) if n != TABLE])
    truth = np.where(full.labels == BACKGROUND, -1, full.labels)
    match = match_segments(segmentation.labels, truth, objects)
    auto_points = {s: full.points_m[segmentation.indices_of(k)]
                   for k, s in enumerate(segmentation.names)}
    auto, _ = fit_all(auto_points, full.viewpoint_m,
                      np.random.default_rng([config.seed, index, 4]), config.fit)
    named = identified_objects(scene, full, image, segmentation)
    best_iou, over, under = match.best_iou(), match.over_segmented(), match.under_segmented()
    best_segment = match.best_segment()
    records = []
    for column, label in enumerate(objects):
        name = image.label_names[label]
        record = _object_record(name, settled, segments[name], oracle.get(name), camera)
        record.update({
            "touching": any(name in pair for pair in touching),
            "iou": float(best_iou[column]),
            "over_segmented": bool(over[column]),
            "under_segmented": bool(under[column]),
            "identity_correct": named.get(name, False),
        })
        segment = segmentation.names[best_segment[column]] if best_segment[column] >= 0 else None
        if segment is not None and matches.get(segment) == name and segment in auto:
            record["auto_predicted"] = auto[segment].object.most_probable_shape
        records.append(record)
    return {
        "index": index, "objects": n_objects, "touching_pairs": len(touching),
        "fit_time_s": fit_time_s, "segmentation_time_s": segmentation_time_s,
        "segments": segmentation.count, "records": records,
    }


def with_colours(scene: Scene, rng: np.random.Generator) -> Scene:
    """`scene` with each object's colour drawn (with replacement) from the scenario palette:
    some scenes hold look-alike colours, which size must then tell apart."""
    import dataclasses

    from planner.scenario.loading import PALETTE

    return Scene(scene.table, tuple(
        dataclasses.replace(obj, rgba=PALETTE[int(rng.integers(len(PALETTE)))])
        for obj in scene.objects))


def identified_objects(scene: Scene, cloud, image, segmentation) -> dict[str, bool]:
    """Object name -> whether colour identity (`perception.identity`) named the auto
    segments holding most of its points after it, judged by the renderer's labels."""
    from perception.identity import ObjectDescription, identify

    descriptions = [ObjectDescription(o.name, o.primitive.shape, tuple(o.rgba[:3]),
                                      tuple(o.primitive.bounding_size_m)) for o in scene.objects]
    colours = image.colour[np.isfinite(image.depth_m)]
    named = identify(cloud.points_m, colours, segmentation.labels, descriptions,
                     scene.table.top_z_m)
    result = {}
    for name, indices in named.objects.items():
        labels = cloud.labels[indices]
        own = image.label_names.index(name)
        result[name] = bool(len(labels)) and float(np.mean(labels == own)) > 0.5
    return result


def evaluate_perception(
    config: PerceptionEvalConfig, progress: Callable[[int, int], None] | None = None
) -> dict:
    """Aggregate results over `config.scenes` scenes (see `summarize`) plus the raw
    per-scene records."""
    scenes = []
    for index in range(config.scenes):
        scenes.append(evaluate_scene(index, config))
        if progress is not None:
            progress(index + 1, config.scenes)
    return {"summary": summarize(scenes, config), "scenes": scenes}


def _stats(values: list[float], scale: float = 1.0) -> dict:
    if not values:
        return {"n": 0}
    array = scale * np.asarray(values, dtype=float)
    return {"n": len(array), "median": float(np.median(array)), "mean": float(np.mean(array)),
            "std": float(np.std(array)), "p90": float(np.percentile(array, 90))}


def _rate(flags: list[bool]) -> dict:
    return {"n": len(flags), "count": int(sum(flags)),
            "rate": float(np.mean(flags)) if flags else None}


def summarize(scenes: list[dict], config: PerceptionEvalConfig) -> dict:
    """The numbers of the done-when list (issue 4), over objects with at least
    `config.min_points` oracle points."""
    records = [r for s in scenes for r in s["records"]]
    scored = [r for r in records if r["points"] >= config.min_points]
    fitted = [r for r in scored if "predicted" in r]
    confusion: dict[str, dict[str, int]] = {}
    for r in fitted:
        row = confusion.setdefault(r["shape"], {})
        row[r["predicted"]] = row.get(r["predicted"], 0) + 1
    extents = {"visible": [], "hidden": []}
    spreads = {"visible": [], "hidden": []}
    for r in fitted:
        for error, std, visible in zip(r.get("extent_error_m", ()), r.get("extent_std_m", ()),
                                       r.get("extent_visible", ()), strict=True):
            key = "visible" if visible else "hidden"
            extents[key].append(error)
            spreads[key].append(std)
    in_touching = [r for s in scenes if s["touching_pairs"] for r in s["records"]
                   if r["points"] >= config.min_points]
    auto = [r for r in scored if "auto_predicted" in r]
    normal = [r for r in fitted if "hz" in r]
    eight = [s["fit_time_s"] for s in scenes if s["objects"] == MAX_OBJECTS]
    return {
        "scenes": len(scenes),
        "objects": len(records),
        "scored_objects": len(scored),
        "type_accuracy": _rate([r["predicted"] == r["shape"] for r in fitted]),
        "type_confusion": confusion,
        "unfitted": len(scored) - len(fitted),
        "centre_error_cm": _stats([r["centre_error_m"] for r in fitted], 100.0),
        "centre_error_true_type_cm": _stats(
            [r["centre_error_true_type_m"] for r in fitted if "centre_error_true_type_m" in r],
            100.0),
        "box_extent_error_cm": {k: _stats(v, 100.0) for k, v in extents.items()},
        "box_extent_std_cm": {k: _stats(v, 100.0) for k, v in spreads.items()},
        "fit_time_8_objects_s": _stats(eight),
        "segmentation_time_s": _stats([s["segmentation_time_s"] for s in scenes]),
        "touching_scenes": sum(1 for s in scenes if s["touching_pairs"]),
        "auto_iou_touching_scenes": _rate([r["iou"] >= config.iou_threshold for r in in_touching]),
        "auto_iou_all_scenes": _rate([r["iou"] >= config.iou_threshold for r in scored]),
        "median_iou_touching_scenes": _stats([r["iou"] for r in in_touching]),
        "over_segmented": _rate([r["over_segmented"] for r in scored]),
        "under_segmented": _rate([r["under_segmented"] for r in scored]),
        "auto_type_accuracy": _rate([r["auto_predicted"] == r["shape"] for r in auto]),
        "identity_named": _rate([r.get("identity_correct", False) for r in scored]),
        "henze_zirkler": {
            "statistic": _stats([r["hz"] for r in normal]),
            "p_value": _stats([r["hz_p"] for r in normal]),
            "rejected_at_0.05": _rate([r["hz_p"] < 0.05 for r in normal]),
        },
    }
