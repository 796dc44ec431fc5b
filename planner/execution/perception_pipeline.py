"""Camera perception of a simulated world (thesis §3.2): depth image → segmentation →
per-object points and normals → probabilistic primitive fitting → ProbabilisticObjects.

Segmentation is `oracle` (the renderer's object ids; the table is dropped) or `auto`
(table plane removal, Euclidean clusters and the LCCP convexity split of
`perception.segmentation`, no ground truth). Auto segments are named `segment_0`, ...
(largest first); each is matched to the ground-truth object holding most of its points,
for evaluation only.
"""

import dataclasses
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import mujoco
import numpy as np

from perception.depth_noise import noise_model
from perception.errors import InputError
from perception.fitting import (
    FitParameters,
    FitResult,
    FittingWarning,
    ProbabilisticObject,
    fit_primitive,
)
from perception.fitting.parameters import DEFAULT_FIT_PARAMETERS
from perception.fusion import ViewPoints, fuse_views
from perception.scene import TABLE, Scene, SceneObject
from perception.segmentation import (
    DEFAULT_SEGMENTATION_PARAMETERS,
    Segmentation,
    SegmentationParameters,
    match_segments,
    segment_cloud,
)
from perception.support.depth_view import DepthView, DepthViews
from perception.support.resting import RESTING, RestingParameters, rest_hidden_bottoms
from robot.depth_camera import BACKGROUND, DepthImage, PointCloud, View, head_camera, render_depth
from robot.world import World

MIN_POINTS = 50
"""Objects with fewer visible points are not fitted (skipped with a warning)."""

SEGMENTATION_MODES = ("oracle", "auto")


class PerceptionWarning(RuntimeWarning):
    """An object could not be perceived (too few points, or fitting failed)."""


@dataclass(frozen=True)
class Perception:
    """What the camera made of the scene."""

    image: DepthImage
    objects: MappingProxyType
    """Object name (oracle) or segment name (auto) → ProbabilisticObject, for the objects
    that were fitted: in scene order (oracle) or largest segment first (auto)."""
    skipped: tuple[str, ...]
    """Objects with fewer than `MIN_POINTS` points or no valid fit."""
    segmentation: str = "oracle"
    """How the cloud was segmented: `oracle` or `auto`."""
    segments: Segmentation | None = None
    """Auto mode: the segment of every point of `scene_cloud(image)`."""
    matches: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    """Auto mode, for evaluation only: segment name → the ground-truth object holding most
    of its points, or None (a segment of table or background)."""
    max_inlier_objects: MappingProxyType | None = None
    """With `perceive(max_inlier_fits=True)`: the same objects as classic RANSAC fits them
    (`FitResult.max_inlier_object`), with the same scene priors: the geometry of a
    deterministic pipeline, which commits to one hypothesis per object."""
    completed_m: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    """Object → how far the resting prior moved its fit's bottom and top (summed, m): space
    the camera did not see, filled by the assumption that objects rest."""
    unrested_objects: MappingProxyType | None = None
    """The fits before the resting prior completed them (None: not kept)."""
    more_images: tuple[DepthImage, ...] = ()
    """A second look's further views (oracle segmentation): their clouds are fused with
    `image`'s per object before fitting."""

    @property
    def images(self) -> tuple[DepthImage, ...]:
        """Every view of this perception, the first one first."""
        return (self.image, *self.more_images)

    def segment_points(self) -> dict[str, np.ndarray]:
        """World points (K, 3) of every segment, fitted or skipped: the object's pixels
        (oracle) or the segment's (auto)."""
        if self.segmentation == "auto" and self.segments is not None:
            cloud = scene_cloud(self.image)
            return {name: cloud.points_m[self.segments.indices_of(k)]
                    for k, name in enumerate(self.segments.names)}
        cloud = self.image.point_cloud(keep_table=False)
        return {name: cloud.of(name) for name in self.image.label_names if name != TABLE}

    def mean_scene(self, scene: Scene, max_inlier: bool = False) -> Scene:
        """The scene with each perceived object replaced by its mean primitive and pose (most
        probable type) or, with `max_inlier`, by its classic RANSAC fit (needs
        `max_inlier_objects`); objects not perceived are left out. Masses etc. stay the
        scene's. Auto mode uses the evaluation-only `matches` (the largest segment of each
        object)."""
        if max_inlier and self.max_inlier_objects is None:
            raise InputError("no max-inlier fits: perceive with max_inlier_fits=True")
        perceived = dict(self.max_inlier_objects if max_inlier else self.objects)
        if self.segmentation == "auto":
            perceived = {}
            for name, fitted in self.objects.items():  # largest segments first
                perceived.setdefault(self.matches.get(name), fitted)
        objects = []
        for obj in scene.objects:
            if obj.name in perceived:
                primitive, pose = perceived[obj.name].mean_primitive()
                objects.append(dataclasses.replace(obj, primitive=primitive, pose=pose))
        return Scene(scene.table, tuple(objects))


