"""A small reader (and writer) of labelled PCD point clouds (PCL's .pcd, versions 0.6-0.7).

Supported: `DATA ascii` and `DATA binary` (little-endian, row-major), any fields with TYPE
F/I/U of SIZE 1, 2, 4 or 8 and COUNT >= 1, organized (HEIGHT > 1) or not. The fields `x`,
`y`, `z` and a label field (`label`, else `l`, case-insensitive) are read; others (`rgb`,
`rgba`, normals, padding `_`) are skipped. Points with a non-finite coordinate (the NaNs of
organized clouds) are dropped. Not supported: `DATA binary_compressed` (LZF); convert such
files first, e.g. with PCL's `pcl_convert_pcd_ascii_binary in.pcd out.pcd 1`.
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from perception.errors import InputError

_TYPES = {("F", 4): "<f4", ("F", 8): "<f8", ("I", 1): "<i1", ("I", 2): "<i2",
          ("I", 4): "<i4", ("I", 8): "<i8", ("U", 1): "<u1", ("U", 2): "<u2",
          ("U", 4): "<u4", ("U", 8): "<u8"}
_HEADER_KEYS = ("VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT",
                "POINTS", "DATA")


@dataclass(frozen=True)
class LabeledCloud:
    """Points (N, 3) in the file's units and their integer labels (N,)."""

    points: np.ndarray
    labels: np.ndarray


def _header(path: Path, raw: bytes) -> tuple[dict[str, list[str]], int]:
    """Header entries and the byte offset where the data start."""
    entries: dict[str, list[str]] = {}
    offset = 0
    while offset < len(raw):
        end = raw.find(b"\n", offset)
        end = len(raw) if end < 0 else end
        line = raw[offset:end].decode("ascii", errors="replace").strip()
        offset = end + 1
        if not line or line.startswith("#"):
            continue
        key, *values = line.split()
        if key.upper() not in _HEADER_KEYS:
            raise InputError(f"{path}: unknown PCD header line {line!r}; expected one of "
                             f"{', '.join(_HEADER_KEYS)}")
        entries[key.upper()] = values
        if key.upper() == "DATA":
            return entries, offset
    raise InputError(f"{path}: no DATA line; not a PCD file")


