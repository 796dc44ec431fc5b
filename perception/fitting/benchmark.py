"""Timing of probabilistic fitting on a synthetic table-top scene."""

import time

import numpy as np

from perception.fitting.parameters import DEFAULT_FIT_PARAMETERS, FitParameters
from perception.fitting.ransac import fit_primitive
from perception.fitting.synthetic import visible_surface_points
from perception.pose import Pose
from perception.primitives import Box, Cylinder, Primitive, Sphere
from perception.rotations import quat_from_yaw

CAMERA_POSITION_M = np.array([0.0, 0.0, 1.6])
"""A head camera above the robot base, looking at the table in front (+x)."""
TABLE_TOP_Z_M = 0.85


def synthetic_scene(n_objects: int, rng: np.random.Generator) -> list[tuple[Primitive, Pose]]:
    """n_objects boxes, cylinders and spheres (in turn) standing on the table on a grid
    in front of the camera, with random sizes and yaws."""
    objects: list[tuple[Primitive, Pose]] = []
    columns = 4
    for k in range(n_objects):
        x = 0.55 + 0.2 * (k // columns)
        y = -0.3 + 0.2 * (k % columns)
        kind = k % 3
        if kind == 0:
            size = rng.uniform([0.08, 0.06, 0.05], [0.16, 0.12, 0.14])
            primitive: Primitive = Box(size_m=(float(size[0]), float(size[1]), float(size[2])))
            z, yaw = size[2] / 2.0, rng.uniform(-np.pi, np.pi)
        elif kind == 1:
            radius, height = rng.uniform(0.03, 0.06), rng.uniform(0.08, 0.16)
            primitive, z, yaw = Cylinder(radius_m=radius, height_m=height), height / 2.0, 0.0
        else:
            radius = rng.uniform(0.03, 0.06)
            primitive, z, yaw = Sphere(radius_m=radius), radius, 0.0
        objects.append((primitive, Pose(np.array([x, y, TABLE_TOP_Z_M + z]), quat_from_yaw(yaw))))
    return objects


def benchmark_fitting(
    n_objects: int = 8,
    seed: int = 0,
    points_per_object: int = 1000,
    noise_std_m: float = 0.002,
    parameters: FitParameters = DEFAULT_FIT_PARAMETERS,
    repeats: int = 3,
) -> dict:
    """Fits every object of a synthetic scene (normals estimated from the points) and
    reports the wall time of fitting them all (median over `repeats`), the per-object
    times of the last repeat, and how well the most probable type and centre match."""
    rng = np.random.default_rng(seed)
    scene = synthetic_scene(n_objects, rng)
    clouds = [
        visible_surface_points(p, pose, CAMERA_POSITION_M, points_per_object, rng, noise_std_m)[0]
        for p, pose in scene
    ]
    totals, per_object, results = [], [], []
    for repeat in range(repeats):
        fit_rng = np.random.default_rng(seed + 1)
        per_object, results = [], []
        start = time.perf_counter()
        for points in clouds:
            t0 = time.perf_counter()
            results.append(fit_primitive(points, rng=fit_rng, parameters=parameters))
            per_object.append(time.perf_counter() - t0)
        totals.append(time.perf_counter() - start)
        del repeat
    correct, centre_errors = 0, []
    for (primitive, pose), result in zip(scene, results, strict=True):
        shape = result.object.most_probable_shape
        correct += shape == primitive.shape
        _, fitted = result.object.mean_primitive(primitive.shape)
        centre_errors.append(float(np.linalg.norm(fitted.position_m - pose.position_m)))
    return {
        "n_objects": n_objects,
        "points_per_object": points_per_object,
        "iterations": parameters.iterations,
        "max_points": parameters.max_points,
        "total_s": float(np.median(totals)),
        "totals_s": totals,
        "per_object_s": per_object,
        "types_correct": correct,
        "max_centre_error_m": float(max(centre_errors)),
    }