def seen_scene(unrested: Mapping[str, ProbabilisticObject],
               rested: Mapping[str, ProbabilisticObject], table) -> Scene:
    """The perceived objects as the camera saw them: each fit's mean primitive of the type
    the perception settled on, before the resting prior filled space the camera did not see
    (a belief for asking what another view would see)."""
    objects = []
    for name, fitted in rested.items():
        shape = fitted.most_probable_shape
        raw = unrested.get(name, fitted)
        primitive, pose = raw.mean_primitive(shape if shape in raw.gaussians else None)
        objects.append(SceneObject(name, primitive, pose, 1.0))
    return Scene(table, tuple(objects))


def scene_cloud(image: DepthImage) -> PointCloud:
    """Every pixel with a depth as a world-frame point, with its oracle label (`BACKGROUND`
    for floor, robot, ...): what a real sensor gives, for auto segmentation."""
    finite = np.isfinite(image.depth_m)
    points = (image.depth_m[..., None] * image.intrinsics.rays())[finite]
    world = points @ image.rotation.T + image.position_m
    return PointCloud(world, image.labels[finite], image.label_names, image.position_m)


def fit_segment_results(
    segments: dict[str, np.ndarray],
    viewpoint_m: np.ndarray,
    rng: np.random.Generator,
    parameters: FitParameters = DEFAULT_FIT_PARAMETERS,
    min_points: int = MIN_POINTS,
    viewpoints: dict[str, np.ndarray] | None = None,
) -> tuple[dict[str, FitResult], tuple[str, ...]]:
    """The RANSAC fit (every hypothesis kept) of every segment (name → points (K, 3)) with
    at least `min_points` points, and the names skipped (each with a `PerceptionWarning`).
    Normals come from `fit_primitive` (full-resolution neighbourhoods of the scored points),
    toward `viewpoint_m`, or where given toward each point's own camera (`viewpoints`:
    name → (K, 3), a cloud fused from several views)."""
    viewpoints = viewpoints or {}
    results: dict[str, FitResult] = {}
    skipped: list[str] = []
    for name, points in segments.items():
        if len(points) < min_points:
            warnings.warn(f"{name}: {len(points)} points seen (< {min_points}); not perceived",
                          PerceptionWarning, stacklevel=3)
            skipped.append(name)
            continue
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", FittingWarning)
            try:
                result = fit_primitive(points, rng=rng, parameters=parameters,
                                       viewpoint_m=viewpoints.get(name, viewpoint_m))
            except InputError as error:
                warnings.warn(f"{name}: fitting failed ({error}); not perceived",
                              PerceptionWarning, stacklevel=3)
                skipped.append(name)
                continue
        for warning in caught:
            warnings.warn(f"{name}: {warning.message}", PerceptionWarning, stacklevel=3)
        results[name] = result
    return results, tuple(skipped)


def fit_segments(
    segments: dict[str, np.ndarray],
    viewpoint_m: np.ndarray,
    rng: np.random.Generator,
    parameters: FitParameters = DEFAULT_FIT_PARAMETERS,
    min_points: int = MIN_POINTS,
) -> tuple[dict[str, ProbabilisticObject], tuple[str, ...]]:
    """ProbabilisticObject of every segment (name → points (K, 3)) with at least
    `min_points` points, and the names skipped (each with a `PerceptionWarning`)."""
    results, skipped = fit_segment_results(segments, viewpoint_m, rng, parameters, min_points)
    return {name: result.object for name, result in results.items()}, skipped