def _count(path: Path, key: str, text: str) -> int:
    """A header number that counts something (SIZE, COUNT, WIDTH, HEIGHT, POINTS): an
    integer >= 0, or an InputError naming it."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise InputError(f"{path}: PCD header {key} {text!r}; expected an integer >= 0")
    return value


def _points_announced(path: Path, entries: dict[str, list[str]]) -> int:
    if "POINTS" in entries:
        return _count(path, "POINTS", (entries["POINTS"] or ["?"])[0])
    width = _count(path, "WIDTH", (entries.get("WIDTH") or ["?"])[0])
    return width * _count(path, "HEIGHT", (entries.get("HEIGHT") or ["1"])[0])


def _dtype(path: Path, entries: dict[str, list[str]]) -> np.dtype:
    fields = entries.get("FIELDS")
    if not fields:
        raise InputError(f"{path}: PCD header has no FIELDS")
    sizes = entries.get("SIZE", [])
    types = entries.get("TYPE", [])
    counts = entries.get("COUNT", ["1"] * len(fields))
    if not (len(sizes) == len(types) == len(counts) == len(fields)):
        raise InputError(f"{path}: FIELDS, SIZE, TYPE and COUNT differ in length")
    layout = []
    for index, (name, size, kind, count) in enumerate(zip(fields, sizes, types, counts,
                                                          strict=True)):
        key = (kind.upper(), _count(path, "SIZE", size))
        if key not in _TYPES:
            raise InputError(f"{path}: field {name!r} has TYPE {kind} SIZE {size}; supported: "
                             f"{sorted(f'{t}{s}' for t, s in _TYPES)}")
        unique = f"{name.lower()}#{index}" if name == "_" else name.lower()
        width = _count(path, "COUNT", count)
        if not 1 <= width <= 64:
            raise InputError(f"{path}: field {name!r} has COUNT {count}; expected 1 to 64")
        layout.append((unique, _TYPES[key], (width,) if width > 1 else ()))
    try:
        return np.dtype(layout)
    except (ValueError, TypeError) as error:  # e.g. a field named twice
        raise InputError(f"{path}: PCD FIELDS {fields} do not make a record ({error})") from None


def read_labeled_pcd(path: Path) -> LabeledCloud:
    """Reads x, y, z and the label of every finite point of a PCD file."""
    try:
        raw = Path(path).read_bytes()
    except OSError as error:
        raise InputError(f"{path}: cannot read ({error.strerror})") from None
    entries, offset = _header(path, raw)
    dtype = _dtype(path, entries)
    names = dtype.names or ()
    missing = [axis for axis in "xyz" if axis not in names]
    label_field = next((name for name in ("label", "l") if name in names), None)
    if missing or label_field is None:
        raise InputError(f"{path}: PCD fields {list(names)} lack "
                         f"{missing + ([] if label_field else ['label'])}; expected x y z and "
                         "label (e.g. PCL's XYZRGBL)")
    count = _points_announced(path, entries)
    mode = entries["DATA"][0].lower() if entries["DATA"] else ""
    if mode == "binary":
        if len(raw) - offset < count * dtype.itemsize:
            raise InputError(f"{path}: {count} points of {dtype.itemsize} bytes announced, "
                             f"{len(raw) - offset} bytes of data found")
        table = np.frombuffer(raw, dtype=dtype, count=count, offset=offset)
    elif mode == "ascii":
        table = _ascii_rows(path, raw[offset:], dtype, count)
    else:
        raise InputError(f"{path}: DATA {mode or '?'} is not supported; supported: ascii, "
                         "binary (convert binary_compressed with pcl_convert_pcd_ascii_binary)")
    points = np.column_stack([table[axis].astype(float) for axis in "xyz"]).reshape(-1, 3)
    labels = np.asarray(table[label_field]).reshape(len(table), -1)[:, 0].astype(np.int64)
    finite = np.all(np.isfinite(points), axis=1)
    return LabeledCloud(points[finite], labels[finite])


def _ascii_rows(path: Path, text: bytes, dtype: np.dtype, count: int) -> np.ndarray:
    widths = [int(np.prod(dtype[name].shape)) if dtype[name].shape else 1
              for name in dtype.names or ()]
    lines = [line.split() for line in text.decode("ascii", errors="replace").splitlines()
             if line.strip()]
    if len(lines) < count:
        raise InputError(f"{path}: {count} points announced, {len(lines)} rows found")
    table = np.zeros(count, dtype=dtype)
    values = np.array([row[:sum(widths)] for row in lines[:count]], dtype=object)
    if values.ndim != 2 or values.shape[1] != sum(widths):
        raise InputError(f"{path}: ascii rows must hold {sum(widths)} values each")
    column = 0
    for name, width in zip(dtype.names or (), widths, strict=True):
        kind = dtype[name].base
        try:
            block = values[:, column:column + width].astype(float)
        except ValueError as error:
            raise InputError(f"{path}: field {name!r}: {error}; expected numbers") from None
        with np.errstate(invalid="ignore", over="ignore"):  # NaN labels: dropped with their point
            table[name] = block.reshape(table[name].shape).astype(kind)
        column += width
    return table


def write_labeled_pcd(path: Path, points: np.ndarray, labels: np.ndarray,
                      binary: bool = True, rgb: np.ndarray | None = None) -> None:
    """Writes points (N, 3) and labels (N,) as PCD (fields x y z [rgb] label, float32 and
    uint32), ascii or binary; `rgb` (N,) packs colours as PCL does (uint32 0xRRGGBB)."""
    points = np.asarray(points, dtype=np.float32).reshape(-1, 3)
    fields = [("x", "<f4"), ("y", "<f4"), ("z", "<f4")]
    if rgb is not None:
        fields.append(("rgb", "<u4"))
    fields.append(("label", "<u4"))
    table = np.zeros(len(points), dtype=np.dtype(fields))
    for i, axis in enumerate("xyz"):
        table[axis] = points[:, i]
    if rgb is not None:
        table["rgb"] = np.asarray(rgb, dtype=np.uint32)
    table["label"] = np.asarray(labels, dtype=np.uint32)
    names = " ".join(name for name, _ in fields)
    header = (
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
        f"FIELDS {names}\nSIZE {' '.join('4' for _ in fields)}\n"
        f"TYPE {' '.join('F' if t == '<f4' else 'U' for _, t in fields)}\n"
        f"COUNT {' '.join('1' for _ in fields)}\nWIDTH {len(points)}\nHEIGHT 1\n"
        f"VIEWPOINT 0 0 0 1 0 0 0\nPOINTS {len(points)}\nDATA {'binary' if binary else 'ascii'}\n"
    )
    with open(path, "wb") as file:
        file.write(header.encode("ascii"))
        if binary:
            file.write(table.tobytes())
        else:
            for row in table:
                file.write((" ".join(f"{value}" for value in row.tolist()) + "\n").encode())
