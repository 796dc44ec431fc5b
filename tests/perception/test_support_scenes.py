"""Hand-built scenes with known support relations (thesis Fig. 3.7 and friends)."""

import numpy as np

from perception.pose import Pose
from perception.primitives import Box, Cylinder, Primitive, Sphere
from perception.rotations import quat_from_yaw
from perception.scene import TABLE, Scene, SceneObject, Table

TABLE_TOP_Z_M = 0.85
STANDARD_TABLE = Table(size_m=(1.2, 1.6, 0.04), top_z_m=TABLE_TOP_Z_M, center_xy_m=(0.75, 0.0))


def placed(
    name: str,
    primitive: Primitive,
    x: float,
    y: float,
    bottom_z: float = TABLE_TOP_Z_M,
    yaw: float = 0.0,
    quat: np.ndarray | None = None,
) -> SceneObject:
    """An object whose lowest point is at `bottom_z`."""
    quat = quat_from_yaw(yaw) if quat is None else np.asarray(quat, dtype=float)
    rotation = Pose(np.zeros(3), quat).rotation
    center_z = bottom_z + primitive.half_height_m(rotation)
    return SceneObject(name, primitive, Pose(np.array([x, y, center_z]), quat), mass_kg=0.2)


def top_of(obj: SceneObject) -> float:
    return obj.bottom_z_m + 2.0 * obj.primitive.half_height_m(obj.pose.rotation)


def scene(*objects: SceneObject, table: Table = STANDARD_TABLE) -> Scene:
    return Scene(table, tuple(objects))


def stack_scene() -> Scene:
    """Fig. 3.7a: C on the table, A on C, B on A; only bottom-up support."""
    c = placed("C", Box((0.20, 0.20, 0.10)), 0.6, 0.1)
    a = placed("A", Box((0.15, 0.15, 0.10)), 0.6, 0.1, top_of(c))
    b = placed("B", Box((0.10, 0.10, 0.10)), 0.6, 0.1, top_of(a))
    return scene(c, a, b)


def overhang_scene() -> Scene:
    """Fig. 3.7b: A lies on C with 75 % of it overhanging; B stands on A above C."""
    c = placed("C", Box((0.10, 0.10, 0.10)), 0.5, 0.1)
    a = placed("A", Box((0.40, 0.10, 0.05)), 0.62, 0.1, top_of(c))
    b = placed("B", Box((0.08, 0.08, 0.08)), 0.5, 0.1, top_of(a))
    return scene(c, a, b)


def side_by_side_scene() -> Scene:
    """Fig. 3.7c: A and the lower C touch side by side (vertical plane); B stands on A."""
    a = placed("A", Box((0.10, 0.10, 0.10)), 0.5, 0.1)
    c = placed("C", Box((0.10, 0.10, 0.08)), 0.6, 0.1)
    b = placed("B", Box((0.06, 0.06, 0.06)), 0.48, 0.1, top_of(a))
    return scene(a, c, b)


def two_stack_scene() -> Scene:
    a1 = placed("a1", Box((0.12, 0.12, 0.08)), 0.6, -0.2, yaw=0.3)
    a2 = placed("a2", Cylinder(0.04, 0.10), 0.6, -0.2, top_of(a1))
    b1 = placed("b1", Cylinder(0.06, 0.08), 0.6, 0.2)
    b2 = placed("b2", Box((0.08, 0.06, 0.05)), 0.6, 0.2, top_of(b1), yaw=-0.5)
    return scene(a1, a2, b1, b2)


def bridge_scene() -> Scene:
    """A plank P on two boxes L and R, a box T on P's middle; the support hull spans the gap."""
    left = placed("L", Box((0.10, 0.10, 0.10)), 0.40, 0.0)
    right = placed("R", Box((0.10, 0.10, 0.10)), 0.60, 0.0)
    plank = placed("P", Box((0.35, 0.10, 0.03)), 0.50, 0.0, top_of(left))
    top = placed("T", Box((0.06, 0.06, 0.06)), 0.50, 0.0, top_of(plank))
    return scene(left, right, plank, top)


def mixed_shapes_scene() -> Scene:
    """A cylinder lying on the table under a box, a sphere on a standing cylinder."""
    lying = np.array([np.cos(np.pi / 4), np.sin(np.pi / 4), 0.0, 0.0])  # axis along world y
    roll = placed("roll", Cylinder(0.04, 0.20), 0.5, -0.3, quat=lying)
    lid = placed("lid", Box((0.10, 0.15, 0.02)), 0.5, -0.3, top_of(roll))
    can = placed("can", Cylinder(0.05, 0.12), 0.8, 0.3)
    ball = placed("ball", Sphere(0.04), 0.8, 0.3, top_of(can))
    return scene(roll, lid, can, ball)


ALL_SCENES = {
    "stack": stack_scene,
    "overhang": overhang_scene,
    "side_by_side": side_by_side_scene,
    "two_stack": two_stack_scene,
    "bridge": bridge_scene,
    "mixed_shapes": mixed_shapes_scene,
}


def mirrored(original: Scene) -> Scene:
    """The scene reflected in the x-z plane (y -> -y); primitives are mirror-symmetric."""
    cx, cy = original.table.center_xy_m
    table = Table(original.table.size_m, original.table.top_z_m, (cx, -cy))
    objects = []
    for obj in original.objects:
        x, y, z = obj.pose.position_m
        w, qx, qy, qz = obj.pose.quat_wxyz
        objects.append(obj.with_pose(Pose(np.array([x, -y, z]), np.array([w, -qx, qy, -qz]))))
    return Scene(table, tuple(objects))


def test_scenes_stand_on_the_table() -> None:
    for build in ALL_SCENES.values():
        built = build()
        assert TABLE not in built.names
        assert abs(min(obj.bottom_z_m for obj in built.objects) - TABLE_TOP_Z_M) < 1e-12
