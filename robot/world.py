"""Composes a MuJoCo world from a scene: floor, table, one free body per object."""

from dataclasses import dataclass

import mujoco
import numpy as np

from perception.pose import Pose
from perception.primitives import Box, Cylinder, Primitive, Sphere
from perception.rotations import quat_from_rotation
from perception.scene import TABLE, Scene
from robot.physics import PHYSICS, PhysicsConfig, apply_contact, apply_physics

TABLE_TOP_GEOM = "table_top"
OVERVIEW_CAMERA = "overview"
SIDE_CAMERA = "side"
"""Looks at the table from the robot's left, so a robot at the origin stays in view."""

_GEOM_TYPE = {
    "box": mujoco.mjtGeom.mjGEOM_BOX,
    "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
}


def principal_inertia(primitive: Primitive, mass_kg: float) -> list[float]:
    """Principal moments (kg m^2) of a solid of uniform density, about its centre."""
    if isinstance(primitive, Box):
        sx, sy, sz = primitive.size_m
        return [mass_kg / 12 * (sy**2 + sz**2), mass_kg / 12 * (sx**2 + sz**2),
                mass_kg / 12 * (sx**2 + sy**2)]
    if isinstance(primitive, Cylinder):
        r, h = primitive.radius_m, primitive.height_m
        lateral = mass_kg * (3 * r**2 + h**2) / 12
        return [lateral, lateral, mass_kg * r**2 / 2]
    assert isinstance(primitive, Sphere)
    return [0.4 * mass_kg * primitive.radius_m**2] * 3


def _add_table(spec: mujoco.MjSpec, scene: Scene, physics: PhysicsConfig) -> None:
    table = scene.table
    (cx, cy), (sx, sy, thickness) = table.center_xy_m, table.size_m
    body = spec.worldbody.add_body(name=TABLE, pos=[cx, cy, table.top_z_m - thickness / 2])
    top = body.add_geom(
        name=TABLE_TOP_GEOM, type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[sx / 2, sy / 2, thickness / 2], rgba=[0.72, 0.58, 0.42, 1.0],
    )
    apply_contact(top, physics.friction_sliding, physics)
    leg_height = table.top_z_m - thickness
    for i, (dx, dy) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)]):
        body.add_geom(
            name=f"table_leg_{i}", type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.025, 0.025, leg_height / 2],
            pos=[dx * (sx / 2 - 0.05), dy * (sy / 2 - 0.05), -thickness / 2 - leg_height / 2],
            rgba=[0.45, 0.35, 0.25, 1.0],
        )


def _add_objects(spec: mujoco.MjSpec, scene: Scene, physics: PhysicsConfig) -> None:
    for obj in scene.objects:
        body = spec.worldbody.add_body(
            name=obj.name, pos=list(obj.pose.position_m), quat=list(obj.pose.quat_wxyz)
        )
        body.add_freejoint(name=f"{obj.name}_free")
        body.explicitinertial = True
        body.mass = obj.mass_kg
        body.ipos = list(obj.com_offset_m)
        body.inertia = principal_inertia(obj.primitive, obj.mass_kg)
        geom = body.add_geom(
            name=obj.name, type=_GEOM_TYPE[obj.primitive.shape],
            size=obj.primitive.mujoco_size() + [0.0] * (3 - len(obj.primitive.mujoco_size())),
            rgba=list(obj.rgba), density=0.0,
        )
        apply_contact(geom, obj.friction, physics)


