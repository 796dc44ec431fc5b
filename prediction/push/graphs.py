"""Action-centric scene graphs for push prediction (thesis §4.1.1), built without state.

A push a = (d, e) defines the action frame: origin at the endpoint e, x along the
horizontal direction d, z up (world z), y = z × x. Object poses are expressed in that
frame, so the action itself needs no features: the graph is invariant to where the
scene stands and how it is turned about z.

Every object becomes a vertex with features [t (3), R (9, row-major), s (3)] = 15, and a
16th, its shape kind (0 a box, 1 a cylinder: `datagen.SHAPE_KINDS`), which only models
trained with it read (`PushModelConfig.shape_feature`); every
ordered pair (i, j), i ≠ j, of objects of the same scene becomes an edge i → j with
feature t_j − t_i. Scenes come padded, B scenes of up to K objects with a mask, and are
flattened into one disjoint union graph in PyG's layout (`edge_index[0]` the source,
`edge_index[1]` the target, `batch` the scene of each vertex).

All functions here are pure: tensors in, tensors out, no modules, no state.
"""

from dataclasses import dataclass

import torch
from torch import Tensor

NODE_FEATURES = 16
"""Position (3), rotation matrix (9), bounding-box size (3), shape kind (1)."""
BOX_NODE_FEATURES = 15
"""The thesis's vertex: without the shape kind (models trained on boxes only)."""
EDGE_FEATURES = 3
"""Relative position t_j − t_i."""
POSE_FEATURES = 12
"""The predicted part of a vertex: position (3) and rotation matrix (9)."""


@dataclass(frozen=True)
class ActionFrames:
    """One action frame per scene."""

    rotation: Tensor
    """Columns are the frame's x, y, z axes in world coordinates: [B, 3, 3]."""
    origin: Tensor
    """The push endpoint e in world coordinates: [B, 3]."""


@dataclass(frozen=True)
class SceneGraphs:
    """B scenes as one disjoint union graph (PyG layout)."""

    x: Tensor
    """Vertex features [t, R, s, kind] in the action frame: [V, 16]."""
    edge_index: Tensor
    """Source and target vertex of every edge: [2, E] (int64)."""
    edge_attr: Tensor
    """t_target − t_source in the action frame: [E, 3]."""
    batch: Tensor
    """Scene of each vertex: [V] (int64)."""
    slot: Tensor
    """Position of each vertex in the padded [B, K] layout, flattened: [V] (int64)."""
    num_graphs: int
    max_objects: int


def action_frames(direction: Tensor, end: Tensor) -> ActionFrames:
    """Frames of pushes along `direction` [B, 3] (z ignored) ending at `end` [B, 3]."""
    horizontal = direction[..., :2]
    # x: [B, 2]
    x = horizontal / torch.linalg.vector_norm(horizontal, dim=-1, keepdim=True)
    zeros, ones = torch.zeros_like(x[..., 0]), torch.ones_like(x[..., 0])
    # Columns x = (c, s, 0), y = z × x = (−s, c, 0), z = (0, 0, 1).
    rotation = torch.stack([
        torch.stack([x[..., 0], -x[..., 1], zeros], dim=-1),
        torch.stack([x[..., 1], x[..., 0], zeros], dim=-1),
        torch.stack([zeros, zeros, ones], dim=-1),
    ], dim=-2)
    return ActionFrames(rotation=rotation, origin=end)


def to_action_frame(frames: ActionFrames, position: Tensor, rotation: Tensor
                    ) -> tuple[Tensor, Tensor]:
    """World poses, `position` [B, K, 3] and `rotation` [B, K, 3, 3], in the action frames."""
    # p_local = A^T (p − e): as row vectors (p − e) A.
    local_position = (position - frames.origin[:, None, :]) @ frames.rotation
    local_rotation = frames.rotation.transpose(-1, -2)[:, None] @ rotation
    return local_position, local_rotation


def to_world(frames: ActionFrames, position: Tensor, rotation: Tensor) -> tuple[Tensor, Tensor]:
    """Inverse of `to_action_frame`: poses [B, K, 3], [B, K, 3, 3] in world coordinates."""
    world_position = position @ frames.rotation.transpose(-1, -2) + frames.origin[:, None, :]
    world_rotation = frames.rotation[:, None] @ rotation
    return world_position, world_rotation


def node_features(position: Tensor, rotation: Tensor, shape: Tensor) -> Tensor:
    """[t, R row-major, s, kind]: [..., 16] from [..., 3], [..., 3, 3] and the shape
    descriptor [..., 4] (bounding-box size, kind; `shape_descriptors`)."""
    return torch.cat([position, rotation.flatten(-2), shape], dim=-1)


def shape_descriptors(size_m: Tensor, kind: Tensor) -> Tensor:
    """[s, kind]: [..., 4] from bounding-box sizes [..., 3] and shape kinds [...]."""
    return torch.cat([size_m, kind.to(size_m.dtype)[..., None]], dim=-1)


