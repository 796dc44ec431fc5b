"""Physical-sense checks of a parsed scenario file that need more than one field (DESIGN.md §3).

The schema (`planner.scenario.scenario_schema`) has already refused NaN, infinity and values out of
their single-field bounds; here the table's legs, the sizes per shape, unit quaternions and
centres of mass are checked, each refusal naming the key path and the bound.
"""

import numpy as np

from perception.limits import OBJECT_EXTENT_M
from planner.scenario.scenario_schema import (
    MAX_HEIGHT_ABOVE_TABLE_M,
    MIN_LEG_M,
    TABLE_EXTENT_M,
    TABLE_THICKNESS_M,
    ObjectFile,
    TableFile,
)
from planner.scenario.yaml_source import YamlSource

SIZE_MEANING = {
    "box": (3, "box extents along its x, y, z in m"),
    "cylinder": (2, "cylinder [radius, height] in m"),
    "sphere": (1, "sphere [radius] in m"),
}
QUAT_NORM_TOLERANCE = 0.01
"""A quaternion whose norm is this close to 1 is normalised (rounded figures in a file);
one further off is refused as a likely typo."""


def _bounds(bounds: tuple[float, float]) -> str:
    return f"[{bounds[0]:g}, {bounds[1]:g}]"


def check_table(table: TableFile, source: YamlSource) -> None:
    """Extents and thickness within bounds, and legs of at least `MIN_LEG_M` under the top."""
    key = ("table", "size")
    for axis, extent in enumerate(table.size[:2]):
        if not TABLE_EXTENT_M[0] <= extent <= TABLE_EXTENT_M[1]:
            raise source.error((*key, axis), f"found {extent}, expected a table extent in m "
                               f"in {_bounds(TABLE_EXTENT_M)}")
    thickness = table.size[2]
    if not TABLE_THICKNESS_M[0] <= thickness <= TABLE_THICKNESS_M[1]:
        raise source.error((*key, 2), f"found {thickness}, expected the top's thickness in m "
                           f"in {_bounds(TABLE_THICKNESS_M)}")
    if table.top_z - thickness < MIN_LEG_M:
        raise source.error((*key, 2), f"found a top {thickness} m thick at top_z {table.top_z}, "
                           f"which leaves legs of {table.top_z - thickness:.3f} m; expected "
                           f"thickness <= top_z - {MIN_LEG_M:g}")


def check_size(index: int, item: ObjectFile, source: YamlSource) -> None:
    """As many entries as the shape needs, each within `OBJECT_EXTENT_M`."""
    count, meaning = SIZE_MEANING[item.shape]
    low, high = OBJECT_EXTENT_M
    if len(item.size) != count or not all(low <= s <= high for s in item.size):
        raise source.error(
            ("objects", index, "size"),
            f"found {item.size}, expected {count} number{'s' * (count > 1)} in "
            f"{_bounds(OBJECT_EXTENT_M)} ({meaning})",
        )


def unit_quat(index: int, item: ObjectFile, source: YamlSource) -> np.ndarray:
    """The object's quaternion [w, x, y, z], normalised; refused unless its norm is near 1."""
    quat = np.asarray(item.quat, dtype=float)
    norm = float(np.linalg.norm(quat))
    if abs(norm - 1.0) > QUAT_NORM_TOLERANCE:
        raise source.error(("objects", index, "quat"),
                           f"found {item.quat} of norm {norm:.4g}, expected a unit quaternion "
                           f"[w, x, y, z] (norm within {QUAT_NORM_TOLERANCE:g} of 1)")
    return quat / norm


def check_com_offset(index: int, item: ObjectFile, half_extents: np.ndarray,
                     source: YamlSource) -> None:
    """The centre of mass lies inside the object's bounding box."""
    offset = np.asarray(item.com_offset, dtype=float)
    if not np.isfinite(offset).all() or (np.abs(offset) > half_extents + 1e-9).any():
        raise source.error(("objects", index, "com_offset"),
                           f"found {item.com_offset}, expected a point inside the object: "
                           f"|x|, |y|, |z| <= {[round(float(h), 4) for h in half_extents]} m")


def check_height(index: int, z: float, top_z: float, source: YamlSource) -> None:
    """An object given as [x, y, z] is at most `MAX_HEIGHT_ABOVE_TABLE_M` above the top."""
    if z > top_z + MAX_HEIGHT_ABOVE_TABLE_M:
        raise source.error(("objects", index, "pos"),
                           f"found z = {z}, expected at most {MAX_HEIGHT_ABOVE_TABLE_M:g} m above "
                           f"the table top (z <= {top_z + MAX_HEIGHT_ABOVE_TABLE_M:g})")
