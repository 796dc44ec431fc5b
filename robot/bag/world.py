"""The bag world: a table, a flex-cloth bag with two handles, rigid spheres, grippers.

The bag is a MuJoCo `flexcomp` (type "direct", dim 2, one body with three slide dofs
per vertex) built from `robot.bag.mesh.BagMesh`; a flexcomp is a compile-time macro that
only MJCF can express, so the bag is parsed from a short MJCF string and every other
element is added through `mujoco.MjSpec`.

Grasping: each held vertex (the top row of a handle tab) has its own mocap body and a
`connect` equality between the two. A connect keeps a point of the mocap body on a point
of the vertex body, so translating a handle's mocap bodies drags the held vertices
along while the cloth around them bends freely; switching the equality off
(`release`) lets the handle go, and `grasp` re-attaches it wherever the vertices are
then (mocap bodies moved onto them first). Flex `<pin>`s were not used: a pinned vertex
is welded to its parent for good and cannot be moved or released at run time.

The table top is the plane z = 0 of the world; the bag stands on it with its bottom
centre at the origin. The pushing effector is a sphere that collides with the
cloth and the spheres, servoed along its path (`_add_effector`); the other
spheres are free bodies.
"""

from dataclasses import dataclass

import mujoco
import numpy as np

from robot.bag.mesh import BAG_MESH, BagMesh, BagMeshConfig
from robot.bag.physics import BAG_PHYSICS, BagMaterial, BagPhysics, apply_bag_physics

SIDES = ("left", "right")
CAMERA = "bag_overview"
TABLE_SIZE_M = (2.0, 2.0, 0.04)
"""Large, so that pushed spheres roll out on it rather than off it."""


@dataclass(frozen=True)
class Sphere:
    """A rigid sphere: centre in the world [m], radius [m]."""

    position_m: tuple[float, float, float]
    radius_m: float


@dataclass(frozen=True)
class BagScene:
    """Everything that makes one bag world."""

    material: BagMaterial
    spheres: tuple[Sphere, ...] = ()
    """Free spheres (the one inside the bag, if any, first)."""
    effector_radius_m: float | None = None
    """Radius of the pushing effector; None: no effector."""
    effector_start_m: tuple[float, float, float] = (0.0, 0.0, -1.0)
    mesh: BagMeshConfig = BAG_MESH


def _bag_mjcf(mesh: BagMesh, material: BagMaterial, physics: BagPhysics) -> str:
    points = " ".join(f"{v:.6f}" for v in mesh.vertices_m.ravel())
    elements = " ".join(str(int(i)) for i in mesh.triangles.ravel())
    # Lifted by the vertex radius so the bottom rests on the table instead of in it.
    return f"""<mujoco><worldbody>
  <flexcomp name="bag" type="direct" dim="2" dof="full" radius="{physics.vertex_radius_m}"
      mass="{physics.bag_mass_kg}" pos="0 0 {physics.vertex_radius_m}" rgba="0.85 0.8 0.7 1"
      point="{points}" element="{elements}">
    <elasticity young="{material.young_pa}" poisson="{material.poisson}"
        thickness="{material.thickness_m}" damping="{material.damping}" elastic2d="both"/>
    <contact condim="3" solref="{physics.solref[0]} {physics.solref[1]}"
        friction="{physics.cloth_friction}" selfcollide="none"/>
  </flexcomp>
</worldbody></mujoco>"""


