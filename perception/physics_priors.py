"""What a camera cannot see: the physical parameters of a perceived object, as estimates.

The robot knows an object's shape and size from its fit, never its mass, friction or the
centre of mass. It estimates them from priors: the mass from the fitted volume and a
density prior, the friction from a prior over household packaging on a table, the centre
of mass at the geometric centre. Drawn scenes (`planner.refinement.drawn_scenes`) sample the same
priors, so the dry runs see the spread of physics the estimate stands for.
"""

from dataclasses import dataclass

import numpy as np

from perception.primitives import Primitive

__all__ = ["PHYSICS_PRIORS", "PhysicsPriors"]


@dataclass(frozen=True)
class PhysicsPriors:
    """Priors over the parameters a camera cannot see (SI units)."""

    density_median_kg_m3: float = 300.0
    """Median of a log-normal density prior. Packaged household goods of the YCB set (Calli
    et al., 2015: boxes of food, cans, cups) span roughly 70-1200 kg/m³ over their bounding
    volume; the geometric mean of the shipped scenarios' objects is about 250 kg/m³."""
    density_log_sigma: float = 0.7
    """Standard deviation of ln(density): a factor of 2 either way at one sigma, 4 at two,
    which covers that span."""
    friction_mean: float = 0.6
    """Mean sliding friction of cardboard and plastic on a wooden or laminated table
    (typical handbook values 0.4-0.8); the data generation's default (prediction.push)."""
    friction_half_range: float = 0.2
    """The friction prior is uniform on mean ± this."""
    mass_min_kg: float = 0.01
    """Estimates are clipped to a mass a pushed object can have: no weightless foil."""

    def mass_kg(self, primitive: Primitive) -> float:
        """The prior's median mass of an object of this fitted shape and size."""
        return max(self.mass_min_kg, self.density_median_kg_m3 * primitive.volume_m3)

    def sample_mass_kg(self, primitive: Primitive, rng: np.random.Generator) -> float:
        """A mass drawn from the density prior for this shape and size."""
        density = self.density_median_kg_m3 * np.exp(self.density_log_sigma
                                                      * rng.standard_normal())
        return max(self.mass_min_kg, float(density) * primitive.volume_m3)

    def sample_friction(self, rng: np.random.Generator) -> float:
        """A friction coefficient drawn from the prior."""
        return float(rng.uniform(self.friction_mean - self.friction_half_range,
                                 self.friction_mean + self.friction_half_range))


PHYSICS_PRIORS = PhysicsPriors()
