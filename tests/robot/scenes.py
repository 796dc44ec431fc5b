"""Canonical hand-built scenes for world and support tests (thesis Fig. 3.7)."""

from perception.pose import Pose
from perception.primitives import Box
from perception.scene import Scene, SceneObject, Table

TABLE_TOP_Z_M = 0.85
TABLE = Table(size_m=(1.2, 1.6, 0.04), top_z_m=TABLE_TOP_Z_M, center_xy_m=(0.75, 0.0))


def box(name: str, size: tuple[float, float, float], x: float, y: float, bottom_z: float,
        mass: float = 0.2, com_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> SceneObject:
    """A box whose bottom face is at `bottom_z` (m)."""
    return SceneObject(
        name=name, primitive=Box(size), pose=Pose([x, y, bottom_z + size[2] / 2], [1, 0, 0, 0]),
        mass_kg=mass, com_offset_m=com_offset,
    )


def two_stack() -> Scene:
    return Scene(TABLE, (
        box("bottom", (0.12, 0.12, 0.10), 0.6, 0.0, TABLE_TOP_Z_M, 0.4),
        box("top", (0.08, 0.08, 0.08), 0.6, 0.0, TABLE_TOP_Z_M + 0.10),
    ))


def side_by_side() -> Scene:
    return Scene(TABLE, (
        box("left_box", (0.10, 0.10, 0.10), 0.6, 0.05, TABLE_TOP_Z_M),
        box("right_box", (0.10, 0.10, 0.12), 0.6, -0.0505, TABLE_TOP_Z_M),
    ))


def bridge() -> Scene:
    return Scene(TABLE, (
        box("left_pillar", (0.08, 0.08, 0.10), 0.6, 0.08, TABLE_TOP_Z_M),
        box("right_pillar", (0.08, 0.08, 0.10), 0.6, -0.08, TABLE_TOP_Z_M),
        box("plank", (0.08, 0.26, 0.02), 0.6, 0.0, TABLE_TOP_Z_M + 0.10, 0.15),
    ))


def overhang(container_com_y_m: float = 0.0) -> Scene:
    """Fig. 3.7b: A lies on C with a large overhang; B on A's supported end holds it down."""
    c_top = TABLE_TOP_Z_M + 0.12
    return Scene(TABLE, (
        box("C", (0.12, 0.12, 0.12), 0.62, 0.05, TABLE_TOP_Z_M, 0.5),
        box("A", (0.09, 0.26, 0.07), 0.62, -0.04, c_top, 0.12, (0.0, container_com_y_m, 0.0)),
        box("B", (0.09, 0.08, 0.08), 0.62, 0.05, c_top + 0.07, 0.3),
    ))


def mirrored(scene: Scene) -> Scene:
    """The scene reflected through the x-z plane (y -> -y); boxes stay boxes."""
    objects = []
    for obj in scene.objects:
        x, y, z = obj.pose.position_m
        cx, cy, cz = obj.com_offset_m
        objects.append(SceneObject(obj.name, obj.primitive, Pose([x, -y, z], [1, 0, 0, 0]),
                                   obj.mass_kg, obj.friction, (cx, -cy, cz), obj.rgba))
    return Scene(scene.table, tuple(objects))
