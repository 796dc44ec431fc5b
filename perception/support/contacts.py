"""Contact detection with MuJoCo: which sampled objects touch, and along which normal.

One collision-only `MjModel` is compiled per scene with `MjSpec`: the table is a static box,
each object gets one free body per primitive type it may take. For each sample the bodies'
poses (`qpos`) and the geoms' sizes are written in place and `mj_collision` runs; its
broadphase prunes pairs whose bounding spheres plus margin cannot touch.
"""

from dataclasses import dataclass

import mujoco
import numpy as np

from perception.primitives import SHAPES, Primitive
from perception.scene import Table
from perception.support.samples import SceneSamples

_GEOM_TYPES = {
    "box": mujoco.mjtGeom.mjGEOM_BOX,
    "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
}
_PARKED_M = 1.0e3
"""Unused geoms (a primitive type an object does not take in a sample) wait this far away."""


@dataclass(frozen=True)
class ContactField:
    """Pairwise contacts over samples; node 0 is the table, node i + 1 is object i."""

    touching: np.ndarray
    """(m, N, N) bool, symmetric: the pair is closer than the contact margin."""
    normal: np.ndarray
    """(m, N, N, 3): unit mean contact normal pointing from row node to column node."""
    distance_m: np.ndarray
    """(m, N, N): smallest signed distance of the pair (inf where not touching)."""


def _local_half_extents(primitive: Primitive) -> np.ndarray:
    """Half extents (3,) of the primitive's box in its own frame (MuJoCo's `geom_aabb`)."""
    size = primitive.mujoco_size()
    if primitive.shape == "box":
        return np.asarray(size, dtype=float)
    if primitive.shape == "cylinder":
        return np.array([size[0], size[0], size[1]])
    return np.full(3, size[0])


def _padded_size(primitive: Primitive) -> np.ndarray:
    size = np.zeros(3)
    values = primitive.mujoco_size()
    size[: len(values)] = values
    return size


class ContactModel:
    """Collision-only MuJoCo model of a table and objects, reused for every sample."""

    def __init__(self, table: Table, shapes_per_object: list[set[str]], margin_m: float) -> None:
        self.margin_m = float(margin_m)
        spec = mujoco.MjSpec()
        spec.option.gravity = [0.0, 0.0, 0.0]
        (cx, cy), (sx, sy, sz) = table.center_xy_m, table.size_m
        spec.worldbody.add_geom(
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[sx / 2, sy / 2, sz / 2],
            pos=[cx, cy, table.top_z_m - sz / 2],
            margin=self.margin_m,
        )
        # geom g (g >= 1) belongs to node _geom_node[g] and has primitive type _geom_shape[g].
        self._geom_node = [0]
        self._geom_shape = [""]
        for index, shapes in enumerate(shapes_per_object):
            for shape in (s for s in SHAPES if s in shapes):
                body = spec.worldbody.add_body(name=f"object{index}_{shape}")
                body.add_freejoint()
                body.add_geom(
                    type=_GEOM_TYPES[shape], size=[0.05, 0.05, 0.05], margin=self.margin_m
                )
                self._geom_node.append(index + 1)
                self._geom_shape.append(shape)
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.node_count = len(shapes_per_object) + 1
        self._node_of_geom = np.asarray(self._geom_node)

    def _sample_arrays(self, samples: SceneSamples) -> dict[str, np.ndarray]:
        """Per-sample qpos, sizes, bounding radii, local AABBs and contact flags of all geoms."""
        m, geoms = samples.sample_count, len(self._geom_node) - 1
        qpos = np.zeros((m, geoms, 7))
        qpos[:, :, 0] = _PARKED_M * (1 + np.arange(geoms))
        qpos[:, :, 2] = -_PARKED_M
        qpos[:, :, 3] = 1.0
        size = np.full((m, geoms, 3), 0.01)
        rbound = np.full((m, geoms), 0.01)
        aabb = np.full((m, geoms, 3), 0.01)
        active = np.zeros((m, geoms), dtype=np.int32)
        slot = {
            (node, shape): g - 1
            for g, (node, shape) in enumerate(zip(self._geom_node, self._geom_shape, strict=True))
            if g > 0
        }
        for i, object_samples in enumerate(samples.geometry):
            for k, posed in enumerate(object_samples):
                g = slot[(i + 1, posed.primitive.shape)]
                qpos[k, g, :3] = posed.pose.position_m
                qpos[k, g, 3:] = posed.pose.quat_wxyz
                size[k, g] = _padded_size(posed.primitive)
                rbound[k, g] = posed.primitive.bounding_radius_m
                aabb[k, g] = _local_half_extents(posed.primitive)
                active[k, g] = 1
        return {"qpos": qpos, "size": size, "rbound": rbound, "aabb": aabb, "active": active}

    def detect(self, samples: SceneSamples) -> ContactField:
        """Contacts of every sample (thesis §3.3.1: objects enlarged by the contact margin δc)."""
        model, data = self.model, self.data
        arrays = self._sample_arrays(samples)
        m, n = samples.sample_count, self.node_count
        normal_sum = np.zeros((m, n, n, 3))
        distance = np.full((m, n, n), np.inf)
        for k in range(m):
            data.qpos[:] = arrays["qpos"][k].ravel()
            model.geom_size[1:] = arrays["size"][k]
            model.geom_rbound[1:] = arrays["rbound"][k]
            model.geom_aabb[1:, 3:] = arrays["aabb"][k]
            model.geom_contype[1:] = arrays["active"][k]
            model.geom_conaffinity[1:] = arrays["active"][k]
            mujoco.mj_kinematics(model, data)
            mujoco.mj_collision(model, data)
            if data.ncon == 0:
                continue
            contact = data.contact
            nodes = self._node_of_geom[contact.geom]  # (ncon, 2)
            frame_normal = contact.frame[:, :3]  # from geom1 to geom2
            dist = contact.dist
            keep = (nodes[:, 0] != nodes[:, 1]) & (dist < self.margin_m)
            a, b, frame_normal, dist = (
                nodes[keep, 0],
                nodes[keep, 1],
                frame_normal[keep],
                dist[keep],
            )
            np.add.at(normal_sum[k], (a, b), frame_normal)
            np.add.at(normal_sum[k], (b, a), -frame_normal)
            np.minimum.at(distance[k], (a, b), dist)
            np.minimum.at(distance[k], (b, a), dist)
        touching = np.isfinite(distance)
        length = np.linalg.norm(normal_sum, axis=-1, keepdims=True)
        normal = np.divide(normal_sum, length, out=np.zeros_like(normal_sum), where=length > 0)
        return ContactField(touching=touching, normal=normal, distance_m=distance)


def contact_model_for(samples: SceneSamples, margin_m: float) -> ContactModel:
    """The collision model of a sampled scene, with a body for each type each object takes."""
    shapes = [
        {posed.primitive.shape for posed in object_samples} for object_samples in samples.geometry
    ]
    return ContactModel(samples.table, shapes, margin_m)
