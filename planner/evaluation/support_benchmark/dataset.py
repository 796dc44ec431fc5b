"""The support benchmark on disk: generating stable scenes with ground truth by removal.

Layout of a data set folder:

    DIR/dataset.json                      format and seed
    DIR/<group>/<NN>/scene.yaml           scenario file (docs/DESIGN.md §3) with the settled poses
    DIR/<group>/<NN>/support.csv          KIT-SR style ground truth: header `source,target`,
                                          one row per direct support edge (object names;
                                          `table` supports the objects that touch it)
    DIR/<group>/<NN>/support-truth.json   the full removal graph (docs/DESIGN.md §4 JSON, indirect
                                          edges marked "direct": false)

A scene is sampled, settled, and kept only if everything came to rest and nothing moved more
than 1 cm; its settled poses are written, reloaded with `load_scenario`, settled again (the
state `stacktamp support` sees) and the ground truth is taken there by removal. Every file is
written to a temporary name and renamed into place; `support.csv` comes last and marks the
scene finished, so a rerun skips finished scenes. Scene k of group g draws from
SeedSequence(seed, (g, k)): the same scenes however often the run was interrupted and however
many workers ran.
"""

import json
import multiprocessing
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import yaml

from perception.atomic_files import write_text_atomically
from perception.errors import InputError, StacktampError
from perception.scene import TABLE as TABLE_NAME
from perception.scene import Scene, Table
from perception.support_graph import SupportGraph
from planner.evaluation.support_benchmark.groups import (
    GROUPS,
    KIT_SR_GROUPS,
    OSD_GROUP,
    REGION_M,
    SceneGroup,
)
from planner.evaluation.support_benchmark.layout import Layout
from planner.scenario.loading import load_scenario
from robot.settle import build_and_settle
from robot.support_truth import support_by_removal, touching
from robot.world import World

FORMAT = "stacktamp-support-v1"
MANIFEST = "dataset.json"
SCENE_FILE, TRUTH_CSV, TRUTH_JSON = "scene.yaml", "support.csv", "support-truth.json"
TABLE = Table(size_m=(1.2, 1.6, 0.04), top_z_m=0.85, center_xy_m=(0.75, 0.0))
MAX_MOVE_M = 0.01
"""A scene whose objects move more than this while settling is drawn again."""
MAX_ATTEMPTS = 300


@dataclass(frozen=True)
class BenchmarkSpec:
    """How many scenes of each group a data set holds, and the seed they derive from."""

    seed: int = 0
    per_group: int = 10
    osd: int = 20

    def __post_init__(self) -> None:
        if self.per_group < 0 or self.osd < 0:
            raise InputError(f"--per-group and --osd must be >= 0; got {self.per_group}, "
                             f"{self.osd}")
        if self.seed < 0:
            raise InputError(f"--seed must be >= 0; got {self.seed}")

    def jobs(self) -> list[tuple[SceneGroup, int]]:
        """Every (group, scene index) of the data set, KIT-SR groups first."""
        return [(group, k) for group in KIT_SR_GROUPS for k in range(self.per_group)] + [
            (OSD_GROUP, k) for k in range(self.osd)]


@dataclass(frozen=True)
class SceneRecord:
    group: str
    index: int
    objects: int
    attempts: int
    """Layouts drawn until one was stable and in its group (0: found finished on disk)."""


def scene_dir(out_dir: Path, group: SceneGroup | str, index: int) -> Path:
    slug = group if isinstance(group, str) else group.slug
    return out_dir / slug / f"{index:02d}"


def scene_rng(seed: int, group: SceneGroup, index: int) -> np.random.Generator:
    group_index = [g.slug for g in GROUPS].index(group.slug)
    return np.random.default_rng(np.random.SeedSequence(entropy=seed,
                                                        spawn_key=(group_index, index)))


def truth_csv(graph: SupportGraph) -> str:
    """KIT-SR `support.csv`: `source,target` rows over the direct edges."""
    rows = ["source,target"] + [f"{e.supporter},{e.supported}" for e in graph.direct_edges()]
    return "\n".join(rows) + "\n"


def scenario_document(name: str, seed: int, scene: Scene) -> dict:
    """A scenario file (docs/DESIGN.md §3) holding the scene's poses exactly (pos x, y, z and
    quat)."""
    table = scene.table
    objects = []
    for obj in scene.objects:
        objects.append({
            "name": obj.name, "shape": obj.primitive.shape,
            "size": [round(float(s), 5) for s in obj.primitive.to_size_list()],
            "pos": [round(float(v), 5) for v in obj.pose.position_m],
            "quat": [round(float(v), 6) for v in obj.pose.quat_wxyz],
            "mass": round(float(obj.mass_kg), 4), "friction": round(float(obj.friction), 3),
        })
    return {
        "name": name, "robot": "armar6", "seed": int(seed),
        "table": {"size": list(table.size_m), "top_z": table.top_z_m,
                  "pos": list(table.center_xy_m)},
        "objects": objects,
        "perception": {"mode": "camera", "noise": "kinect", "support_samples": 100},
    }


def _largest_move_m(world: World, data: mujoco.MjData, scene: Scene) -> float:
    start = scene.positions_m()
    return float(np.max(np.linalg.norm(world.object_qpos(data)[:, :3] - start, axis=1)))


def touching_pairs(world: World, data: mujoco.MjData) -> int:
    """Object pairs in contact (surfaces within 2 mm) in the state of `data`."""
    names = world.scene.names
    return sum(touching(world, data, a, b) for i, a in enumerate(names) for b in names[i + 1:])