def _add_stage(spec: mujoco.MjSpec, scene: Scene) -> None:
    """Floor, lights and a default viewpoint looking at the table from the front left."""
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.5, 0.5, 0.5]
    spec.visual.quality.shadowsize = 4096
    spec.visual.global_.offwidth = 1920
    spec.visual.global_.offheight = 1080
    texture = spec.add_texture(
        name="floor_checker", type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, width=256, height=256,
        rgb1=[0.82, 0.84, 0.86], rgb2=[0.74, 0.76, 0.78],
    )
    spec.add_texture(
        name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT, width=512, height=512,
        rgb1=[0.85, 0.90, 0.96], rgb2=[0.55, 0.62, 0.72],
    )
    material = spec.add_material(name="floor", texrepeat=[8, 8])
    material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = texture.name
    spec.worldbody.add_geom(
        name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5, 5, 0.05], material="floor"
    )
    (cx, cy), top_z = scene.table.center_xy_m, scene.table.top_z_m
    spec.worldbody.add_light(pos=[cx - 0.6, cy + 0.8, top_z + 2.0], dir=[0.3, -0.4, -1.0],
                             castshadow=True)
    target = np.array([cx - 0.1, cy, top_z + 0.05])
    eye = target + np.array([-1.05, 0.6, 0.8])
    spec.worldbody.add_camera(
        name=OVERVIEW_CAMERA, pos=list(eye), quat=list(look_at_quat(eye, target)), fovy=45.0
    )
    side_target = np.array([cx - 0.35, cy, top_z + 0.1])
    side_eye = side_target + np.array([0.35, 1.6, 0.9])
    spec.worldbody.add_camera(
        name=SIDE_CAMERA, pos=list(side_eye), quat=list(look_at_quat(side_eye, side_target)),
        fovy=50.0,
    )


def look_at_quat(eye_m: np.ndarray, target_m: np.ndarray) -> np.ndarray:
    """Orientation of a MuJoCo camera (looks along its -z, y up) at `eye_m` facing `target_m`."""
    forward = (target_m - eye_m) / np.linalg.norm(target_m - eye_m)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    return quat_from_rotation(np.column_stack([right, up, -forward]))


def build_world_spec(scene: Scene, physics: PhysicsConfig = PHYSICS) -> mujoco.MjSpec:
    """An MjSpec of the scene: stage, table and objects, with the physics options set."""
    spec = mujoco.MjSpec()
    spec.modelname = "stacktamp_world"
    apply_physics(spec, physics)
    _add_stage(spec, scene)
    _add_table(spec, scene, physics)
    _add_objects(spec, scene, physics)
    return spec


@dataclass(frozen=True)
class World:
    """A compiled world and the addresses of each object's free joint."""

    model: mujoco.MjModel
    scene: Scene
    """The scene the world was built from (poses as placed, before settling)."""
    qpos_addresses: np.ndarray
    """Start of each object's 7 free-joint coordinates in qpos, shape (N,)."""
    qvel_addresses: np.ndarray
    """Start of each object's 6 free-joint velocities in qvel, shape (N,)."""

    @classmethod
    def from_spec(cls, spec: mujoco.MjSpec, scene: Scene) -> "World":
        model = spec.compile()
        joints = [model.joint(f"{name}_free") for name in scene.names]
        return cls(
            model=model, scene=scene,
            qpos_addresses=np.array([j.qposadr[0] for j in joints], dtype=int),
            qvel_addresses=np.array([j.dofadr[0] for j in joints], dtype=int),
        )

    def new_data(self) -> mujoco.MjData:
        data = mujoco.MjData(self.model)
        mujoco.mj_forward(self.model, data)
        return data

    def object_qpos(self, data: mujoco.MjData) -> np.ndarray:
        """Positions and quaternions of all objects, shape (N, 7)."""
        return data.qpos[self.qpos_addresses[:, None] + np.arange(7)].copy()

    def object_poses(self, data: mujoco.MjData) -> dict[str, Pose]:
        return {
            name: Pose(q[:3], q[3:]) for name, q in zip(self.scene.names, self.object_qpos(data),
                                                       strict=True)
        }

    def current_scene(self, data: mujoco.MjData) -> Scene:
        """The scene with every object at its simulated pose."""
        return self.scene.with_poses(self.object_poses(data))


def build_world(scene: Scene, physics: PhysicsConfig = PHYSICS) -> World:
    """Compiles the scene into a simulated world."""
    return World.from_spec(build_world_spec(scene, physics), scene)