def build_bag_spec(scene: BagScene, physics: BagPhysics = BAG_PHYSICS) -> mujoco.MjSpec:
    """The world's spec: bag (flexcomp), table, spheres, effector, grippers and grasps."""
    mesh = BagMesh(scene.mesh)
    spec = mujoco.MjSpec.from_string(_bag_mjcf(mesh, scene.material, physics))
    apply_bag_physics(spec, physics)
    spec.visual.global_.offwidth, spec.visual.global_.offheight = 1280, 960
    world = spec.worldbody
    world.add_light(pos=[0.0, -0.3, 1.5], dir=[0.0, 0.2, -1.0], diffuse=[0.8, 0.8, 0.8])
    world.add_camera(name=CAMERA, pos=[0.62, -0.62, 0.5], xyaxes=[1, 1, 0, -0.32, 0.32, 0.89])
    sx, sy, sz = TABLE_SIZE_M
    world.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_BOX, size=[sx / 2, sy / 2, sz / 2],
                   pos=[0.0, 0.0, -sz / 2], rgba=[0.55, 0.42, 0.3, 1.0],
                   friction=[physics.sphere_friction, 0.005, 0.0001])
    for i, sphere in enumerate(scene.spheres):
        body = world.add_body(name=f"sphere_{i}", pos=list(sphere.position_m))
        body.add_freejoint().damping = [physics.sphere_damping_n_s_m, 0.0, 0.0]
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[sphere.radius_m, 0, 0],
                      density=physics.sphere_density_kg_m3,
                      rgba=[0.2, 0.45 + 0.1 * (i % 3), 0.8, 1],
                      friction=[physics.sphere_friction, 0.005, 0.0001],
                      solref=list(physics.solref))
    if scene.effector_radius_m is not None:
        _add_effector(spec, scene, physics)
    lift = np.array([0.0, 0.0, physics.vertex_radius_m])
    for side in SIDES:
        for k, vertex in enumerate(mesh.handle_top(side)):
            name = f"grip_{side}_{k}"
            grip = world.add_body(name=name, mocap=True,
                                  pos=list(mesh.vertices_m[vertex] + lift))
            grip.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.006, 0, 0],
                          contype=0, conaffinity=0, group=1,
                          rgba=[0.8, 0.1, 0.1, 1] if side == "left" else [0.1, 0.1, 0.8, 1])
            spec.add_equality(name=name, type=mujoco.mjtEq.mjEQ_CONNECT, name1=name,
                              name2=f"bag_{vertex}", objtype=mujoco.mjtObj.mjOBJ_BODY,
                              data=np.zeros(12), solref=list(physics.solref))
    return spec


def _add_effector(spec: mujoco.MjSpec, scene: BagScene, physics: BagPhysics) -> None:
    """A sphere on x, y, z slides, servoed in x and y to the commanded path.

    A mocap (kinematic) sphere had infinite mass: meeting a smaller sphere above its
    centre, it pressed it into the table until the contact threw it off at metres per
    second. The servo's force limit lets the effector be blocked instead, as a hand
    would; z is free, so it rests on the table.
    """
    effector = spec.worldbody.add_body(name="effector", pos=list(scene.effector_start_m))
    for axis, name in ((0, "x"), (1, "y"), (2, "z")):
        direction = [0.0, 0.0, 0.0]
        direction[axis] = 1.0
        effector.add_joint(name=f"effector_{name}", type=mujoco.mjtJoint.mjJNT_SLIDE,
                           axis=direction)
    effector.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[scene.effector_radius_m, 0, 0],
                      mass=physics.effector_mass_kg, rgba=[0.95, 0.95, 0.95, 1],
                      friction=[physics.effector_friction, 0.005, 0.0001],
                      solref=list(physics.solref))
    for name in ("x", "y"):
        actuator = spec.add_actuator(name=f"effector_{name}", target=f"effector_{name}",
                                     trntype=mujoco.mjtTrn.mjTRN_JOINT)
        actuator.set_to_position(kp=physics.effector_kp_n_m,
                                 kv=2 * (physics.effector_kp_n_m * physics.effector_mass_kg) ** 0.5)
        actuator.forcelimited = True
        actuator.forcerange = [-physics.effector_force_n, physics.effector_force_n]


