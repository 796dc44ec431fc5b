"""Camera perception of a simulated world (thesis §3.2): depth image → oracle segmentation →
per-object points and normals → probabilistic primitive fitting → ProbabilisticObjects.

Segmentation is the renderer's (oracle) object ids; the table is dropped.
"""

import dataclasses
import warnings
from dataclasses import dataclass
from types import MappingProxyType

import mujoco
import numpy as np

from perception.depth_noise import noise_model
from perception.errors import InputError
from perception.fitting import (
    FitParameters,
    FittingWarning,
    ProbabilisticObject,
    estimate_normals,
    fit_primitive,
)
from perception.fitting.parameters import DEFAULT_FIT_PARAMETERS
from perception.scene import TABLE, Scene
from robot.depth_camera import DepthImage, View, head_camera, render_depth
from robot.world import World

MIN_POINTS = 50
"""Objects with fewer visible points are not fitted (skipped with a warning)."""


class PerceptionWarning(RuntimeWarning):
    """An object could not be perceived (too few points, or fitting failed)."""


@dataclass(frozen=True)
class Perception:
    """What the camera made of the scene."""

    image: DepthImage
    objects: MappingProxyType
    """Object name → ProbabilisticObject, in scene order, for the objects that were fitted."""
    skipped: tuple[str, ...]
    """Objects with fewer than `MIN_POINTS` points or no valid fit."""

    def mean_scene(self, scene: Scene) -> Scene:
        """The scene with each perceived object replaced by its mean primitive and pose (most
        probable type); objects not perceived are left out. Masses etc. stay the scene's."""
        objects = []
        for obj in scene.objects:
            if obj.name in self.objects:
                primitive, pose = self.objects[obj.name].mean_primitive()
                objects.append(dataclasses.replace(obj, primitive=primitive, pose=pose))
        return Scene(scene.table, tuple(objects))


def fit_objects(
    image: DepthImage,
    rng: np.random.Generator,
    parameters: FitParameters = DEFAULT_FIT_PARAMETERS,
    min_points: int = MIN_POINTS,
) -> tuple[dict[str, ProbabilisticObject], tuple[str, ...]]:
    """ProbabilisticObject of every labelled object with at least `min_points` points, and
    the names skipped (each with a `PerceptionWarning`)."""
    cloud = image.point_cloud(keep_table=False)
    objects: dict[str, ProbabilisticObject] = {}
    skipped: list[str] = []
    for name in image.label_names:
        if name == TABLE:
            continue
        points = cloud.of(name)
        if len(points) < min_points:
            warnings.warn(f"{name}: {len(points)} points seen (< {min_points}); not perceived",
                          PerceptionWarning, stacklevel=2)
            skipped.append(name)
            continue
        normals = estimate_normals(points, parameters.normal_neighbours, cloud.viewpoint_m)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", FittingWarning)
            try:
                result = fit_primitive(points, normals, rng=rng, parameters=parameters,
                                       viewpoint_m=cloud.viewpoint_m)
            except InputError as error:
                warnings.warn(f"{name}: fitting failed ({error}); not perceived",
                              PerceptionWarning, stacklevel=2)
                skipped.append(name)
                continue
        for warning in caught:
            warnings.warn(f"{name}: {warning.message}", PerceptionWarning, stacklevel=2)
        objects[name] = result.object
    return objects, tuple(skipped)


def perceive(
    world: World,
    data: mujoco.MjData,
    rng: np.random.Generator,
    noise: str = "kinect",
    view: View | None = None,
    parameters: FitParameters = DEFAULT_FIT_PARAMETERS,
    width_px: int = 640,
    height_px: int = 480,
) -> Perception:
    """Renders the world from `view` (default: the head camera) with the scenario's noise
    mode (`none` | `kinect`) and fits every visible object."""
    view = head_camera(world) if view is None else view
    image = render_depth(world, data, view, width_px, height_px, noise_model(noise), rng)
    objects, skipped = fit_objects(image, rng, parameters)
    return Perception(image, MappingProxyType(objects), skipped)
