"""Geometric primitives: box, cylinder, sphere."""

from perception.primitives.base import Primitive
from perception.primitives.box import Box
from perception.primitives.cylinder import Cylinder
from perception.primitives.sphere import Sphere

SHAPES = ("box", "cylinder", "sphere")


def primitive_from_size(shape: str, size: list[float]) -> Primitive:
    """The primitive a scenario file's `shape` and `size` describe (validated by the caller)."""
    if shape == "box":
        return Box(size_m=(float(size[0]), float(size[1]), float(size[2])))
    if shape == "cylinder":
        return Cylinder(radius_m=float(size[0]), height_m=float(size[1]))
    return Sphere(radius_m=float(size[0]))


__all__ = ["SHAPES", "Box", "Cylinder", "Primitive", "Sphere", "primitive_from_size"]