def _stable(scene: Scene) -> tuple[World, mujoco.MjData] | None:
    """The settled world of `scene`, or None if it did not come to rest or moved > 1 cm."""
    world, data, result = build_and_settle(scene)
    if not result.at_rest or _largest_move_m(world, data, scene) > MAX_MOVE_M:
        return None
    return world, data


def support_situations(graph: SupportGraph) -> int:
    """Objects resting directly on another object (not only on the table)."""
    return len({e.supported for e in graph.direct_edges() if e.supporter != TABLE_NAME})


def generate_scene(out_dir: Path, spec: BenchmarkSpec, group: SceneGroup,
                   index: int) -> SceneRecord:
    """Draws layouts of scene `index` of `group` until one is stable and in its group, then
    writes its folder. Raises `StacktampError` after `MAX_ATTEMPTS` draws."""
    folder = scene_dir(out_dir, group, index)
    rng = scene_rng(spec.seed, group, index)
    name = f"support-{group.slug}-{index:02d}"
    folder.mkdir(parents=True, exist_ok=True)
    draft = folder / f"draft-{os.getpid()}.yaml"
    try:
        for attempt in range(1, MAX_ATTEMPTS + 1):
            layout = Layout(TABLE, REGION_M, rng)
            group.sample(layout)
            if len(layout.objects) < group.min_objects:
                continue
            settled = _stable(layout.scene())
            if settled is None:
                continue
            world, data = settled
            document = scenario_document(name, int(rng.integers(2**31)), world.current_scene(data))
            header = (f"# stacktamp datagen support: {group.title}, scene {index} (seed "
                      f"{spec.seed}, attempt {attempt}). Poses are settled; ground truth by\n"
                      f"# removal in {TRUTH_CSV} (direct edges) and {TRUTH_JSON}.\n")
            draft.write_text(header + yaml.safe_dump(document, sort_keys=False), encoding="utf-8")
            try:
                scenario = load_scenario(draft)
            except InputError:
                continue
            settled = _stable(scenario.scene)  # what `stacktamp support scene.yaml` sees
            if settled is None:
                continue
            world, data = settled
            graph = support_by_removal(world, data.qpos.copy())
            if not group.holds(touching_pairs(world, data), support_situations(graph)):
                continue
            os.replace(draft, folder / SCENE_FILE)
            truth = {"group": group.slug, **graph.to_json()}
            write_text_atomically(folder / TRUTH_JSON, json.dumps(truth, indent=1) + "\n")
            write_text_atomically(folder / TRUTH_CSV, truth_csv(graph))
            return SceneRecord(group.slug, index, len(scenario.scene.objects), attempt)
    finally:
        draft.unlink(missing_ok=True)
    raise StacktampError(f"{group.slug} scene {index}: no stable scene in {MAX_ATTEMPTS} draws")


def scene_finished(out_dir: Path, group: SceneGroup, index: int) -> bool:
    folder = scene_dir(out_dir, group, index)
    return (folder / TRUTH_CSV).is_file() and (folder / SCENE_FILE).is_file()


def _check_manifest(out_dir: Path, spec: BenchmarkSpec) -> None:
    manifest = out_dir / MANIFEST
    wanted = {"format": FORMAT, "seed": spec.seed}
    if manifest.exists():
        try:
            found = json.loads(manifest.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as error:
            raise InputError(f"{manifest}: unreadable ({error})") from error
        if {key: found.get(key) for key in wanted} != wanted:
            raise InputError(f"{out_dir} holds a support benchmark with {found}; asked for "
                             f"{wanted}. Use another --out folder or the same --seed.")
    else:
        write_text_atomically(manifest, json.dumps({**wanted, "groups": [g.slug for g in GROUPS]},
                                          indent=2) + "\n")


def pending_jobs(out_dir: Path, spec: BenchmarkSpec) -> list[tuple[SceneGroup, int]]:
    """Scenes not yet finished; deletes temporaries and drafts an interrupted run left."""
    for pattern in ("*/*/*.tmp-*", "*/*/draft-*.yaml", "*.tmp-*"):
        for stray in out_dir.glob(pattern):
            stray.unlink()
    return [(g, k) for g, k in spec.jobs() if not scene_finished(out_dir, g, k)]


def _work(job: tuple[Path, BenchmarkSpec, str, int]) -> SceneRecord:
    out_dir, spec, slug, index = job
    group = next(g for g in GROUPS if g.slug == slug)
    return generate_scene(out_dir, spec, group, index)


def generate(out_dir: Path, spec: BenchmarkSpec, workers: int = 1,
             on_scene: Callable[[SceneRecord], None] | None = None) -> list[SceneRecord]:
    """Writes every unfinished scene of the data set into `out_dir`; returns what was made.

    `on_scene(record)` is called as each scene lands (for a progress bar).
    """
    if workers < 1:
        raise InputError(f"--workers must be at least 1, got {workers}")
    out_dir.mkdir(parents=True, exist_ok=True)
    _check_manifest(out_dir, spec)
    jobs = [(out_dir, spec, g.slug, k) for g, k in pending_jobs(out_dir, spec)]
    records: list[SceneRecord] = []
    if workers == 1 or len(jobs) <= 1:
        results: Iterator[SceneRecord] = map(_work, jobs)
        for record in results:
            records.append(record)
            if on_scene:
                on_scene(record)
        return records
    with multiprocessing.get_context("spawn").Pool(min(workers, len(jobs))) as pool:
        for record in pool.imap_unordered(_work, jobs):
            records.append(record)
            if on_scene:
                on_scene(record)
    return records
