"""Bag trajectories as keypoint-graph sequences, their 80/10/10 split, and samples.

`load_trajectories` reads the task files of a `stacktamp datagen bag` folder and keeps,
per trajectory, only what the graphs use: the positions of the keypoints, spheres and
effector over the 61 frames, their radii and fixed flags, the keypoint connections and
the controlled target's commanded path. Trajectories whose simulation diverged
(`stable` false) are left out. The split is by trajectory, per task, seeded: the first
80 % of a seeded permutation train, the next 10 % validate, the last 10 % test.
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from perception.errors import InputError
from prediction.bag.graphs import BagGraphs, build_graphs, keypoint_connections, keypoints
from prediction.bag.record import KEYPOINT_RADIUS_M
from prediction.bag.shards import read_task
from prediction.bag.tasks import TASK_BY_ID, BagTask

SPLITS = ("train", "val", "test")


@dataclass(frozen=True)
class BagTrajectory:
    """One trajectory as graph vertices (F frames, n vertices)."""

    task: BagTask
    index: int
    split: str
    position_m: np.ndarray
    """World positions, (F, n, 3)."""
    radius_m: np.ndarray
    """(n,)"""
    fixed: np.ndarray
    """(F, n) float: 1 for held handle vertices and the effector."""
    connected: np.ndarray
    """(n, n) bool."""
    target_m: np.ndarray
    """The controlled target's commanded position, (F, 3)."""
    target_radius_m: float

    @property
    def frames(self) -> int:
        return len(self.position_m)


def split_of(n: int, seed: int) -> np.ndarray:
    """Split name of each of n trajectories: 80/10/10 of a seeded permutation."""
    order = np.random.default_rng(seed).permutation(n)
    n_val = max(1, round(0.1 * n)) if n >= 3 else 0
    n_test = max(1, round(0.1 * n)) if n >= 3 else 0
    names = np.empty(n, dtype=object)
    names[order[:n - n_val - n_test]] = "train"
    names[order[n - n_val - n_test:n - n_test]] = "val"
    names[order[n - n_test:]] = "test"
    return names


def _trajectories(path: Path, split_seed: int) -> list[BagTrajectory]:
    arrays = read_task(path)
    task = TASK_BY_ID[int(path.stem.split("-")[1])]
    points = keypoints()
    k = len(points)
    kp_connected = keypoint_connections()
    splits = split_of(len(arrays["trajectory"]), split_seed + task.task_id)
    result = []
    for i in range(len(arrays["trajectory"])):
        if not arrays["stable"][i]:
            continue
        n_rigid = int(arrays["numRigid"][i])
        cloth = arrays["posCloth"][i][:, points].astype(np.float64)
        rigid = arrays["posRigid"][i][:, :n_rigid].astype(np.float64)
        parts = [cloth, rigid[:, :, :3]]
        radius = [np.full(k, KEYPOINT_RADIUS_M), rigid[0, :, 3]]
        held_l = arrays["graspnum_l"][i] > 0
        held_r = arrays["graspnum_r"][i] > 0
        fixed = [np.zeros((len(cloth), k)), np.zeros((len(cloth), n_rigid))]
        fixed[0][:, :3] = held_l[:, None]
        fixed[0][:, 3:6] = held_r[:, None]
        if task.action == "push":
            effector = arrays["posEffector"][i].astype(np.float64)
            parts.append(effector[:, :, :3])
            radius.append(effector[0, :, 3])
            fixed.append(np.ones((len(cloth), 1)))
        n = sum(p.shape[1] for p in parts)
        connected = np.zeros((n, n), dtype=bool)
        connected[:k, :k] = kp_connected
        result.append(BagTrajectory(
            task=task, index=int(arrays["trajectory"][i]), split=str(splits[i]),
            position_m=np.concatenate(parts, axis=1), radius_m=np.concatenate(radius),
            fixed=np.concatenate(fixed, axis=1), connected=connected,
            target_m=arrays["posTarget"][i].astype(np.float64),
            target_radius_m=float(arrays["radiusTarget"][i])))
    return result


def load_trajectories(data_dir: Path, split_seed: int = 0) -> list[BagTrajectory]:
    """Every stable trajectory of every task file in `data_dir`."""
    paths = sorted(Path(data_dir).glob("task-*.h5"))
    if not paths:
        raise InputError(f"{data_dir}: no task-NN.h5 files; make them with "
                         f"`stacktamp datagen bag --out {data_dir}`")
    return [t for path in paths for t in _trajectories(path, split_seed)]


def graphs_at(trajectories: list[BagTrajectory], frames: np.ndarray, horizon: int,
              positions_m: list[np.ndarray] | None = None) -> BagGraphs:
    """Graphs of trajectory b at frame `frames[b]` for a step of `horizon` frames.

    `positions_m` replaces the recorded vertex positions (a rollout's predictions).
    """
    positions = positions_m or [t.position_m[f] for t, f in zip(trajectories, frames,
                                                                 strict=True)]
    origin = np.stack([t.target_m[f] for t, f in zip(trajectories, frames, strict=True)])
    after = np.stack([t.target_m[f + horizon] for t, f in zip(trajectories, frames,
                                                              strict=True)])
    return build_graphs(positions, [t.radius_m for t in trajectories],
                        [t.fixed[f] for t, f in zip(trajectories, frames, strict=True)],
                        [t.connected for t in trajectories], origin, after - origin,
                        np.array([t.target_radius_m for t in trajectories]))


def targets_at(trajectories: list[BagTrajectory], frames: np.ndarray, horizon: int
               ) -> np.ndarray:
    """Recorded positions after the step in each graph's action frame, padded like the
    graphs: (B, N, 3)."""
    n = max(t.position_m.shape[1] for t in trajectories)
    out = np.zeros((len(trajectories), n, 3))
    for i, (t, f) in enumerate(zip(trajectories, frames, strict=True)):
        out[i, :t.position_m.shape[1]] = t.position_m[f + horizon] - t.target_m[f]
    return out


def samples(trajectories: list[BagTrajectory], horizon: int) -> np.ndarray:
    """Every (trajectory, frame) pair with a frame `horizon` later: (S, 2) int."""
    return np.array([(i, f) for i, t in enumerate(trajectories)
                     for f in range(t.frames - horizon)], dtype=np.int64).reshape(-1, 2)
