"""Physics settings shared by every simulated world (scenes, pushes, support ground truth)."""

import dataclasses
from dataclasses import dataclass

import mujoco


@dataclass(frozen=True)
class PhysicsConfig:
    """MuJoCo options and contact parameters, with the reason for each choice."""

    timestep_s: float = 0.002
    """2 ms: stable stacks of 0.1-1 kg objects with the stiff contacts below, 500 Hz control."""
    integrator: str = "implicitfast"
    """Implicit in velocity: damping and actuator gains stay stable at this timestep."""
    solver: str = "Newton"
    """Converges in a few iterations on stacks, where PGS/CG leave objects creeping."""
    iterations: int = 50
    cone: str = "elliptic"
    """Elliptic friction cones: no direction bias when objects slide under a push."""
    condim: int = 4
    """Sliding plus torsional friction, so pushed boxes do not spin freely about z."""
    friction_sliding: float = 0.6
    """Default sliding friction (cardboard on wood) when a scenario gives none."""
    friction_torsional: float = 0.005
    friction_rolling: float = 0.0001
    solref: tuple[float, float] = (0.005, 1.0)
    """Time constant 5 ms (2.5 timesteps, the least MuJoCo keeps stable), critically damped."""
    solimp: tuple[float, float, float, float, float] = (0.95, 0.99, 0.001, 0.5, 2.0)
    """High impedance reached within 1 mm of penetration: objects sink less than a millimetre."""
    gravity_m_s2: float = 9.81
    sleep_resting_bodies: bool = False
    """MuJoCo's sleeping of bodies at rest. Off by default: settling and support by removal
    move bodies by hand, which does not wake a sleeping island. On for push simulation,
    where the hand wakes what it touches: it halves the time per push (19 -> 8.5 ms on five
    boxes) and moves the results by a median of 1 µm (p90 0.4 mm) over 40 random pushes."""


PHYSICS = PhysicsConfig()
PUSH_PHYSICS = dataclasses.replace(PHYSICS, sleep_resting_bodies=True)
"""Push simulation (data generation, `stacktamp simulate`, simulated effects)."""


def apply_physics(spec: mujoco.MjSpec, physics: PhysicsConfig = PHYSICS) -> None:
    """Writes the global options of `physics` into `spec`."""
    spec.option.timestep = physics.timestep_s
    spec.option.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{physics.integrator.upper()}")
    spec.option.solver = getattr(mujoco.mjtSolver, f"mjSOL_{physics.solver.upper()}")
    spec.option.iterations = physics.iterations
    spec.option.cone = getattr(mujoco.mjtCone, f"mjCONE_{physics.cone.upper()}")
    spec.option.gravity = [0.0, 0.0, -physics.gravity_m_s2]
    if physics.sleep_resting_bodies:
        spec.option.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SLEEP)


def apply_contact(geom: mujoco.MjsGeom, friction: float, physics: PhysicsConfig = PHYSICS) -> None:
    """Sets the contact parameters of one geom."""
    geom.condim = physics.condim
    geom.friction = [friction, physics.friction_torsional, physics.friction_rolling]
    geom.solref = list(physics.solref)
    geom.solimp = list(physics.solimp)