def oracle_segments(image: DepthImage) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Every labelled object's points (name → (K, 3)) and the viewpoint."""
    cloud = image.point_cloud(keep_table=False)
    segments = {name: cloud.of(name) for name in image.label_names if name != TABLE}
    return segments, cloud.viewpoint_m


def fit_objects(
    image: DepthImage,
    rng: np.random.Generator,
    parameters: FitParameters = DEFAULT_FIT_PARAMETERS,
    min_points: int = MIN_POINTS,
) -> tuple[dict[str, ProbabilisticObject], tuple[str, ...]]:
    """ProbabilisticObject of every labelled object with at least `min_points` points, and
    the names skipped (each with a `PerceptionWarning`)."""
    segments, viewpoint_m = oracle_segments(image)
    return fit_segments(segments, viewpoint_m, rng, parameters, min_points)


def auto_segments(
    image: DepthImage,
    rng: np.random.Generator,
    parameters: SegmentationParameters = DEFAULT_SEGMENTATION_PARAMETERS,
) -> tuple[PointCloud, Segmentation, dict[str, str | None]]:
    """Auto segmentation of the image's `scene_cloud`, and each segment's majority
    ground-truth object (evaluation only; None for table or background segments)."""
    cloud = scene_cloud(image)
    segmentation = segment_cloud(cloud.points_m, cloud.viewpoint_m, rng, parameters)
    names = image.label_names
    objects = np.array([i for i, name in enumerate(names) if name != TABLE], dtype=np.int64)
    labels = np.where(cloud.labels == BACKGROUND, -1, cloud.labels)
    majority = match_segments(segmentation.labels, labels, objects).majority()
    matches = {segment: (names[objects[m]] if m >= 0 else None)
               for segment, m in zip(segmentation.names, majority, strict=True)}
    return cloud, segmentation, matches


def depth_view(image: DepthImage) -> DepthView:
    """The image as the free-space tests see it."""
    return DepthView(image.depth_m, image.intrinsics.focal_px, image.position_m, image.rotation)


def completions_m(raw: dict[str, ProbabilisticObject], rested: dict[str, ProbabilisticObject]
                  ) -> dict[str, float]:
    """How far resting moved each fit's bottom and top (summed, m), for the fits it moved."""
    moved = {}
    for name, fitted in rested.items():
        before = SceneObject(name, *raw[name].mean_primitive(), 1.0)
        after = SceneObject(name, *fitted.mean_primitive(), 1.0)
        change = abs(after.bottom_z_m - before.bottom_z_m) + abs(after.top_z_m - before.top_z_m)
        if change > 1e-6:
            moved[name] = float(change)
    return moved


def rest_fits(objects: dict[str, ProbabilisticObject], table,
              image: DepthImage | Sequence[DepthImage],
              resting: RestingParameters | None = RESTING) -> dict[str, ProbabilisticObject]:
    """The fits with hidden bottoms rested on the `table` or the fit below (support-aware
    completion of fits), where every image (one, or the registered views of a second look)
    saw no free space; unchanged when `resting` is None."""
    if resting is None:
        return objects
    images = (image,) if isinstance(image, DepthImage) else tuple(image)
    view = (depth_view(images[0]) if len(images) == 1
            else DepthViews(tuple(depth_view(one) for one in images)))
    return rest_hidden_bottoms(objects, table, view, resting)


