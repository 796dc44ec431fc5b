"""Physics settings of the bag world (MuJoCo flex cloth), with the reason for each value.

Kept apart from `robot.physics.PHYSICS` (rigid scenes with the robot) because flex
elasticity constrains the integrator: MuJoCo 4 no longer integrates flex elasticity
implicitly under `implicit`/`implicitfast` and refuses to compile such a model, and
explicit Euler diverges within 30 ms at the timesteps below.
"""

from dataclasses import dataclass

import mujoco


@dataclass(frozen=True)
class BagMaterial:
    """Elasticity of the bag cloth (`<flexcomp><elasticity>`): bending ∝ young · thickness³."""

    name: str
    young_pa: float
    thickness_m: float
    poisson: float = 0.2
    damping: float = 0.002
    """Damping of the elastic forces [s] (`<elasticity damping>`); larger values (0.01,
    0.05) did not calm the bouncing that the CG solver caused (see `BagPhysics.solver`)."""
    obi_bend: float = 0.0
    """The thesis's Obi bending parameter of the matching material (dataset key
    `clothmaterial_bend`: 0.1 soft, 0.01 stiff)."""


SOFT = BagMaterial("soft", young_pa=1e6, thickness_m=3e-4, obi_bend=0.1)
"""Folds under its own weight: a lifted bag hangs in narrow folds. Young's modulus
1 MPa: at 5e4 Pa the handle tab stretched to twice its length before the bag left the
table."""
STIFF = BagMaterial("stiff", young_pa=1e6, thickness_m=1e-3, obi_bend=0.01)
"""37 × the bending stiffness of SOFT (thickness³): a lifted bag keeps a wide pouch."""
MATERIALS = {m.name: m for m in (SOFT, STIFF)}


@dataclass(frozen=True)
class BagPhysics:
    """MuJoCo options and contact parameters of the bag world."""

    timestep_s: float = 0.01
    """10 ms: 10 steps per recorded frame (10 Hz); stable in all four actions, with the
    sphere inside and with pushes into the cloth, and half the time of 5 ms (about 2 s
    per 6 s trajectory with 241 vertices)."""
    integrator: str = "discrete"
    """The one integrator that treats flex elasticity implicitly in MuJoCo 4 (see above)."""
    solver: str = "Newton"
    """The discrete integrator solves the stiff cloth elasticity in the constraint solver:
    CG did not converge there even with 100 iterations, and the unconverged forces made
    the bag bounce on the table (vertices jumping 10-20 cm between frames); with Newton
    the largest moves per frame (1.6-4.7 cm in 8 test trajectories) are the hand's, at
    about the same cost (2 s per trajectory)."""
    iterations: int = 30
    gravity_m_s2: float = 9.81
    bag_mass_kg: float = 0.1
    vertex_radius_m: float = 0.004
    """Collision radius of the cloth's vertices and triangles (its half thickness for
    contacts)."""
    cloth_friction: float = 0.6
    sphere_friction: float = 0.5
    solref: tuple[float, float] = (0.02, 1.0)
    """Contact and grasp time constant of 2 timesteps (the least MuJoCo keeps stable),
    critically damped."""
    effector_mass_kg: float = 0.2
    effector_friction: float = 0.05
    """The effector slides (its joints do not rotate): little friction with the table."""
    effector_kp_n_m: float = 200.0
    """Servo stiffness: 1 cm of lag costs 2 N."""
    effector_force_n: float = 4.0
    """Servo force limit: pushes spheres and cloth, but a blocked effector stops."""
    sphere_damping_n_s_m: float = 0.03
    """Damping of the spheres' free joints: with no rolling friction a pushed sphere would
    roll on for metres; this stops a 3 cm sphere (34 g) within about a second."""
    sphere_density_kg_m3: float = 300.0
    """Wooden-ball-like: light enough that the cloth can hold one inside."""


BAG_PHYSICS = BagPhysics()


def apply_bag_physics(spec: mujoco.MjSpec, physics: BagPhysics = BAG_PHYSICS) -> None:
    """Writes the global options of `physics` into `spec`."""
    spec.option.timestep = physics.timestep_s
    spec.option.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{physics.integrator.upper()}")
    spec.option.solver = getattr(mujoco.mjtSolver, f"mjSOL_{physics.solver.upper()}")
    spec.option.iterations = physics.iterations
    spec.option.gravity = [0.0, 0.0, -physics.gravity_m_s2]
