"""Primitive types the camera contradicts (a free-space check of P(t | o)).

RANSAC scores a type by how well its surface fits the visible points. A few points on one flat
face fit a sphere or a cylinder of half a metre almost as well as the box they belong to, and
the Boltzmann weights of the fitting errors may then prefer it (thesis eq. 3.5). Such a
primitive is contradicted by the rest of the depth image: most of its volume lies where the
camera saw through to a surface farther away (free space), or inside the table, which is
solid. Where the mean primitive of a type has more than the resting prior's
`max_free_fraction` of its interior test points seen as free (the resting prior's
`free_space_depth_m`) or below the table top, the type gets probability 0 and the others are
renormalized; where every type is contradicted, the least contradicted one is kept.
"""

from dataclasses import dataclass

import numpy as np
import shapely

from perception.fitting import ProbabilisticObject
from perception.pose import Pose
from perception.primitives import Cylinder, Primitive, Sphere
from perception.scene import Table
from perception.support.depth_view import Views

GRID = np.linspace(-0.45, 0.45, 7)
"""Interior test points: this grid of fractions of the primitive's local bounding box."""


@dataclass(frozen=True)
class FreeSpaceTest:
    """The resting prior's free-space thresholds."""

    free_space_depth_m: float
    max_free_fraction: float


def interior_points_m(primitive: Primitive, pose: Pose) -> np.ndarray:
    """World points (N, 3) of a grid inside the posed primitive, 5 % of its extent or more
    away from its surface."""
    extent = np.asarray(primitive.bounding_size_m, dtype=float)
    local = np.stack(np.meshgrid(GRID, GRID, GRID, indexing="ij"), axis=-1).reshape(-1, 3)
    if isinstance(primitive, Cylinder):
        local = local[np.hypot(local[:, 0], local[:, 1]) <= 0.45]
    elif isinstance(primitive, Sphere):
        local = local[np.linalg.norm(local, axis=1) <= 0.45]
    return pose.transform_points(local * extent)


def violation_fraction(primitive: Primitive, pose: Pose, table: Table, view: Views,
                       test: FreeSpaceTest) -> float:
    """The fraction of the posed primitive's tested interior points (seen, or inside the
    table) that the camera saw as free space or that lie inside the table; 0 if none."""
    points = interior_points_m(primitive, pose)
    if len(points) == 0:
        return 0.0
    seen, free = view.seen_and_free(points, test.free_space_depth_m)
    in_table = (points[:, 2] < table.top_z_m - test.free_space_depth_m) & shapely.contains_xy(
        table.top_polygon(), points[:, 0], points[:, 1])
    tested = int((seen | in_table).sum())
    return int((free | in_table).sum()) / tested if tested else 0.0


def contradicted(primitive: Primitive, pose: Pose, table: Table, view: Views,
                 test: FreeSpaceTest) -> bool:
    """Whether the camera contradicts the posed primitive: more than `max_free_fraction` of
    its interior seen as free space or lying inside the table."""
    return violation_fraction(primitive, pose, table, view, test) > test.max_free_fraction


def consistent_types(fitted: ProbabilisticObject, table: Table, view: Views,
                     test: FreeSpaceTest) -> ProbabilisticObject:
    """The object with the types whose mean primitive the camera contradicts set to
    probability 0 (the others renormalized); where it contradicts all of them, only the
    least contradicted type is kept; unchanged where it contradicts none."""
    probabilities = dict(fitted.type_probabilities)
    fractions = {shape: violation_fraction(*fitted.mean_primitive(shape), table, view, test)
                 for shape, p in probabilities.items() if p > 0.0}
    kept = {shape: probabilities[shape] for shape, fraction in fractions.items()
            if fraction <= test.max_free_fraction}
    if len(kept) == len(fractions):
        return fitted
    if not kept:
        least = min(fractions, key=fractions.__getitem__)
        kept = {least: 1.0}
    total = sum(kept.values())
    return ProbabilisticObject({shape: kept.get(shape, 0.0) / total for shape in probabilities},
                               fitted.gaussians)
