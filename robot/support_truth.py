"""Ground-truth support by removal (thesis §3.4.1).

"We determined support relations of each object by registering what other objects
move due to the removal of the inspected object": each object in turn is taken out
of the settled world, the rest is simulated for a while, and every object that moved
is supported by the removed one.
"""

from dataclasses import dataclass
from math import radians

import mujoco
import numpy as np

from perception.rotations import angle_between_quats_rad
from perception.scene import TABLE
from perception.support_graph import SupportEdge, SupportGraph, SupportKind
from robot.world import TABLE_TOP_GEOM, World


@dataclass(frozen=True)
class RemovalThresholds:
    """When an object counts as moved after a removal, and when two objects touch."""

    translation_m: float = 0.01
    """1 cm: above settling creep (< 1 mm), below any fall or slide that matters."""
    rotation_rad: float = radians(5.0)
    """5°: a box that starts to tip passes this within a fraction of a second."""
    observe_s: float = 1.0
    """Simulated time after the removal; an unsupported object falls 4.9 m in 1 s."""
    contact_distance_m: float = 0.002
    """Surfaces closer than 2 mm touch: direct support (MuJoCo penetration is < 1 mm)."""


REMOVAL = RemovalThresholds()

_PARKING_SPOT_M = np.array([50.0, 50.0, 1.0])
"""Removed objects are moved here, far from the table, onto the floor."""


def moved_after_removal(
    world: World, settled_qpos: np.ndarray, removed: int,
    thresholds: RemovalThresholds = REMOVAL,
) -> np.ndarray:
    """Which objects (bool, shape (N,)) move when object `removed` is taken away."""
    data = mujoco.MjData(world.model)
    data.qpos[:] = settled_qpos
    data.qvel[:] = 0.0
    address = world.qpos_addresses[removed]
    data.qpos[address:address + 3] = _PARKING_SPOT_M + [2.0 * removed, 0.0, 0.0]
    before = world.object_qpos(data)
    steps = int(round(thresholds.observe_s / world.model.opt.timestep))
    mujoco.mj_step(world.model, data, nstep=steps)
    after = world.object_qpos(data)
    translation = np.linalg.norm(after[:, :3] - before[:, :3], axis=1)
    rotation = angle_between_quats_rad(after[:, 3:], before[:, 3:])
    moved = (translation > thresholds.translation_m) | (rotation > thresholds.rotation_rad)
    moved[removed] = False
    return moved


def touching(world: World, data: mujoco.MjData, geom_a: str, geom_b: str,
             thresholds: RemovalThresholds = REMOVAL) -> bool:
    """Whether two geoms are within the contact distance in the state of `data`."""
    a, b = world.model.geom(geom_a).id, world.model.geom(geom_b).id
    fromto = np.zeros(6)
    distance = mujoco.mj_geomDistance(
        world.model, data, a, b, thresholds.contact_distance_m * 10, fromto
    )
    return distance < thresholds.contact_distance_m


def support_by_removal(
    world: World, settled_qpos: np.ndarray, thresholds: RemovalThresholds = REMOVAL
) -> SupportGraph:
    """Support graph with p in {0, 1}: removal edges between objects, contact edges from the table.

    An edge between objects that do not touch is marked `direct=False`.
    """
    names = world.scene.names
    data = mujoco.MjData(world.model)
    data.qpos[:] = settled_qpos
    mujoco.mj_forward(world.model, data)
    edges = [
        SupportEdge(TABLE, name, 1.0, SupportKind.CONTACT)
        for name in names if touching(world, data, TABLE_TOP_GEOM, name, thresholds)
    ]
    for index, supporter in enumerate(names):
        moved = moved_after_removal(world, settled_qpos, index, thresholds)
        for supported in np.asarray(names)[moved]:
            direct = touching(world, data, supporter, str(supported), thresholds)
            edges.append(SupportEdge(supporter, str(supported), 1.0, SupportKind.REMOVAL, direct))
    return SupportGraph(objects=(TABLE, *names), edges=tuple(edges))
