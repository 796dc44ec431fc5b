"""The interface every geometric primitive implements."""

import abc

import numpy as np
import shapely
from shapely.geometry import Polygon

from perception.pose import Pose


class Primitive(abc.ABC):
    """A solid shape in its own frame (centred at the origin)."""

    shape: str
    """`box`, `cylinder` or `sphere`: the scenario file's name of the shape."""

    @property
    @abc.abstractmethod
    def volume_m3(self) -> float: ...

    @property
    @abc.abstractmethod
    def bounding_radius_m(self) -> float:
        """Radius of the smallest origin-centred sphere holding the shape."""

    @property
    @abc.abstractmethod
    def bounding_size_m(self) -> tuple[float, float, float]:
        """Full extents of the shape's bounding box along its local x, y, z."""

    @abc.abstractmethod
    def half_height_m(self, rotation: np.ndarray) -> float:
        """Distance from the centre down to the lowest point when rotated by `rotation`."""

    @abc.abstractmethod
    def surface_points_m(self, resolution: int = 24) -> np.ndarray:
        """Points (N, 3) on the surface whose convex hull approximates the shape."""

    @abc.abstractmethod
    def mujoco_size(self) -> list[float]:
        """MuJoCo geom `size` (half extents for boxes)."""

    @abc.abstractmethod
    def to_size_list(self) -> list[float]:
        """The scenario file's `size` of this shape."""

    def footprint(self, pose: Pose) -> Polygon:
        """Projection of the posed shape onto the ground plane (thesis Alg. 2)."""
        points_xy = pose.transform_points(self.surface_points_m())[:, :2]
        return shapely.convex_hull(shapely.MultiPoint(points_xy))
