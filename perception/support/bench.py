"""Timing of the Monte-Carlo support estimate (for `stacktamp bench support`)."""

import time

import numpy as np

from perception.pose import Pose
from perception.primitives import Box, Cylinder, Primitive, Sphere
from perception.rotations import quat_from_yaw
from perception.scene import Scene, SceneObject, Table
from perception.support.distribution import GaussianGeometry, GeometryNoise
from perception.support.extraction import probabilistic_support

BENCH_NOISE = GeometryNoise(
    position_std_m=0.004, yaw_std_rad=0.03, tilt_std_rad=0.01, size_std_m=0.003
)
"""Roughly a depth camera's fitting noise at arm's length."""


def benchmark_scene(n_objects: int, rng: np.random.Generator) -> Scene:
    """Stacks of up to three objects (boxes, cylinders, a sphere on top) side by side."""
    table = Table(size_m=(1.2, 1.6, 0.04), top_z_m=0.85, center_xy_m=(0.75, 0.0))
    objects: list[SceneObject] = []
    column, z_top, x_shift = 0, table.top_z_m, 0.0
    for index in range(n_objects):
        level = index % 3
        if level == 0:
            column, z_top, x_shift = index // 3, table.top_z_m, 0.0
        primitive: Primitive
        if level == 2 and index % 2 == 0:
            primitive = Sphere(radius_m=float(rng.uniform(0.03, 0.05)))
        elif index % 4 == 1:
            primitive = Cylinder(
                radius_m=float(rng.uniform(0.04, 0.06)), height_m=float(rng.uniform(0.06, 0.12))
            )
        else:
            primitive = Box(
                size_m=tuple(float(v) for v in rng.uniform([0.10, 0.08, 0.05], [0.20, 0.14, 0.10]))
            )
        half_height = primitive.half_height_m(np.eye(3))
        # Neighbouring stacks are 0.16 m apart so some of them touch side by side.
        position = (0.6 + x_shift, -0.5 + 0.16 * column, z_top + half_height)
        pose = Pose(np.array(position), quat_from_yaw(float(rng.uniform(-0.3, 0.3))))
        objects.append(SceneObject(f"o{index}", primitive, pose, mass_kg=0.2))
        z_top += 2 * half_height
        x_shift += float(rng.uniform(-0.03, 0.03))
    return Scene(table, tuple(objects))


def benchmark_support(
    n_objects: int = 10, samples: int = 100, seed: int = 0, repeats: int = 5
) -> dict:
    """Median wall time of `probabilistic_support` on `benchmark_scene` (sampling included)."""
    scene = benchmark_scene(n_objects, np.random.default_rng(seed))
    distributions = {o.name: GaussianGeometry.from_object(o, BENCH_NOISE) for o in scene.objects}
    times_s, estimate = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        estimate = probabilistic_support(
            scene.table, distributions, np.random.default_rng(seed), samples
        )
        times_s.append(time.perf_counter() - start)
    edges = int((estimate.probability > 0.0).sum()) if estimate is not None else 0
    return {
        "n_objects": n_objects,
        "samples": samples,
        "repeats": repeats,
        "median_s": float(np.median(times_s)),
        "min_s": float(np.min(times_s)),
        "edges_with_p_above_0": edges,
    }