def build_graphs(features: Tensor, mask: Tensor) -> SceneGraphs:
    """Fully connected graphs of the valid objects of padded scenes.

    `features` [B, K, 16] (vertex features in the action frame), `mask` [B, K] (bool).
    """
    num_graphs, max_objects = mask.shape
    device = features.device
    flat_mask = mask.reshape(-1)
    # slot: [V], index into the flattened [B * K] layout
    slot = flat_mask.nonzero().squeeze(-1)
    # vertex_of_slot: [B * K], vertex number of each valid slot (−1 elsewhere)
    vertex_of_slot = torch.full((num_graphs * max_objects,), -1, dtype=torch.long, device=device)
    vertex_of_slot[slot] = torch.arange(slot.numel(), device=device)
    # pairs: [B, K, K], ordered pairs of distinct valid objects of one scene
    distinct = ~torch.eye(max_objects, dtype=torch.bool, device=device)
    pairs = mask[:, :, None] & mask[:, None, :] & distinct
    scene, source, target = pairs.nonzero(as_tuple=True)
    edge_index = torch.stack([vertex_of_slot[scene * max_objects + source],
                              vertex_of_slot[scene * max_objects + target]])
    x = features.reshape(-1, features.shape[-1])[slot]
    # edge_attr: [E, 3]
    edge_attr = x[edge_index[1], :3] - x[edge_index[0], :3]
    batch = torch.div(slot, max_objects, rounding_mode="floor")
    return SceneGraphs(x=x, edge_index=edge_index, edge_attr=edge_attr, batch=batch, slot=slot,
                       num_graphs=num_graphs, max_objects=max_objects)


def dense_edges(features: Tensor) -> Tensor:
    """Edge features of complete graphs in dense layout: [B, K, K, 3] with
    t_j − t_i at [b, i, j] (zero on the diagonal, which is no edge) from [B, K, 16]."""
    position = features[..., :3]
    return position[:, None, :, :] - position[:, :, None, :]


def scene_graphs(position: Tensor, rotation: Tensor, shape: Tensor, mask: Tensor,
                 direction: Tensor, end: Tensor) -> tuple[SceneGraphs, ActionFrames]:
    """Graphs of B padded scenes, each with its own push, and the pushes' frames.

    `position` [B, K, 3], `rotation` [B, K, 3, 3] in world coordinates, `shape` [B, K, 4]
    (`shape_descriptors`), `mask` [B, K], `direction` [B, 3], `end` [B, 3].
    """
    frames = action_frames(direction, end)
    local_position, local_rotation = to_action_frame(frames, position, rotation)
    features = node_features(local_position, local_rotation, shape)
    return build_graphs(features, mask), frames


def unflatten(values: Tensor, graphs: SceneGraphs) -> Tensor:
    """Per-vertex `values` [V, F] back in the padded layout [B, K, F] (zeros elsewhere)."""
    padded = values.new_zeros(graphs.num_graphs * graphs.max_objects, values.shape[-1])
    padded[graphs.slot] = values
    return padded.reshape(graphs.num_graphs, graphs.max_objects, values.shape[-1])


def quat_to_rotation(quat_wxyz: Tensor) -> Tensor:
    """Rotation matrices [..., 3, 3] of quaternions [..., 4] ([w, x, y, z], any norm > 0)."""
    w, x, y, z = (quat_wxyz / torch.linalg.vector_norm(quat_wxyz, dim=-1, keepdim=True)).unbind(-1)
    return torch.stack([
        1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
    ], dim=-1).reshape(*quat_wxyz.shape[:-1], 3, 3)


def rotation_to_quat(rotation: Tensor) -> Tensor:
    """Unit quaternions [..., 4] ([w, x, y, z], w >= 0) of rotation matrices [..., 3, 3]."""
    m = rotation
    # Squared magnitudes of 4w², 4x², 4y², 4z² from the diagonal (Shepperd), then the
    # best-conditioned of the four candidate formulas per matrix.
    trace = m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2]
    candidates = torch.stack([
        torch.stack([1 + trace, m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0],
                     m[..., 1, 0] - m[..., 0, 1]], dim=-1),
        torch.stack([m[..., 2, 1] - m[..., 1, 2], 1 + 2 * m[..., 0, 0] - trace,
                     m[..., 0, 1] + m[..., 1, 0], m[..., 0, 2] + m[..., 2, 0]], dim=-1),
        torch.stack([m[..., 0, 2] - m[..., 2, 0], m[..., 0, 1] + m[..., 1, 0],
                     1 + 2 * m[..., 1, 1] - trace, m[..., 1, 2] + m[..., 2, 1]], dim=-1),
        torch.stack([m[..., 1, 0] - m[..., 0, 1], m[..., 0, 2] + m[..., 2, 0],
                     m[..., 1, 2] + m[..., 2, 1], 1 + 2 * m[..., 2, 2] - trace], dim=-1),
    ], dim=-2)
    diagonal = torch.stack([1 + trace, 1 + 2 * m[..., 0, 0] - trace,
                            1 + 2 * m[..., 1, 1] - trace, 1 + 2 * m[..., 2, 2] - trace], dim=-1)
    best = diagonal.argmax(dim=-1)
    quat = torch.gather(candidates, -2, best[..., None, None].expand(*best.shape, 1, 4))
    quat = quat.squeeze(-2)
    quat = quat / torch.linalg.vector_norm(quat, dim=-1, keepdim=True)
    return torch.where(quat[..., :1] < 0, -quat, quat)


_MIRROR = torch.tensor([1.0, -1.0, 1.0])


def mirror_y(position: Tensor, rotation: Tensor, flip: Tensor) -> tuple[Tensor, Tensor]:
    """Reflects action-frame poses across the frame's x-z plane where `flip` [B] is set.

    `position` [B, K, 3], `rotation` [B, K, 3, 3]. The hand and boxes are symmetric about
    that plane, so a reflected push is another valid push: t → M t, R → M R M with
    M = diag(1, −1, 1) (a proper rotation again; a box reflected is the same box).
    """
    m = torch.where(flip[:, None], _MIRROR.to(position), torch.ones(3).to(position))
    # m: [B, 3]
    position = position * m[:, None, :]
    rotation = rotation * m[:, None, :, None] * m[:, None, None, :]
    return position, rotation
