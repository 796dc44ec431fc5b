"""Bag data sets on disk: one HDF5 file per task (Appendix B keys), resumable.

A data set folder holds `dataset.json` (the parameters) and, per task, `task-NN.h5`
once the task is complete. While a task is generated its trajectories go into parts
`task-NN.parts/part-PPPPP.h5` of `per_part` trajectories, each written to a temporary
file and renamed into place when complete (`os.replace`); an interrupted run leaves
whole parts and stray temporaries, and a rerun deletes the temporaries, keeps the parts
and makes the rest. When all parts of a task exist they are joined into `task-NN.h5`
(again through a temporary file) and the parts are deleted. Trajectories are seeded by
(seed, task, index), so the data do not depend on interruptions.

Keys of a task file (N trajectories, F = 61 frames, V bag vertices) — Appendix B where
it applies: `randomname` (N,) int64, `clothid` (N,) = 20, `clothmaterial_bend` (N,)
(0.1 soft, 0.01 stiff as in the thesis), `clothmaterial_young`, `clothmaterial_thickness`
(N,) (the MuJoCo material here), `ballinside` (N,), `numRigid` (N,), `posCloth`
(N, F, V, 3), `posRigid` (N, F, 10, 4), `posEffector` (N, F, 1, 4), `graspnum_l`,
`graspnum_r` (N, F), `graspidx_l`, `graspidx_r` (N, F, 20) (−1 padded; the thesis's
table names these `graspnum_*` a second time), `circletype`, `initSpeedEffector`,
`sampleflag`, `towardsflag` (N,) (−1 where they do not apply), `initPosEffector`
(N, 1, 4); added here: `posGripper` (N, F, 2, 3) (left, right hand), `posTarget`
(N, F, 3) and `radiusTarget` (N,) (the controlled target's commanded position and
radius: the action), `trajectory` (N,) index, `stable` (N,) bool.
"""

import json
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import h5py
import numpy as np

from perception.errors import InputError
from prediction.bag.episodes import EPISODES, EpisodeConfig, sample_episode
from prediction.bag.record import MAX_GRASPED, simulate_episode
from prediction.bag.tasks import TASKS, BagTask
from prediction.dataset_files import check_manifest, write_hdf5
from robot.bag.mesh import BagMesh
from robot.bag.physics import BAG_PHYSICS

FORMAT = "stacktamp-bag-v1"
MANIFEST = "dataset.json"
CLOTH_ID = 20
"""The thesis's bag object id (Appendix B `clothid`)."""


