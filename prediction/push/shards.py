"""Push data sets on disk: HDF5 shards, written atomically, resumable, made in parallel.

A data set folder holds `dataset.json` (the parameters) and `push-00000.h5`, ... Each
shard covers `scenes_per_shard` consecutive scenes and is written to a temporary file
that is renamed into place only when complete (`os.replace`), so an interrupted run
leaves whole shards and stray temporaries; a rerun deletes the temporaries, skips the
whole shards and makes the rest. Scenes are seeded by (seed, scene index): the data
are the same however often the run was interrupted and however many workers ran, local
processes or Ray tasks on a cluster (`ray_address`; the tasks return arrays and the
driver writes the files, so the cluster needs no shared file system).

Shard layout (M pushes, K = max_objects, objects padded with zeros beyond `n_objects`):
`qpos_before`, `qpos_after` (M, K, 7) [x, y, z, qw, qx, qy, qz]; `size_m` (M, K, 3) (the
bounding box); `shape_kind` (M, K) int8 (`datagen.SHAPE_KINDS`; absent in older sets: boxes);
`mass_kg`, `friction` (M, K); `mask` (M, K) bool; `n_objects` (M,); `direction` (M, 3);
`end_m` (M, 3); `table_top_z_m` (M,); `scene_index`, `push_index` (M,);
`settled`, `reset_after` (M,) bool. Attributes: format, seed, shard index, scene range,
pushes per scene, physics / hand / motion / scene parameters (JSON), code version.
"""

import dataclasses
import hashlib
import json
import logging
import multiprocessing
import socket
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from types import ModuleType

import h5py
import numpy as np

from perception.errors import InputError
from prediction.dataset_files import check_manifest, write_hdf5
from prediction.push.datagen import DATAGEN, PROFILES, DatagenConfig, PushRecord, scene_pushes
from prediction.push.simulate import PUSH_REST
from prediction.push.trajectory import PUSH_MOTION
from robot.physics import PUSH_PHYSICS

FORMAT = "stacktamp-push-v1"
MANIFEST = "dataset.json"
RAY_CONNECT_TIMEOUT_S = 10.0
"""How long to wait for a Ray head node's port to answer."""


