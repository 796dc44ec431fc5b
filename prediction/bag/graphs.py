"""Sparse keypoint scene graphs of the bag scenes (thesis §4.2.3); pure functions, no state.

Keypoints: a fixed selection of bag mesh vertices (`keypoints`): the held top row of
each handle tab (3 + 3), every fourth vertex of the rim ring (6), every sixth of the
middle ring (4) and of the bottom ring (4), and the bottom centre (1): 21 of the 241
vertices of the default mesh (the cost of a complete graph grows with the square of
its vertices, and these CPUs set the budget). Vertices of a graph: the keypoints, then
the free spheres, then the push effector (push tasks).

Vertex features v = (t, r, f) [5]: position in the action frame, radius (1e-5 for a
keypoint), and the fixed flag: 1 for a held handle vertex and for the effector (moved by
the action, not by the scene), 0 otherwise. Edges: every ordered pair of distinct
vertices (fully connected, both directions) with e = (t_j − t_i, c) [4], c = 1 between
keypoints joined on the mesh by a path of at most `CONNECTION_HOPS` edges (neighbours in
the keypoint lattice), else 0. Global u = (p_end − p_start, r_a) [4]: the controlled
target's displacement over the horizon and its radius. Action frame: the world frame
shifted to the target's position at the start of the step (no rotation: the bag tasks
have no preferred horizontal direction the way a push has).
"""

from collections import deque
from dataclasses import dataclass
from functools import cache

import numpy as np
import torch
from torch import Tensor

from robot.bag.mesh import BAG_MESH, BagMesh, BagMeshConfig

NODE_FEATURES = 5
EDGE_FEATURES = 4
GLOBAL_FEATURES = 4
CONNECTION_HOPS = 6
"""Keypoints at most this many mesh edges apart are 'physically connected' (c = 1): the
spacing of the keypoint lattice along rings (4-6 edges) and between rings (4)."""


@cache
def keypoints(config: BagMeshConfig = BAG_MESH) -> np.ndarray:
    """Mesh vertex indices of the keypoints, shape (K,) (21 for the default mesh)."""
    mesh = BagMesh(config)
    c = config
    rim, middle = c.rings - 1, (c.rings - 1) // 2
    selected = [*mesh.handle_top("left"), *mesh.handle_top("right")]
    selected += [mesh.ring_vertex(i, rim) for i in range(0, c.around, max(1, c.around // 6))]
    selected += [mesh.ring_vertex(i, middle) for i in range(0, c.around, max(1, c.around // 4))]
    selected += [mesh.ring_vertex(i, 0) for i in range(0, c.around, max(1, c.around // 4))]
    selected.append(mesh.bottom_center)
    result = np.array(selected, dtype=np.int64)
    result.setflags(write=False)
    return result


@cache
def keypoint_connections(config: BagMeshConfig = BAG_MESH) -> np.ndarray:
    """(K, K) bool: keypoints at most `CONNECTION_HOPS` mesh edges apart (no diagonal)."""
    mesh = BagMesh(config)
    neighbours: list[list[int]] = [[] for _ in range(mesh.n_vertices)]
    for a, b in mesh.edges:
        neighbours[a].append(int(b))
        neighbours[b].append(int(a))
    points = keypoints(config)
    result = np.zeros((len(points), len(points)), dtype=bool)
    for row, start in enumerate(points):
        hops = {int(start): 0}
        queue = deque([int(start)])
        while queue:
            vertex = queue.popleft()
            if hops[vertex] == CONNECTION_HOPS:
                continue
            for other in neighbours[vertex]:
                if other not in hops:
                    hops[other] = hops[vertex] + 1
                    queue.append(other)
        result[row] = [int(p) in hops for p in points]
    np.fill_diagonal(result, False)
    result.setflags(write=False)
    return result


@dataclass(frozen=True)
class BagGraphs:
    """B bag scene graphs, dense: complete graphs padded to N vertices.

    Dense rather than PyG's edge lists: every graph is complete (about 900 edges to 30
    vertices), and gathering and scattering per edge cost several times what broadcast
    sums over the [B, N, N] layout cost on these CPUs.
    """

    x: Tensor
    """Vertex features (t, r, f) in the action frame: [B, N, 5] (zeros where padded)."""
    mask: Tensor
    """Real (not padded) vertices: [B, N] bool."""
    edge_attr: Tensor
    """(t_j − t_i, c) of edge i → j at [b, i, j]: [B, N, N, 4]."""
    edge_mask: Tensor
    """Edges that exist (both ends real, i ≠ j): [B, N, N] bool."""
    u: Tensor
    """(target displacement, target radius): [B, 4]."""

    @property
    def position(self) -> Tensor:
        """Vertex positions in the action frame: [B, N, 3]."""
        return self.x[..., :3]

    @property
    def num_graphs(self) -> int:
        return self.x.shape[0]

    @property
    def vertex_counts(self) -> Tensor:
        """[B] (int64)"""
        return self.mask.sum(dim=1)


def build_graphs(position_m: list[np.ndarray], radius_m: list[np.ndarray],
                 fixed: list[np.ndarray], connected: list[np.ndarray],
                 origin_m: np.ndarray, displacement_m: np.ndarray,
                 target_radius_m: np.ndarray) -> BagGraphs:
    """Graphs of B scenes.

    Per scene b: `position_m[b]` (n_b, 3) world positions, `radius_m[b]` (n_b,),
    `fixed[b]` (n_b,) 0/1, `connected[b]` (n_b, n_b) bool; `origin_m` (B, 3) the action
    frame origins, `displacement_m` (B, 3) and `target_radius_m` (B,) the actions.
    """
    b = len(position_m)
    n = max(len(p) for p in position_m)
    x = np.zeros((b, n, NODE_FEATURES))
    mask = np.zeros((b, n), dtype=bool)
    link = np.zeros((b, n, n))
    for i, (p, r, f, c) in enumerate(zip(position_m, radius_m, fixed, connected, strict=True)):
        k = len(p)
        x[i, :k, :3] = p - origin_m[i]
        x[i, :k, 3] = r
        x[i, :k, 4] = f
        mask[i, :k] = True
        link[i, :k, :k] = c
    edge_mask = mask[:, :, None] & mask[:, None, :] & ~np.eye(n, dtype=bool)[None]
    difference = (x[:, None, :, :3] - x[:, :, None, :3]) * edge_mask[..., None]
    edge_attr = np.concatenate([difference, (link * edge_mask)[..., None]], axis=-1)
    u = np.concatenate([displacement_m, np.asarray(target_radius_m)[:, None]], axis=1)
    return BagGraphs(x=torch.from_numpy(x).float(), mask=torch.from_numpy(mask),
                     edge_attr=torch.from_numpy(edge_attr).float(),
                     edge_mask=torch.from_numpy(edge_mask), u=torch.from_numpy(u).float())