def perceive(
    world: World,
    data: mujoco.MjData,
    rng: np.random.Generator,
    noise: str = "kinect",
    view: View | None = None,
    parameters: FitParameters = DEFAULT_FIT_PARAMETERS,
    width_px: int = 640,
    height_px: int = 480,
    segmentation: str = "oracle",
    segmentation_parameters: SegmentationParameters = DEFAULT_SEGMENTATION_PARAMETERS,
    resting: RestingParameters | None = RESTING,
    max_inlier_fits: bool = False,
) -> Perception:
    """Renders the world from `view` (default: the head camera) with the scenario's noise
    mode (`none` | `kinect`), segments it (`oracle` | `auto`) and fits every segment.
    Fits whose bottom the camera could not see rest on the surface below
    (`perception.support.resting`; `resting=None` keeps the raw fits). `max_inlier_fits`
    also keeps classic RANSAC's fits, with the same priors (`Perception.max_inlier_objects`)."""
    if segmentation not in SEGMENTATION_MODES:
        raise InputError(f"unknown segmentation {segmentation!r}; expected one of "
                         f"{list(SEGMENTATION_MODES)}")
    view = head_camera(world) if view is None else view
    image = render_depth(world, data, view, width_px, height_px, noise_model(noise), rng)
    segments, matches = None, {}
    if segmentation == "oracle":
        points, viewpoint_m = oracle_segments(image)
    else:
        cloud, segments, matches = auto_segments(image, rng, segmentation_parameters)
        points = {name: cloud.points_m[segments.indices_of(k)]
                  for k, name in enumerate(segments.names)}
        viewpoint_m = cloud.viewpoint_m
    results, skipped = fit_segment_results(points, viewpoint_m, rng, parameters)
    raw, objects, max_inlier = _rested(results, world.scene.table, [image], resting,
                                       max_inlier_fits)
    return Perception(image, MappingProxyType(objects), skipped, segmentation, segments,
                      MappingProxyType(matches), max_inlier,
                      MappingProxyType(completions_m(raw, objects)), MappingProxyType(raw))


def _rested(results: dict[str, FitResult], table, images: Sequence[DepthImage],
            resting: RestingParameters | None, max_inlier_fits: bool):
    """(fits, the fits rested on what is below them, classic RANSAC's fits rested or None)."""
    raw = {name: r.object for name, r in results.items()}
    max_inlier = None
    if max_inlier_fits:
        max_inlier = MappingProxyType(rest_fits(
            {name: r.max_inlier_object() for name, r in results.items()}, table, images,
            resting))
    return raw, rest_fits(raw, table, images, resting), max_inlier


def fused_oracle_segments(images: Sequence[DepthImage]
                          ) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Every labelled object's points fused over the registered `images` (world frame) and
    the camera position that saw each point."""
    clouds = [image.point_cloud(keep_table=False) for image in images]
    names = [name for name in images[0].label_names if name != TABLE]
    points, viewpoints = {}, {}
    for name in names:
        points[name], viewpoints[name] = fuse_views(
            [ViewPoints(cloud.of(name), cloud.viewpoint_m) for cloud in clouds])
    return points, viewpoints


def perceive_again(
    world: World,
    data: mujoco.MjData,
    rng: np.random.Generator,
    first: Perception,
    view: View,
    noise: str = "kinect",
    parameters: FitParameters = DEFAULT_FIT_PARAMETERS,
    resting: RestingParameters | None = RESTING,
    max_inlier_fits: bool = False,
) -> Perception:
    """A second look (oracle segmentation): renders `view`, fuses every object's points with
    `first`'s views and fits again; identities are the renderer's labels, as in `first`."""
    if first.segmentation != "oracle":
        raise InputError("perceive_again fuses oracle segments; the run's looks fuse their "
                         "colour-identified segments themselves")
    height_px, width_px = first.image.depth_m.shape
    image = render_depth(world, data, view, width_px, height_px, noise_model(noise), rng)
    images = (*first.images, image)
    points, viewpoints = fused_oracle_segments(images)
    results, skipped = fit_segment_results(points, first.image.position_m, rng, parameters,
                                           viewpoints=viewpoints)
    raw, objects, max_inlier = _rested(results, world.scene.table, images, resting,
                                       max_inlier_fits)
    return Perception(first.image, MappingProxyType(objects), skipped, "oracle", None,
                      MappingProxyType({}), max_inlier,
                      MappingProxyType(completions_m(raw, objects)), MappingProxyType(raw),
                      images[1:])


def scenario_view(world, camera) -> View:
    """The scenario's free camera (`perception.camera`), else the head-like default view."""
    from robot.depth_camera import FreeCamera

    if camera is None:
        return head_camera(world)
    return FreeCamera(camera.eye_m, camera.target_m, camera.fovy_deg)