class BagWorld:
    """A compiled bag world and its state, with grasp, release and state read-out."""

    def __init__(self, scene: BagScene, physics: BagPhysics = BAG_PHYSICS) -> None:
        self.scene = scene
        self.physics = physics
        self.mesh = BagMesh(scene.mesh)
        self.model = build_bag_spec(scene, physics).compile()
        self.data = mujoco.MjData(self.model)
        self._grip_mocap = {side: [self.model.body(f"grip_{side}_{k}").mocapid[0]
                                   for k in range(len(self.mesh.handle_top(side)))]
                            for side in SIDES}
        self._grip_bodies = {side: [self.model.body(f"grip_{side}_{k}").id
                                    for k in range(len(self.mesh.handle_top(side)))]
                             for side in SIDES}
        self._grip_eq = {side: [self.model.equality(f"grip_{side}_{k}").id
                                for k in range(len(self.mesh.handle_top(side)))]
                         for side in SIDES}
        self._sphere_joint = [self.model.joint(self.model.body(f"sphere_{i}").jntadr[0]).qposadr[0]
                              for i in range(len(scene.spheres))]
        self._effector = (self.model.joint("effector_x").qposadr[0]
                          if scene.effector_radius_m is not None else None)
        self._effector_start = np.array(scene.effector_start_m)
        mujoco.mj_forward(self.model, self.data)

    # --- state -------------------------------------------------------------------------
    def cloth_m(self) -> np.ndarray:
        """Bag vertex positions, shape (V, 3)."""
        return self.data.flexvert_xpos.copy()

    def spheres_m(self) -> np.ndarray:
        """Centre and radius of each free sphere, shape (K, 4)."""
        out = np.zeros((len(self.scene.spheres), 4))
        for i, (address, sphere) in enumerate(zip(self._sphere_joint, self.scene.spheres,
                                                  strict=True)):
            out[i, :3] = self.data.qpos[address:address + 3]
            out[i, 3] = sphere.radius_m
        return out

    def held(self, side: str) -> bool:
        return bool(self.data.eq_active[self._grip_eq[side][0]])

    def grip_m(self, side: str) -> np.ndarray:
        """Positions of a handle's gripper points, shape (handle_columns, 3)."""
        return self.data.mocap_pos[self._grip_mocap[side]].copy()

    # --- control -----------------------------------------------------------------------
    def set_grip(self, side: str, positions_m: np.ndarray) -> None:
        """Moves a handle's gripper points (mocap bodies) to `positions_m` (columns, 3)."""
        self.data.mocap_pos[self._grip_mocap[side]] = positions_m

    def release(self, side: str) -> None:
        self.data.eq_active[self._grip_eq[side]] = 0
        self._show_grip(side, False)

    def _show_grip(self, side: str, visible: bool) -> None:
        for mocap_body in self._grip_bodies[side]:
            self.model.geom_rgba[self.model.body_geomadr[mocap_body], 3] = float(visible)

    def grasp(self, side: str) -> None:
        """Holds the handle's top vertices where they are now."""
        top = self.mesh.handle_top(side)
        self.set_grip(side, self.data.flexvert_xpos[top])
        # The connect anchors were fixed at compile time with grip and vertex coincident.
        self.data.eq_active[self._grip_eq[side]] = 1
        self._show_grip(side, True)

    def set_effector(self, position_m: np.ndarray) -> None:
        """Commands the effector's servo to `position_m` (x and y; z is left to contact)."""
        if self._effector is None:
            raise ValueError("this bag scene has no effector")
        self.data.ctrl[:2] = np.asarray(position_m)[:2] - self._effector_start[:2]

    def effector_m(self) -> np.ndarray:
        """The effector's centre, shape (3,)."""
        if self._effector is None:
            raise ValueError("this bag scene has no effector")
        return self._effector_start + self.data.qpos[self._effector:self._effector + 3]

    def step(self, steps: int = 1) -> None:
        mujoco.mj_step(self.model, self.data, nstep=steps)

    def stable(self) -> bool:
        """Whether the state is finite (the simulation did not diverge)."""
        return bool(np.isfinite(self.data.qpos).all() and np.isfinite(self.data.qvel).all())
