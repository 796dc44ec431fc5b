"""Synthetic single-view point clouds of posed primitives, for tests and evaluation.

Points are drawn on the surface with the density a depth camera at `camera_position_m`
would give (proportional to cos θ / distance², θ between the surface normal and the
view ray), only where the surface faces the camera — for a convex primitive exactly
the visible part (no other objects occlude it). Noise is added along the view ray.
"""

import numpy as np

from perception.errors import InputError
from perception.pose import Pose
from perception.primitives import Box, Cylinder, Primitive, Sphere


def surface_samples(
    primitive: Primitive, count: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Uniform samples (count, 3) on the primitive's surface in its own frame, with
    outward unit normals (count, 3)."""
    if isinstance(primitive, Sphere):
        normals = rng.normal(size=(count, 3))
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        return normals * primitive.radius_m, normals
    if isinstance(primitive, Box):
        size = np.asarray(primitive.size_m, dtype=float)
        areas = np.array([size[1] * size[2], size[0] * size[2], size[0] * size[1]])
        face = rng.choice(6, size=count, p=np.repeat(areas, 2) / (2 * areas.sum()))
        axis, sign = face // 2, np.where(face % 2 == 0, 1.0, -1.0)
        points = (rng.random((count, 3)) - 0.5) * size
        points[np.arange(count), axis] = sign * size[axis] / 2.0
        normals = np.zeros((count, 3))
        normals[np.arange(count), axis] = sign
        return points, normals
    if isinstance(primitive, Cylinder):
        r, h = primitive.radius_m, primitive.height_m
        areas = np.array([2 * np.pi * r * h, np.pi * r**2, np.pi * r**2])
        part = rng.choice(3, size=count, p=areas / areas.sum())
        angle = rng.random(count) * 2 * np.pi
        radial = np.column_stack([np.cos(angle), np.sin(angle), np.zeros(count)])
        on_cap = part > 0
        cap_radius = r * np.sqrt(rng.random(count))
        points = np.where(on_cap[:, None], radial * cap_radius[:, None], radial * r)
        cap_sign = np.where(part == 1, 1.0, -1.0)
        points[:, 2] = np.where(on_cap, cap_sign * h / 2.0, (rng.random(count) - 0.5) * h)
        normals = np.where(on_cap[:, None], np.array([0.0, 0.0, 1.0]) * cap_sign[:, None], radial)
        return points, normals
    raise InputError(
        f"unsupported primitive {type(primitive).__name__}; expected Box, Cylinder or Sphere"
    )


def visible_surface_points(
    primitive: Primitive,
    pose: Pose,
    camera_position_m: np.ndarray,
    n_points: int,
    rng: np.random.Generator,
    noise_std_m: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """`n_points` world points (n_points, 3) on the part of the posed primitive facing
    the camera, and their true outward normals (n_points, 3); noise_std_m is the
    standard deviation of Gaussian noise along each view ray."""
    camera = np.asarray(camera_position_m, dtype=float)
    if n_points < 1 or noise_std_m < 0.0:
        raise InputError(f"need n_points >= 1 and noise_std_m >= 0, got {n_points}, {noise_std_m}")
    rotation = pose.rotation
    kept_points, kept_normals, total = [], [], 0
    for _ in range(50):
        local_points, local_normals = surface_samples(primitive, 4 * n_points + 64, rng)
        points = pose.transform_points(local_points)
        normals = local_normals @ rotation.T
        to_camera = camera - points
        distance = np.linalg.norm(to_camera, axis=1)
        cosine = np.einsum("ni,ni->n", normals, to_camera) / distance
        density = np.clip(cosine, 0.0, None) / distance**2
        accept = rng.random(len(points)) * (1.0 / np.min(distance) ** 2) < density
        kept_points.append(points[accept])
        kept_normals.append(normals[accept])
        total += int(accept.sum())
        if total >= n_points:
            break
    if total == 0:
        raise InputError("no surface of the primitive faces the camera")
    points = np.concatenate(kept_points)[:n_points]
    normals = np.concatenate(kept_normals)[:n_points]
    if noise_std_m > 0.0:
        rays = points - camera
        rays /= np.linalg.norm(rays, axis=1, keepdims=True)
        points = points + rays * rng.normal(scale=noise_std_m, size=(len(points), 1))
    return points, normals
