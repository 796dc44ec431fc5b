"""Concrete scene geometries: one posed primitive per object per Monte-Carlo sample."""

from dataclasses import dataclass

import numpy as np

from perception.errors import InputError
from perception.pose import Pose
from perception.primitives import Primitive
from perception.scene import TABLE, Scene, Table


@dataclass(frozen=True)
class PosedPrimitive:
    """A primitive placed in the world: one sample of an object's geometry."""

    primitive: Primitive
    pose: Pose


@dataclass(frozen=True)
class SceneSamples:
    """m sampled geometries of every object of a scene (thesis Alg. 3, repeated m times)."""

    table: Table
    names: tuple[str, ...]
    """Object names in scene order, without the table."""
    geometry: tuple[tuple[PosedPrimitive, ...], ...]
    """geometry[i][k]: object i in sample k; every object has the same number of samples."""

    def __post_init__(self) -> None:
        _validate_table(self.table)
        if len(self.geometry) != len(self.names):
            raise InputError(f"{len(self.names)} object names but {len(self.geometry)} geometries")
        if len(set(self.names)) != len(self.names):
            raise InputError(f"object names must be unique; got {list(self.names)}")
        if TABLE in self.names:
            raise InputError(f"{TABLE!r} is reserved for the table and cannot name an object")
        counts = {len(samples) for samples in self.geometry}
        if len(counts) > 1 or counts == {0}:
            raise InputError(f"every object needs the same number (>= 1) of samples; got {counts}")
        for name, samples in zip(self.names, self.geometry, strict=True):
            for k, posed in enumerate(samples):
                _validate_posed(f"{name} (sample {k})", posed)

    @classmethod
    def from_scene(cls, scene: Scene) -> "SceneSamples":
        """The scene's own geometry as a single sample."""
        geometry = tuple((PosedPrimitive(obj.primitive, obj.pose),) for obj in scene.objects)
        return cls(scene.table, tuple(scene.names), geometry)

    @property
    def sample_count(self) -> int:
        return len(self.geometry[0]) if self.geometry else 1

    @property
    def nodes(self) -> tuple[str, ...]:
        """Node names of the support relation: the table first, then the objects."""
        return (TABLE, *self.names)


def _validate_table(table: Table) -> None:
    values = np.array([*table.size_m, table.top_z_m, *table.center_xy_m], dtype=float)
    if not np.all(np.isfinite(values)) or min(table.size_m) <= 0.0:
        raise InputError(
            f"table needs finite values and positive size_m; got size_m={table.size_m}, "
            f"top_z_m={table.top_z_m}, center_xy_m={table.center_xy_m}"
        )


def _validate_posed(label: str, posed: PosedPrimitive) -> None:
    if not isinstance(posed.primitive, Primitive):
        raise InputError(f"{label}: expected a Primitive, got {type(posed.primitive).__name__}")
    position, quat = posed.pose.position_m, posed.pose.quat_wxyz
    if position.shape != (3,) or not np.all(np.isfinite(position)):
        raise InputError(f"{label}: pose position_m must be 3 finite numbers; got {position}")
    if quat.shape != (4,) or not np.all(np.isfinite(quat)):
        raise InputError(f"{label}: pose quat_wxyz must be a finite non-zero quaternion")
    size = np.asarray(posed.primitive.to_size_list(), dtype=float)
    if not np.all(np.isfinite(size)) or np.any(size <= 0.0):
        raise InputError(
            f"{label}: {posed.primitive.shape} size must be positive; got {list(size)}"
        )