@dataclass(frozen=True)
class BagDatasetSpec:
    """What a bag data set holds; fixed for the life of its folder."""

    seed: int
    trajectories: int
    """Per task."""
    task_ids: tuple[int, ...] = tuple(t.task_id for t in TASKS)
    per_part: int = 5
    episodes: EpisodeConfig = EPISODES
    """Scene and action ranges, frames and durations (shorter ones in tests)."""

    def __post_init__(self) -> None:
        if self.trajectories < 1:
            raise InputError(f"--trajectories must be at least 1, got {self.trajectories}")
        if self.per_part < 1:
            raise InputError(f"--per-part must be at least 1, got {self.per_part}")

    @property
    def n_parts(self) -> int:
        return -(-self.trajectories // self.per_part)

    def part_range(self, part: int) -> range:
        start = part * self.per_part
        return range(start, min(start + self.per_part, self.trajectories))

    def manifest(self) -> dict:
        entries = asdict(self)
        entries["task_ids"] = list(self.task_ids)
        return {"format": FORMAT, **entries, "physics": asdict(BAG_PHYSICS)}


COMPRESS_ABOVE_NDIM = 2
"""Trajectories of vertex positions (3-D and more) are gzip-compressed."""


def task_path(out_dir: Path, task: BagTask) -> Path:
    return out_dir / f"task-{task.task_id:02d}.h5"


def _parts_dir(out_dir: Path, task: BagTask) -> Path:
    return out_dir / f"task-{task.task_id:02d}.parts"


def _grasped(indices: np.ndarray, held: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per frame: number of held vertices and their indices (−1 padded)."""
    count = np.where(held, len(indices), 0).astype(np.int16)
    padded = np.full((len(held), MAX_GRASPED), -1, dtype=np.int32)
    padded[held, :len(indices)] = indices
    return count, padded


def trajectory_arrays(seed: int, task: BagTask, index: int,
                      config: EpisodeConfig = EPISODES) -> dict[str, np.ndarray]:
    """One simulated trajectory as the entries of a task file (without the N axis)."""
    episode = sample_episode(seed, task, index, config)
    recording = simulate_episode(episode, config)
    mesh = BagMesh(episode.scene.mesh)
    material = episode.scene.material
    count_l, index_l = _grasped(mesh.handle_top("left"), recording.held[:, 0])
    count_r, index_r = _grasped(mesh.handle_top("right"), recording.held[:, 1])
    init_effector = recording.effector_m[0].copy()
    return {
        "randomname": np.int64(np.random.SeedSequence((seed, task.task_id, index))
                               .generate_state(1, np.uint32)[0]),
        "clothid": np.int16(CLOTH_ID), "clothmaterial_bend": np.float32(material.obi_bend),
        "clothmaterial_young": np.float32(material.young_pa),
        "clothmaterial_thickness": np.float32(material.thickness_m),
        "ballinside": np.int8(task.ball_inside), "numRigid": np.int16(recording.n_rigid),
        "posCloth": recording.cloth_m.astype(np.float32),
        "posRigid": recording.rigid_m.astype(np.float32),
        "posEffector": recording.effector_m.astype(np.float32),
        "graspnum_l": count_l, "graspnum_r": count_r, "graspidx_l": index_l,
        "graspidx_r": index_r, "circletype": np.int8(episode.circle_type),
        "initSpeedEffector": np.float32(episode.push_speed_m_s if task.action == "push" else -1),
        "initPosEffector": init_effector.astype(np.float32),
        "sampleflag": np.int8(episode.sample_flag), "towardsflag": np.int8(episode.towards_flag),
        "posGripper": recording.grippers_m.astype(np.float32),
        "posTarget": recording.target_m.astype(np.float32),
        "radiusTarget": np.float32(recording.target_radius_m),
        "trajectory": np.int32(index), "stable": np.bool_(recording.stable),
    }


def _attrs(spec: BagDatasetSpec, task: BagTask) -> dict:
    return {"format": FORMAT, "seed": spec.seed, "task_id": task.task_id, "task": task.name,
            "action": task.action, "stiffness": task.stiffness, "frames": spec.episodes.frames,
            "rate_hz": 10.0, "manifest": json.dumps(spec.manifest())}


def write_part(out_dir: Path, spec: BagDatasetSpec, task: BagTask, part: int) -> int:
    """Simulates part `part` of `task` and renames it into place; returns its size."""
    rows = [trajectory_arrays(spec.seed, task, i, spec.episodes) for i in spec.part_range(part)]
    arrays = {key: np.stack([row[key] for row in rows]) for key in rows[0]}
    folder = _parts_dir(out_dir, task)
    folder.mkdir(parents=True, exist_ok=True)
    write_hdf5(folder / f"part-{part:05d}.h5", arrays, _attrs(spec, task),
               COMPRESS_ABOVE_NDIM)
    return len(rows)


def _join(out_dir: Path, spec: BagDatasetSpec, task: BagTask) -> None:
    folder = _parts_dir(out_dir, task)
    paths = [folder / f"part-{p:05d}.h5" for p in range(spec.n_parts)]
    parts: dict[str, list[np.ndarray]] = {}
    for path in paths:
        with h5py.File(path, "r") as file:
            for key in file:
                parts.setdefault(key, []).append(file[key][()])
    write_hdf5(task_path(out_dir, task),
               {key: np.concatenate(values) for key, values in parts.items()},
               _attrs(spec, task), COMPRESS_ABOVE_NDIM)
    for path in paths:
        path.unlink()
    folder.rmdir()


def _check_manifest(out_dir: Path, spec: BagDatasetSpec) -> None:
    check_manifest(out_dir, MANIFEST, json.loads(json.dumps(spec.manifest())), lambda found: (
        f"{out_dir} holds a bag data set with other parameters (seed {found.get('seed')}, "
        f"{found.get('trajectories')} per task, tasks {found.get('task_ids')}); use another "
        "--out folder"))


def pending(out_dir: Path, spec: BagDatasetSpec) -> list[tuple[BagTask, int]]:
    """(task, part) pairs not yet on disk; deletes temporaries an interrupted run left."""
    todo = []
    for task in (t for t in TASKS if t.task_id in spec.task_ids):
        if task_path(out_dir, task).exists():
            continue
        folder = _parts_dir(out_dir, task)
        for stray in folder.glob("*.tmp-*") if folder.exists() else ():
            stray.unlink()
        todo += [(task, p) for p in range(spec.n_parts)
                 if not (folder / f"part-{p:05d}.h5").exists()]
    return todo


def generate(out_dir: Path, spec: BagDatasetSpec,
             on_part: Callable[[BagTask, int, int], None] | None = None) -> int:
    """Writes every missing part and task file; returns the trajectories simulated now.

    Parts go round the tasks (part 0 of every task, then part 1, ...), so a run stopped
    early has a similar share of every task. `on_part(task, part, n)` reports progress.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    _check_manifest(out_dir, spec)
    for stray in out_dir.glob("*.tmp-*"):
        stray.unlink()
    todo = sorted(pending(out_dir, spec), key=lambda item: (item[1], item[0].task_id))
    made = 0
    for task, part in todo:
        count = write_part(out_dir, spec, task, part)
        made += count
        if on_part:
            on_part(task, part, count)
    for task in (t for t in TASKS if t.task_id in spec.task_ids):
        if not task_path(out_dir, task).exists():
            _join(out_dir, spec, task)
    return made


def read_task(path: Path) -> dict[str, np.ndarray]:
    """Every key of one task file."""
    with h5py.File(path, "r") as file:
        return {key: file[key][()] for key in file}
