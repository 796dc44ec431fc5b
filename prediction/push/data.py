"""Push data sets as tensors: loading HDF5 shards, the split by scene, training batches.

Poses are kept padded as in the shards, [M, K, ...] with a mask [M, K], M pushes of up
to K objects; `PushData.graphs` turns a batch of pushes into action-centric graphs and
targets (`prediction.push.graphs`).
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import Tensor

from perception.errors import InputError
from prediction.push.graphs import (
    ActionFrames,
    SceneGraphs,
    action_frames,
    build_graphs,
    mirror_y,
    node_features,
    quat_to_rotation,
    shape_descriptors,
    to_action_frame,
)
from prediction.push.shards import MANIFEST, read_dataset

SPLITS = ("train", "val", "test")
SPLIT_FRACTIONS = (0.7, 0.2, 0.1)


@dataclass(frozen=True)
class PushBatch:
    """Graphs of a batch of pushes with their targets in the action frames."""

    graphs: SceneGraphs
    frames: ActionFrames
    position_after: Tensor
    """[V, 3]"""
    rotation_after: Tensor
    """[V, 3, 3]"""


@dataclass(frozen=True)
class PushData:
    """M pushes of up to K objects (padded), in world coordinates."""

    position_before: Tensor
    """[M, K, 3]"""
    rotation_before: Tensor
    """[M, K, 3, 3]"""
    position_after: Tensor
    """[M, K, 3]"""
    rotation_after: Tensor
    """[M, K, 3, 3]"""
    size_m: Tensor
    """[M, K, 3]: bounding boxes"""
    shape_kind: Tensor
    """[M, K] int64 (`datagen.SHAPE_KINDS`)"""
    mask: Tensor
    """[M, K] bool"""
    direction: Tensor
    """[M, 3]"""
    end_m: Tensor
    """[M, 3]"""
    scene_index: np.ndarray
    """[M]"""
    n_objects: np.ndarray
    """[M]"""

    @classmethod
    def load(cls, folder: Path, objects: tuple[int, int] | None = None) -> "PushData":
        """The pushes of a `stacktamp datagen push` folder, optionally only those of scenes
        with `objects[0]`..`objects[1]` objects."""
        if not (folder / MANIFEST).exists():
            raise InputError(f"{folder}: not a push data set (no {MANIFEST}); make one with "
                             "`stacktamp datagen push --out DIR`")
        arrays = read_dataset(folder)
        if not arrays:
            raise InputError(f"{folder}: no shards (push-*.h5) yet")
        keep = np.ones(len(arrays["n_objects"]), dtype=bool)
        if objects is not None:
            keep = (arrays["n_objects"] >= objects[0]) & (arrays["n_objects"] <= objects[1])
            if not keep.any():
                raise InputError(f"{folder}: no pushes with {objects[0]}-{objects[1]} objects")
        return cls.from_arrays({key: value[keep] for key, value in arrays.items()})

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray]) -> "PushData":
        mask = torch.as_tensor(arrays["mask"], dtype=torch.bool)

        def rotation(quat: np.ndarray) -> Tensor:
            quat = torch.as_tensor(quat, dtype=torch.float64).clone()
            quat[~mask] = torch.tensor([1.0, 0.0, 0.0, 0.0], dtype=torch.float64)
            return quat_to_rotation(quat).float()

        def f32(value: np.ndarray) -> Tensor:
            return torch.as_tensor(np.ascontiguousarray(value), dtype=torch.float32)

        return cls(
            position_before=f32(arrays["qpos_before"][..., :3]),
            rotation_before=rotation(arrays["qpos_before"][..., 3:]),
            position_after=f32(arrays["qpos_after"][..., :3]),
            rotation_after=rotation(arrays["qpos_after"][..., 3:]),
            size_m=f32(arrays["size_m"]),
            shape_kind=torch.as_tensor(arrays["shape_kind"], dtype=torch.long),
            mask=mask, direction=f32(arrays["direction"]),
            end_m=f32(arrays["end_m"]), scene_index=np.asarray(arrays["scene_index"]),
            n_objects=np.asarray(arrays["n_objects"]),
        )

    def __len__(self) -> int:
        return len(self.scene_index)

    def batch(self, index: np.ndarray, flip: np.ndarray | None = None) -> PushBatch:
        """Graphs and targets of the pushes `index` (trailing all-padding slots dropped);
        pushes where `flip` is set are mirrored across their action frame's x-z plane."""
        index_t = torch.as_tensor(index, dtype=torch.long)
        mask = self.mask[index_t]
        width = max(int(mask.sum(1).max()), 1)
        mask = mask[:, :width]
        frames = action_frames(self.direction[index_t], self.end_m[index_t])
        # before, after: [B, K, 3] and [B, K, 3, 3] in the action frames
        before = to_action_frame(frames, self.position_before[index_t, :width],
                                 self.rotation_before[index_t, :width])
        after = to_action_frame(frames, self.position_after[index_t, :width],
                                self.rotation_after[index_t, :width])
        if flip is not None:
            flip_t = torch.as_tensor(flip, dtype=torch.bool)
            before, after = mirror_y(*before, flip_t), mirror_y(*after, flip_t)
        shape = shape_descriptors(self.size_m[index_t, :width], self.shape_kind[index_t, :width])
        graphs = build_graphs(node_features(*before, shape), mask)
        return PushBatch(graphs, frames, after[0].reshape(-1, 3)[graphs.slot],
                         after[1].reshape(-1, 3, 3)[graphs.slot])


def split_by_scene(scene_index: np.ndarray, seed: int,
                   fractions: tuple[float, ...] = SPLIT_FRACTIONS) -> dict[str, np.ndarray]:
    """Push indices of the train/val/test splits: scenes are shuffled with `seed` and cut
    70/20/10, so no scene contributes to two splits."""
    scenes = np.unique(scene_index)
    order = np.random.default_rng(seed).permutation(scenes)
    bounds = np.round(np.cumsum(fractions) / sum(fractions) * len(scenes)).astype(int)
    parts = np.split(order, bounds[:-1])
    return {name: np.flatnonzero(np.isin(scene_index, part)) for name, part in
            zip(SPLITS, parts, strict=True)}
