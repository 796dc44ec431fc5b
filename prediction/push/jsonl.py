"""Push JSONL (docs/DESIGN.md §4): one push per line in, one line of resulting poses out.

In:  {"objects": [{"name", "shape", "size", "pos", "quat" | "yaw", "mass",
                   "friction"?, "com_offset"?}], "push": {"direction", "end"},
      "table": {"top_z"}?}
Out: {"objects": [{"name", "pos", "quat"}]} in the input's object order.
Without `table.top_z` the table top is at the lowest object's bottom. Bad input raises
`InputError` naming the file, the line and the field.
"""

import json
import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from shapely.ops import unary_union

from perception.errors import InputError
from perception.limits import FRICTION, MASS_KG, MAX_COORDINATE_M, OBJECT_EXTENT_M
from perception.pose import Pose
from perception.primitives import SHAPES, primitive_from_size
from perception.rotations import quat_from_yaw
from perception.scene import DEFAULT_FRICTION, Scene, SceneObject, Table
from prediction.push.trajectory import PushAction

SIZE_LENGTHS = {"box": 3, "cylinder": 2, "sphere": 1}
TABLE_MARGIN_M = 0.5
"""The table reaches this far beyond the objects and the push endpoint on every side."""
TABLE_THICKNESS_M = 0.04
QUAT_NORM_TOLERANCE = 0.01
"""A quaternion this close to unit norm is normalised; one further off is refused."""
COORDINATES = (-MAX_COORDINATE_M, MAX_COORDINATE_M)
TABLE_TOLERANCE_M = 0.002
"""How far an object may reach below `table.top_z` (rounded figures)."""

_LINE_KEYS = {"objects", "push", "table"}
_OBJECT_KEYS = {"name", "shape", "size", "pos", "quat", "yaw", "mass", "friction", "com_offset"}


@dataclass(frozen=True)
class PushCase:
    """One line: a scene at rest and the push to make in it."""

    line: int
    scene: Scene
    action: PushAction


class _Line:
    """Field readers that report `where: field: problem`."""

    def __init__(self, where: str) -> None:
        self.where = where

    def fail(self, field: str, problem: str) -> InputError:
        return InputError(f"{self.where}: {field}: {problem}")

    def mapping(self, value: Any, field: str, keys: set[str], required: set[str]) -> dict:
        if not isinstance(value, dict):
            raise self.fail(field, f"expected an object, got {json.dumps(value)}")
        unknown = sorted(set(value) - keys)
        if unknown:
            raise self.fail(field, f"unknown key(s) {unknown}; expected {sorted(keys)}")
        missing = sorted(required - set(value))
        if missing:
            raise self.fail(field, f"missing key(s) {missing}")
        return value

    def number(self, value: Any, field: str,
               bounds: tuple[float, float] = COORDINATES) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float) or \
                not math.isfinite(value):
            raise self.fail(field, f"expected a finite number, got {json.dumps(value)}")
        if not bounds[0] <= value <= bounds[1]:
            raise self.fail(field, f"expected a number in [{bounds[0]:g}, {bounds[1]:g}], "
                            f"got {value}")
        return float(value)

    def vector(self, value: Any, field: str, length: int,
               bounds: tuple[float, float] = COORDINATES) -> np.ndarray:
        if not isinstance(value, list) or len(value) != length:
            raise self.fail(field, f"expected a list of {length} numbers, got {json.dumps(value)}")
        return np.array([self.number(v, f"{field}[{i}]", bounds) for i, v in enumerate(value)])

    def unit_quat(self, value: Any, field: str) -> np.ndarray:
        quat = self.vector(value, field, 4)
        norm = float(np.linalg.norm(quat))
        if abs(norm - 1.0) > QUAT_NORM_TOLERANCE:
            raise self.fail(field, f"expected a unit quaternion [w, x, y, z], got norm {norm:.4g}")
        return quat / norm