@dataclass(frozen=True)
class DatasetSpec:
    """What a push data set holds; fixed for the life of its folder."""

    seed: int
    scenes: int
    pushes_per_scene: int
    scenes_per_shard: int = 10
    min_objects: int = DATAGEN.min_objects
    max_objects: int = DATAGEN.max_objects
    """Objects per scene, drawn uniformly from [min_objects, max_objects]."""
    profile: str = "boxes"
    """The scene and push sampler (`datagen.PROFILES`): `boxes` (the thesis's, the shipped
    model's data) or `mixed` (shapes, piles, the perception's priors, longer pushes)."""

    def __post_init__(self) -> None:
        for name in ("scenes", "pushes_per_scene", "scenes_per_shard", "min_objects"):
            if getattr(self, name) < 1:
                raise InputError(f"--{name.replace('_', '-')} must be at least 1, "
                                 f"got {getattr(self, name)}")
        if self.profile not in PROFILES:
            raise InputError(f"--profile: expected one of {', '.join(PROFILES)}, got "
                             f"{self.profile!r}")
        if self.max_objects < self.min_objects:
            raise InputError(f"--objects: expected MIN-MAX with MIN <= MAX, got "
                             f"{self.min_objects}-{self.max_objects}")

    @property
    def config(self) -> DatagenConfig:
        """The scene sampler's parameters for this data set."""
        return dataclasses.replace(PROFILES[self.profile], min_objects=self.min_objects,
                                   max_objects=self.max_objects)

    def manifest(self) -> dict:
        """The manifest entries; object counts and profile only where not the default
        (older sets)."""
        entries = dataclasses.asdict(self)
        for name in ("min_objects", "max_objects"):
            if entries[name] == getattr(DATAGEN, name):
                del entries[name]
        if entries["profile"] == "boxes":
            del entries["profile"]
        return entries

    @property
    def n_shards(self) -> int:
        return -(-self.scenes // self.scenes_per_shard)

    def shard_scenes(self, shard: int) -> range:
        start = shard * self.scenes_per_shard
        return range(start, min(start + self.scenes_per_shard, self.scenes))


SIMULATION_MODULES = ("__init__.py", "datagen.py", "hand.py", "jsonl.py", "shards.py",
                      "simulate.py", "trajectory.py")
"""The push code whose changes change the data (the model's modules beside them do not)."""


def code_version() -> str:
    """Package version plus a hash of the push simulation code: data from other code get
    another tag."""
    digest = hashlib.sha256()
    for name in SIMULATION_MODULES:
        digest.update((Path(__file__).parent / name).read_bytes())
    try:
        version = metadata.version("stacktamp")
    except metadata.PackageNotFoundError:
        version = "unknown"
    return f"{version}+{digest.hexdigest()[:12]}"


def shard_path(out_dir: Path, shard: int) -> Path:
    return out_dir / f"push-{shard:05d}.h5"


def _parameters(config: DatagenConfig = DATAGEN) -> dict[str, str]:
    return {name: json.dumps(dataclasses.asdict(value)) for name, value in (
        ("physics", PUSH_PHYSICS), ("hand", config.hand), ("motion", PUSH_MOTION),
        ("rest", PUSH_REST), ("scenes", config))}


def _stack(records: list[PushRecord], max_objects: int) -> dict[str, np.ndarray]:
    m = len(records)
    arrays = {
        "qpos_before": np.zeros((m, max_objects, 7)), "qpos_after": np.zeros((m, max_objects, 7)),
        "size_m": np.zeros((m, max_objects, 3)), "mass_kg": np.zeros((m, max_objects)),
        "shape_kind": np.zeros((m, max_objects), dtype=np.int8),
        "friction": np.zeros((m, max_objects)), "mask": np.zeros((m, max_objects), dtype=bool),
    }
    for i, record in enumerate(records):
        n = len(record.size_m)
        for key, value in (("qpos_before", record.qpos_before), ("qpos_after", record.qpos_after),
                           ("size_m", record.size_m), ("shape_kind", record.shape_kind),
                           ("mass_kg", record.mass_kg),
                           ("friction", record.friction)):
            arrays[key][i, :n] = value
        arrays["mask"][i, :n] = True
    arrays["n_objects"] = arrays["mask"].sum(axis=1).astype(np.int8)
    arrays["direction"] = np.array([r.direction for r in records]).reshape(m, 3)
    arrays["end_m"] = np.array([r.end_m for r in records]).reshape(m, 3)
    for key, dtype in (("table_top_z_m", float), ("scene_index", np.int32),
                       ("push_index", np.int32), ("settled", bool), ("reset_after", bool)):
        arrays[key] = np.array([getattr(r, key) for r in records], dtype=dtype)
    return arrays


@dataclass(frozen=True)
class ShardData:
    """One shard's datasets and attributes: made anywhere, written by `save_shard`."""

    shard: int
    arrays: dict[str, np.ndarray]
    attrs: dict[str, object]

    @property
    def n_pushes(self) -> int:
        return len(self.arrays["scene_index"])


def make_shard(spec: DatasetSpec, shard: int, config: DatagenConfig | None = None) -> ShardData:
    """Simulates shard `shard`: deterministic in (spec, shard), wherever it runs."""
    config = spec.config if config is None else config
    scenes = spec.shard_scenes(shard)
    records = [record for index in scenes
               for record in scene_pushes(spec.seed, index, spec.pushes_per_scene, config)]
    attrs = {
        "format": FORMAT, "seed": spec.seed, "shard": shard, "scene_start": scenes.start,
        "scene_stop": scenes.stop, "pushes_per_scene": spec.pushes_per_scene,
        "max_objects": config.max_objects, "code_version": code_version(),
        **_parameters(config),
    }
    return ShardData(shard, _stack(records, config.max_objects), attrs)


def save_shard(out_dir: Path, data: ShardData) -> int:
    """Writes `data` to a temporary file renamed into place; returns its number of pushes."""
    write_hdf5(shard_path(out_dir, data.shard), data.arrays, data.attrs)
    return data.n_pushes


def write_shard(out_dir: Path, spec: DatasetSpec, shard: int,
                config: DatagenConfig | None = None) -> int:
    """Generates shard `shard` and renames it into place; returns its number of pushes."""
    return save_shard(out_dir, make_shard(spec, shard, config))


def _check_manifest(out_dir: Path, spec: DatasetSpec) -> None:
    wanted = {"format": FORMAT, **spec.manifest()}
    check_manifest(out_dir, MANIFEST, wanted, lambda found: (
        f"{out_dir} holds a data set with other parameters: {found}; asked for {wanted}. "
        "Use another --out folder."))


def spec_of(out_dir: Path) -> DatasetSpec:
    """The spec of the data set in `out_dir`, from its manifest."""
    path = out_dir / MANIFEST
    try:
        entries = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise InputError(f"{path}: unreadable ({error}); is {out_dir} a `stacktamp datagen "
                         "push` folder?") from None
    if not isinstance(entries, dict) or entries.pop("format", None) != FORMAT:
        raise InputError(f"{path}: expected a {FORMAT} manifest")
    known = {f.name for f in dataclasses.fields(DatasetSpec)}
    try:
        return DatasetSpec(**{k: v for k, v in entries.items() if k in known})
    except TypeError as error:
        raise InputError(f"{path}: {error}") from None


def pending_shards(out_dir: Path, spec: DatasetSpec) -> list[int]:
    """Shards not yet on disk; deletes the temporaries an interrupted run left behind."""
    for stray in out_dir.glob("*.tmp-*"):
        stray.unlink()
    return [s for s in range(spec.n_shards) if not shard_path(out_dir, s).exists()]


def _work(job: tuple[Path, DatasetSpec, int]) -> tuple[int, int]:
    out_dir, spec, shard = job
    return shard, write_shard(out_dir, spec, shard)


def _local_results(out_dir: Path, spec: DatasetSpec, todo: list[int],
                   workers: int) -> Iterator[tuple[int, int]]:
    """Worker processes on this machine, each writing the shards it makes."""
    jobs = [(out_dir, spec, shard) for shard in todo]
    if workers == 1 or len(jobs) <= 1:
        yield from map(_work, jobs)
        return
    with multiprocessing.get_context("spawn").Pool(min(workers, len(jobs))) as pool:
        yield from pool.imap_unordered(_work, jobs)


def import_ray() -> ModuleType:
    """The optional `ray` module, or an InputError saying how to install it."""
    try:
        import ray
    except ImportError as error:
        raise InputError("--ray-address needs Ray, which is not installed: "
                         "pip install 'stacktamp[ray]'") from error
    return ray


def check_ray_address(address: str, timeout_s: float = RAY_CONNECT_TIMEOUT_S) -> None:
    """Fails fast on a malformed address or one nothing listens on: ray.init would retry
    for minutes. "local" is left to Ray."""
    ray = import_ray()
    target = _auto_address(ray) if address == "auto" else address
    if address == "local" or target is None:
        return
    host, sep, port = target.removeprefix("ray://").rpartition(":")
    host = host.strip("[]")
    if not sep or not host or not port.isdigit():
        raise InputError(f"--ray-address: expected auto, local, HOST:PORT or ray://HOST:PORT, "
                         f"got {address!r}")
    try:
        socket.create_connection((host, int(port)), timeout=timeout_s).close()
    except OSError as error:
        raise InputError(f"--ray-address {address}: cannot reach {host}:{port} "
                         f"({error}); is the Ray head node running?") from error


def _auto_address(ray: ModuleType) -> str | None:
    """What "auto" stands for (RAY_ADDRESS, else the last `ray start` here), None if unknown.

    Ray's own lookup (private, hence the guard): a cluster stopped without `ray stop`
    leaves its address behind, and connecting to it would hang.
    """
    lookup = getattr(getattr(ray, "_private", None), "services", None)
    if lookup is None or not hasattr(lookup, "canonicalize_bootstrap_address"):
        return None
    try:
        return lookup.canonicalize_bootstrap_address("auto")
    except (ConnectionError, ValueError) as error:
        raise InputError(f"--ray-address auto: {error}") from error


@contextmanager
def ray_session(address: str, local_cpus: int) -> Iterator[ModuleType]:
    """Ray connected to `address` for the block ("local": a new instance of `local_cpus` CPUs).

    A process that is already connected (its own `ray.init`) keeps its connection.
    """
    ray = import_ray()
    if ray.is_initialized():
        yield ray
        return
    # "local" always starts a new instance, even where RAY_ADDRESS or a cluster is found.
    options: dict = {"num_cpus": local_cpus, "include_dashboard": False} \
        if address == "local" else {}
    try:
        ray.init(address, **options, logging_level=logging.WARNING)
    except (ConnectionError, ValueError, TimeoutError) as error:
        raise InputError(f"--ray-address {address}: {error}") from error
    try:
        yield ray
    finally:
        ray.shutdown()


def _ray_results(out_dir: Path, spec: DatasetSpec, todo: list[int], address: str,
                 local_cpus: int) -> Iterator[tuple[int, int]]:
    """One Ray task per shard; the tasks return arrays and this process writes the files.

    Writing here needs no file system shared with the cluster, and keeps every write
    atomic in one place.
    """
    if not todo:
        return
    with ray_session(address, local_cpus) as ray:
        task = ray.remote(make_shard)
        running = [task.remote(spec, shard) for shard in todo]
        while running:
            ready, running = ray.wait(running, num_returns=1)
            data = ray.get(ready[0])
            yield data.shard, save_shard(out_dir, data)


def generate(out_dir: Path, spec: DatasetSpec, workers: int = 1,
             on_shard: Callable[[int, int], None] | None = None,
             ray_address: str | None = None) -> list[int]:
    """Writes every missing shard of the data set in `out_dir`; returns the shards made.

    `on_shard(shard, n_pushes)` is called as each shard lands (for progress display).
    With `ray_address` ("auto", HOST:PORT, ray://HOST:PORT, or "local" to start an
    instance of `workers` CPUs; a process already connected keeps its connection) each
    shard is a Ray task instead of a local job; the data are the same either way.
    """
    if workers < 1:
        raise InputError(f"--workers must be at least 1, got {workers}")
    if ray_address is not None:
        check_ray_address(ray_address)  # before anything is written
    out_dir.mkdir(parents=True, exist_ok=True)
    _check_manifest(out_dir, spec)
    todo = pending_shards(out_dir, spec)
    results = _local_results(out_dir, spec, todo, workers) if ray_address is None \
        else _ray_results(out_dir, spec, todo, ray_address, workers)
    for shard, count in results:
        if on_shard:
            on_shard(shard, count)
    return todo


def read_dataset(out_dir: Path) -> dict[str, np.ndarray]:
    """All shards of a data set concatenated in shard order (for tests and small sets)."""
    paths = sorted(out_dir.glob("push-*.h5"))
    parts: dict[str, list[np.ndarray]] = {}
    for path in paths:
        with h5py.File(path, "r") as file:
            for key in file:
                parts.setdefault(key, []).append(file[key][()])
            if "shape_kind" not in file:  # made before shapes were recorded: boxes
                parts.setdefault("shape_kind", []).append(
                    np.zeros(file["mask"].shape, dtype=np.int8))
    return {key: np.concatenate(values) for key, values in parts.items()}
