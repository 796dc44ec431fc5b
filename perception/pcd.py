"""Reading and writing PCD point cloud files (PCL's format, v0.5–0.7), e.g. the KIT-SR
dataset's `labeled.pcd` (thesis Appendix A).

Reads DATA `ascii`, `binary` and `binary_compressed` (LZF, fields stored one after another)
with any fields; `x y z` are required, `label` and `rgb` / `rgba` (PCL's packing: a 4-byte
field, F or U, whose bits are 0xAARRGGBB) are decoded when present; in ASCII an F colour
written as an unsigned integer (as PCL writes it) is read as those bits. Writes `ascii` or
`binary` with fields `x y z` (float32) and optionally `rgb` (packed, U 4, as Open3D writes
it) and `label` (U 4).
"""

import re
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from perception.errors import InputError

DATA_KINDS = ("ascii", "binary", "binary_compressed")
_TYPES = {("F", 4): "<f4", ("F", 8): "<f8", ("U", 1): "<u1", ("U", 2): "<u2",
          ("U", 4): "<u4", ("U", 8): "<u8", ("I", 1): "<i1", ("I", 2): "<i2",
          ("I", 4): "<i4", ("I", 8): "<i8"}
_COLOUR_FIELDS = ("rgb", "rgba")
LABEL_FIELDS = ("label", "l")
"""The fields read as labels, the first present (any case): PCL's XYZL and XYZRGBL."""