def _parse_object(reader: _Line, value: Any, field: str) -> SceneObject:
    obj = reader.mapping(value, field, _OBJECT_KEYS, {"name", "shape", "size", "pos", "mass"})
    name = obj["name"]
    if not isinstance(name, str) or not name:
        raise reader.fail(f"{field}.name", f"expected a non-empty string, got {json.dumps(name)}")
    shape = obj["shape"]
    if shape not in SHAPES:
        raise reader.fail(f"{field}.shape",
                          f"unknown shape {json.dumps(shape)}; expected one of {', '.join(SHAPES)}")
    size = reader.vector(obj["size"], f"{field}.size", SIZE_LENGTHS[shape], OBJECT_EXTENT_M)
    position = reader.vector(obj["pos"], f"{field}.pos", 3)
    if "quat" in obj and "yaw" in obj:
        raise reader.fail(field, "give either quat or yaw, not both")
    if "quat" in obj:
        quat = reader.unit_quat(obj["quat"], f"{field}.quat")
    else:
        quat = quat_from_yaw(reader.number(obj.get("yaw", 0.0), f"{field}.yaw"))
    primitive = primitive_from_size(shape, list(size))
    half = np.asarray(primitive.bounding_size_m) / 2
    com_offset = reader.vector(obj.get("com_offset", [0.0, 0.0, 0.0]), f"{field}.com_offset", 3)
    if (np.abs(com_offset) > half + 1e-9).any():
        raise reader.fail(f"{field}.com_offset", "expected a point inside the object, |x|, |y|, "
                          f"|z| <= {[round(float(h), 4) for h in half]}, got {com_offset.tolist()}")
    friction = obj.get("friction")
    return SceneObject(
        name=name, primitive=primitive, pose=Pose(position, quat),
        mass_kg=reader.number(obj["mass"], f"{field}.mass", MASS_KG),
        friction=DEFAULT_FRICTION if friction is None
        else reader.number(friction, f"{field}.friction", FRICTION),
        com_offset_m=tuple(com_offset),
    )


def parse_push_line(text: str, where: str, line: int = 0) -> PushCase:
    """One JSONL line as a scene and a push; `where` prefixes error messages."""
    reader = _Line(where)
    try:
        value = json.loads(text)
    except json.JSONDecodeError as error:
        raise InputError(f"{where}: malformed JSON: {error.msg} at column {error.colno}") from None
    value = reader.mapping(value, "line", _LINE_KEYS, {"objects", "push"})
    if not isinstance(value["objects"], list) or not value["objects"]:
        raise reader.fail("objects", "expected a non-empty list of objects")
    objects = [_parse_object(reader, o, f"objects[{i}]") for i, o in enumerate(value["objects"])]
    names = [o.name for o in objects]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise reader.fail("objects", f"duplicate name(s) {duplicates}")
    push = reader.mapping(value["push"], "push", {"direction", "end"}, {"direction", "end"})
    direction = reader.vector(push["direction"], "push.direction", 3)
    if np.hypot(direction[0], direction[1]) < 1e-9 or abs(direction[2]) > 1e-9:
        raise reader.fail("push.direction", "expected a non-zero horizontal vector "
                          f"[dx, dy, 0], got {json.dumps(push['direction'])}")
    end = reader.vector(push["end"], "push.end", 3)
    if "table" in value:
        table = reader.mapping(value["table"], "table", {"top_z"}, {"top_z"})
        top_z = reader.number(table["top_z"], "table.top_z")
        low = [o.name for o in objects if o.bottom_z_m < top_z - TABLE_TOLERANCE_M]
        if low:
            raise reader.fail("table.top_z", f"found {top_z}, above the bottom of {low}; "
                              "expected objects on or above the table")
    else:
        top_z = min(o.bottom_z_m for o in objects)
    return PushCase(line, Scene(_table_under(objects, end, top_z), tuple(objects)),
                    PushAction(direction, end))


def _table_under(objects: list[SceneObject], end_m: np.ndarray, top_z_m: float) -> Table:
    """A table reaching `TABLE_MARGIN_M` beyond the objects and the endpoint."""
    x0, y0, x1, y1 = unary_union([o.footprint() for o in objects]).bounds
    x0, x1 = min(x0, end_m[0]) - TABLE_MARGIN_M, max(x1, end_m[0]) + TABLE_MARGIN_M
    y0, y1 = min(y0, end_m[1]) - TABLE_MARGIN_M, max(y1, end_m[1]) + TABLE_MARGIN_M
    return Table((x1 - x0, y1 - y0, TABLE_THICKNESS_M), top_z_m, ((x0 + x1) / 2, (y0 + y1) / 2))


def read_pushes(path: Path) -> Iterator[PushCase]:
    """The pushes of a JSONL file (blank lines skipped; line numbers count from 1)."""
    try:
        text = path.read_text()
    except OSError as error:
        raise InputError(f"{path}: cannot read ({error.strerror})") from None
    for number, line in enumerate(text.splitlines(), start=1):
        if line.strip():
            yield parse_push_line(line, f"{path}:{number}", number)


def result_line(scene: Scene, qpos_after: np.ndarray) -> str:
    """The output line for the objects of `scene` at `qpos_after` (N, 7)."""
    return json.dumps({"objects": [
        {"name": obj.name, "pos": [float(v) for v in q[:3]], "quat": [float(v) for v in q[3:]]}
        for obj, q in zip(scene.objects, qpos_after, strict=True)
    ]})


def write_result_lines(lines: list[str], output: Path | None) -> None:
    """Writes output lines to `output`, or to standard output when it is None."""
    import sys

    text = "".join(line + "\n" for line in lines)
    if output is None:
        sys.stdout.write(text)
    else:
        output.write_text(text)
