"""The bag's triangle mesh: an elliptic pouch (tube with a fan bottom) and two handle tabs.

Vertices, in the bag frame (origin at the bottom centre, z up, the opening's long axis
along x): `rings` rings of `around` vertices from the bottom (ring 0, z = 0) to the rim
(ring `rings` − 1, z = `height_m`), one bottom-centre vertex, then two handle tabs of
`handle_columns` × `handle_rows` vertices rising above the rim from the middle of the
+y panel (the left handle: DESIGN's `left` is +y, seen from the robot at −x) and of
the −y panel (the right handle). The top row of each tab is what a
gripper holds. The default (24 × 9 + 1 + 2 × 3 × 4 = 241 vertices) keeps a 6 s
trajectory near one second of simulation on these machines; the thesis's Blender bag had
1277 particles.
"""

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np


@dataclass(frozen=True)
class BagMeshConfig:
    """Resolution and size of the bag mesh."""

    around: int = 24
    """Vertices per ring (even, at least 8)."""
    rings: int = 9
    """Rings from bottom to rim (at least 3)."""
    half_axes_m: tuple[float, float] = (0.12, 0.06)
    """Half axes of the elliptic cross-section along x and y."""
    height_m: float = 0.18
    handle_columns: int = 3
    handle_rows: int = 4
    """Rows of a handle tab above the rim, spaced like the rings."""

    def __post_init__(self) -> None:
        if self.around < 8 or self.around % 4:
            raise ValueError(f"around: expected a multiple of 4 >= 8, got {self.around}")
        if self.rings < 3 or self.handle_rows < 1 or self.handle_columns < 1:
            raise ValueError(f"rings >= 3, handle_rows >= 1, handle_columns >= 1 expected, got "
                             f"{self.rings}, {self.handle_rows}, {self.handle_columns}")


BAG_MESH = BagMeshConfig()


@dataclass(frozen=True)
class BagMesh:
    """Vertices, triangles and the named vertex groups of one bag mesh."""

    config: BagMeshConfig = field(default=BAG_MESH)

    def ring_vertex(self, column: int, ring: int) -> int:
        """Index of the vertex at `column` (mod `around`) of ring `ring`."""
        return ring * self.config.around + column % self.config.around

    @property
    def bottom_center(self) -> int:
        return self.config.around * self.config.rings

    def handle_vertices(self, side: str) -> np.ndarray:
        """Indices of a tab (`side` "left" or "right"), shape (handle_rows, handle_columns),
        row 0 just above the rim."""
        c = self.config
        start = self.bottom_center + 1 + (0 if side == "left" else c.handle_rows * c.handle_columns)
        if side not in ("left", "right"):
            raise ValueError(f"side: expected 'left' or 'right', got {side!r}")
        return np.arange(start, start + c.handle_rows * c.handle_columns).reshape(
            c.handle_rows, c.handle_columns)

    def handle_top(self, side: str) -> np.ndarray:
        """The vertices a gripper holds: the top row of the tab, shape (handle_columns,)."""
        return self.handle_vertices(side)[-1].copy()

    def handle_columns(self, side: str) -> list[int]:
        """Ring columns the tab rises from: around the +y (left) or −y (right) panel's middle."""
        c = self.config
        centre = c.around // 4 if side == "left" else 3 * c.around // 4
        return [centre + k - c.handle_columns // 2 for k in range(c.handle_columns)]

    @cached_property
    def vertices_m(self) -> np.ndarray:
        """Rest positions in the bag frame, shape (V, 3)."""
        c = self.config
        angle = 2 * np.pi * np.arange(c.around) / c.around
        spacing = c.height_m / (c.rings - 1)
        rings = [np.stack([c.half_axes_m[0] * np.cos(angle), c.half_axes_m[1] * np.sin(angle),
                           np.full(c.around, j * spacing)], axis=1) for j in range(c.rings)]
        points = [*rings, np.zeros((1, 3))]
        for side in ("left", "right"):
            base = np.concatenate(rings)[[self.ring_vertex(k, c.rings - 1)
                                          for k in self.handle_columns(side)]]
            points += [base + [0.0, 0.0, r * spacing] for r in range(1, c.handle_rows + 1)]
        vertices = np.concatenate(points)
        vertices.setflags(write=False)
        return vertices

    @cached_property
    def triangles(self) -> np.ndarray:
        """Vertex indices of every triangle, shape (T, 3)."""
        c = self.config
        triangles = []
        for j in range(c.rings - 1):
            for i in range(c.around):
                a, b = self.ring_vertex(i, j), self.ring_vertex(i + 1, j)
                top_a, top_b = self.ring_vertex(i, j + 1), self.ring_vertex(i + 1, j + 1)
                triangles += [(a, b, top_b), (a, top_b, top_a)]
        for i in range(c.around):  # bottom fan, facing down
            triangles.append((self.bottom_center, self.ring_vertex(i + 1, 0),
                              self.ring_vertex(i, 0)))
        for side in ("left", "right"):
            tab = self.handle_vertices(side)
            below = [self.ring_vertex(k, c.rings - 1) for k in self.handle_columns(side)]
            for row in tab:
                for k in range(c.handle_columns - 1):
                    triangles += [(below[k], below[k + 1], row[k + 1]),
                                  (below[k], row[k + 1], row[k])]
                below = list(row)
        result = np.array(triangles, dtype=np.int64)
        result.setflags(write=False)
        return result

    @cached_property
    def edges(self) -> np.ndarray:
        """Unique undirected mesh edges (i < j), shape (E, 2)."""
        t = self.triangles
        pairs = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
        result = np.unique(np.sort(pairs, axis=1), axis=0)
        result.setflags(write=False)
        return result

    @property
    def n_vertices(self) -> int:
        return len(self.vertices_m)