@dataclass(frozen=True)
class PcdCloud:
    """The contents of a PCD file; rows with NaN coordinates (organised clouds) are kept."""

    points_m: np.ndarray
    """(N, 3) float64 x, y, z."""
    labels: np.ndarray | None
    """(N,) int64 `label` field, if any."""
    rgb: np.ndarray | None
    """(N, 3) uint8 colours from an `rgb` / `rgba` field, if any."""
    width: int
    height: int
    viewpoint: tuple[float, ...] = (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
    """Sensor pose: translation x y z and quaternion w x y z (the VIEWPOINT line)."""
    fields: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    """Every field by name, as stored ((N,) or (N, COUNT))."""

    def finite(self) -> "PcdCloud":
        """The cloud without rows whose coordinates are not finite."""
        keep = np.all(np.isfinite(self.points_m), axis=1)
        return PcdCloud(
            self.points_m[keep], None if self.labels is None else self.labels[keep],
            None if self.rgb is None else self.rgb[keep], int(keep.sum()), 1, self.viewpoint,
            MappingProxyType({k: v[keep] for k, v in self.fields.items()}),
        )


@dataclass(frozen=True)
class _Header:
    fields: tuple[str, ...]
    sizes: tuple[int, ...]
    types: tuple[str, ...]
    counts: tuple[int, ...]
    width: int
    height: int
    viewpoint: tuple[float, ...]
    points: int
    data: str

    def dtype(self, path: Path) -> np.dtype:
        entries = []
        for k, (name, size, kind, count) in enumerate(
                zip(self.fields, self.sizes, self.types, self.counts, strict=True)):
            if (kind, size) not in _TYPES:
                raise InputError(f"{path}: field {name!r} has TYPE {kind} SIZE {size}; expected "
                                 f"one of {sorted(set(_TYPES))}")
            label = name if name != "_" else f"_padding{k}"
            entries.append((label, _TYPES[(kind, size)], (count,)) if count > 1
                           else (label, _TYPES[(kind, size)]))
        return np.dtype(entries)


def _parse_header(raw: bytes, path: Path) -> tuple[_Header, int]:
    """The header and the offset of the first data byte."""
    values: dict[str, list[str]] = {}
    offset = 0
    while True:
        end = raw.find(b"\n", offset)
        if end < 0:
            raise InputError(f"{path}: no DATA line; not a PCD file?")
        line = raw[offset:end].decode("ascii", errors="replace").strip()
        offset = end + 1
        if not line or line.startswith("#"):
            continue
        key, *rest = line.split()
        values[key.upper()] = rest
        if key.upper() == "DATA":
            break
    for key in ("FIELDS", "SIZE", "TYPE", "WIDTH", "POINTS", "DATA"):
        if key not in values and not (key == "POINTS" and "WIDTH" in values):
            raise InputError(f"{path}: header has no {key} line")
    try:
        fields = tuple(values["FIELDS"])
        sizes = tuple(int(v) for v in values["SIZE"])
        counts = tuple(int(v) for v in values.get("COUNT", ["1"] * len(fields)))
        width = int(values["WIDTH"][0])
        height = int(values.get("HEIGHT", ["1"])[0])
        points = int(values["POINTS"][0]) if "POINTS" in values else width * height
        viewpoint = tuple(float(v) for v in values.get("VIEWPOINT", ["0", "0", "0", "1", "0",
                                                                     "0", "0"]))
    except (ValueError, IndexError) as error:
        raise InputError(f"{path}: malformed header ({error})") from None
    types = tuple(v.upper() for v in values["TYPE"])
    if not len(fields) == len(sizes) == len(types) == len(counts):
        raise InputError(f"{path}: FIELDS, SIZE, TYPE and COUNT differ in length")
    data = values["DATA"][0].lower() if values["DATA"] else ""
    if data not in DATA_KINDS:
        raise InputError(f"{path}: DATA {data!r}; expected one of {list(DATA_KINDS)}")
    if points < 0 or len(viewpoint) != 7:
        raise InputError(f"{path}: malformed POINTS or VIEWPOINT line")
    return _Header(fields, sizes, types, counts, width, height, viewpoint, points, data), offset


def lzf_decompress(data: bytes, size: int) -> bytes:
    """LZF (liblzf) decompression of `data` into exactly `size` bytes."""
    out = bytearray(size)
    i = o = 0
    try:
        while i < len(data):
            control = data[i]
            i += 1
            if control < 32:  # a literal run of control + 1 bytes
                length = control + 1
                if i + length > len(data) or o + length > size:
                    raise IndexError
                out[o:o + length] = data[i:i + length]
                i += length
                o += length
                continue
            length = control >> 5
            if length == 7:
                length += data[i]
                i += 1
            reference = o - ((control & 0x1F) << 8) - data[i] - 1
            i += 1
            length += 2
            if reference < 0 or o + length > size:
                raise IndexError
            while length > 0:  # overlapping back-references repeat the pattern
                chunk = min(length, o - reference)
                out[o:o + chunk] = out[reference:reference + chunk]
                o += chunk
                reference += chunk
                length -= chunk
    except IndexError:
        raise InputError("corrupt LZF data in binary_compressed PCD") from None
    if o != size:
        raise InputError(f"binary_compressed PCD: decompressed {o} bytes, expected {size}")
    return bytes(out)


def _records(raw: bytes, offset: int, header: _Header, dtype: np.dtype, path: Path) -> np.ndarray:
    n = header.points
    if header.data == "binary":
        if len(raw) - offset < n * dtype.itemsize:
            raise InputError(f"{path}: binary data holds {len(raw) - offset} bytes, expected "
                             f"{n * dtype.itemsize} ({n} points)")
        return np.frombuffer(raw, dtype=dtype, count=n, offset=offset)
    if header.data == "binary_compressed":
        if len(raw) - offset < 8:
            raise InputError(f"{path}: binary_compressed data is truncated")
        compressed, size = np.frombuffer(raw, dtype="<u4", count=2, offset=offset)
        if size != n * dtype.itemsize:
            raise InputError(f"{path}: binary_compressed holds {size} bytes, expected "
                             f"{n * dtype.itemsize}")
        flat = lzf_decompress(raw[offset + 8:offset + 8 + int(compressed)], int(size))
        records = np.zeros(n, dtype=dtype)
        start = 0
        for name in dtype.names:  # field-major: all of one field, then the next
            sub = dtype.fields[name][0]
            records[name] = np.frombuffer(flat, dtype=sub, count=n, offset=start)
            start += n * sub.itemsize
        return records
    return _ascii_records(raw[offset:].decode("ascii", errors="replace"), header, dtype, path)


def _ascii_records(text: str, header: _Header, dtype: np.dtype, path: Path) -> np.ndarray:
    rows = [line.split() for line in text.splitlines() if line.strip()]
    width = sum(header.counts)
    if len(rows) < header.points or any(len(r) != width for r in rows[:header.points]):
        raise InputError(f"{path}: ASCII data has {len(rows)} rows (expected {header.points}) "
                         f"or rows without {width} values")
    try:
        values = np.array(rows[:header.points], dtype=float).reshape(header.points, width)
    except ValueError as error:
        raise InputError(f"{path}: ASCII data is not numeric ({error})") from None
    records = np.zeros(header.points, dtype=dtype)
    column = 0
    for name, count in zip(dtype.names, header.counts, strict=True):
        block = values[:, column:column + count].reshape(records[name].shape)
        column += count
        packed = (name in _COLOUR_FIELDS and dtype.fields[name][0].kind == "f"
                  and np.all((block >= 0) & (block < 2**32) & (block == np.floor(block))))
        if packed:  # PCL writes packed colours as unsigned integers
            block = block.astype(np.uint32).view(np.float32)
        records[name] = block
    return records


def _labels(values: np.ndarray) -> np.ndarray:
    """(N,) int64 labels from a label field (its first value per point); a label that is
    not finite (an ASCII file's nan) becomes -1."""
    first = np.asarray(values).reshape(len(values), -1)[:, 0]
    if first.dtype.kind == "f":
        with np.errstate(invalid="ignore"):
            return np.where(np.isfinite(first), first, -1).astype(np.int64)
    return first.astype(np.int64)


def read_pcd(path: str | Path) -> PcdCloud:
    """The cloud in a PCD file; raises InputError for unreadable or malformed files."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as error:
        raise InputError(f"cannot read PCD file {path}: {error.strerror}") from None
    header, offset = _parse_header(raw, path)
    for axis in ("x", "y", "z"):
        if axis not in header.fields:
            raise InputError(f"{path}: no {axis!r} field; fields: {list(header.fields)}")
    dtype = header.dtype(path)
    records = _records(raw, offset, header, dtype, path)
    points = np.column_stack([records[a].astype(float) for a in ("x", "y", "z")])
    label = next((f for name in LABEL_FIELDS for f in header.fields if f.lower() == name), None)
    labels = _labels(records[label]) if label is not None else None
    rgb = None
    for name in _COLOUR_FIELDS:
        if name in header.fields:
            packed = np.ascontiguousarray(records[name]).view(np.uint32)
            rgb = np.column_stack([(packed >> s) & 0xFF for s in (16, 8, 0)]).astype(np.uint8)
            break
    fields = {name: np.array(records[name]) for name in dtype.names
              if not re.fullmatch(r"_padding\d+", name)}
    return PcdCloud(points, labels, rgb, header.width, header.height, header.viewpoint,
                    MappingProxyType(fields))


def write_pcd(
    path: str | Path,
    points_m: np.ndarray,
    labels: np.ndarray | None = None,
    rgb: np.ndarray | None = None,
    binary: bool = True,
    viewpoint: tuple[float, ...] = (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0),
    comments: tuple[str, ...] = (),
) -> None:
    """Writes points (N, 3) as an unorganised PCD v0.7 cloud (x y z as float32) with
    optional labels (N,) (non-negative, U 4) and colours (N, 3) (0–255, packed `rgb`);
    `comments` become `#` lines after the first."""
    points = np.asarray(points_m, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3:
        raise InputError(f"write_pcd: points must have shape (N, 3), got {points.shape}")
    n = len(points)
    columns: list[tuple[str, str, np.ndarray]] = [
        (a, "<f4", points[:, k].astype(np.float32)) for k, a in enumerate("xyz")]
    if rgb is not None:
        colours = np.asarray(rgb)
        if colours.shape != (n, 3) or np.any(colours < 0) or np.any(colours > 255):
            raise InputError(f"write_pcd: rgb must be (N, 3) values in 0..255, got shape "
                             f"{colours.shape}")
        c = colours.astype(np.uint32)
        columns.append(("rgb", "<u4", (c[:, 0] << 16) | (c[:, 1] << 8) | c[:, 2]))
    if labels is not None:
        values = np.asarray(labels)
        if values.shape != (n,) or np.any(values < 0) or np.any(values >= 2**32):
            raise InputError(f"write_pcd: labels must be (N,) integers in 0..2^32-1, got shape "
                             f"{values.shape}")
        columns.append(("label", "<u4", values.astype(np.uint32)))
    if len(viewpoint) != 7:
        raise InputError(f"write_pcd: viewpoint needs 7 numbers (x y z qw qx qy qz), got "
                         f"{viewpoint}")
    kinds = {"<f4": ("F", 4), "<u4": ("U", 4)}
    lines = ["# .PCD v0.7 - Point Cloud Data file format",
             *(f"# {c}" for c in comments), "VERSION 0.7",
             "FIELDS " + " ".join(c[0] for c in columns),
             "SIZE " + " ".join(str(kinds[c[1]][1]) for c in columns),
             "TYPE " + " ".join(kinds[c[1]][0] for c in columns),
             "COUNT " + " ".join("1" for _ in columns),
             f"WIDTH {n}", "HEIGHT 1", "VIEWPOINT " + " ".join(f"{v:g}" for v in viewpoint),
             f"POINTS {n}", f"DATA {'binary' if binary else 'ascii'}"]
    header = ("\n".join(lines) + "\n").encode("ascii")
    if binary:
        records = np.zeros(n, dtype=np.dtype([(c[0], c[1]) for c in columns]))
        for name, _, values in columns:
            records[name] = values
        body = records.tobytes()
    else:
        text = [np.char.mod("%.9g" if kind == "<f4" else "%d", values)
                for _, kind, values in columns]
        body = "".join(" ".join(row) + "\n" for row in zip(*text, strict=True)).encode("ascii")
    try:
        Path(path).write_bytes(header + body)
    except OSError as error:
        raise InputError(f"cannot write PCD file {path}: {error.strerror}") from None
