"""Thresholds taken from the thesis (Paus, KIT 2022), in one place.

Every module that needs one of these numbers receives a parameter object; nothing
reads them from a global. Section numbers refer to the thesis.
"""

from dataclasses import dataclass
from math import radians


@dataclass(frozen=True)
class SupportParameters:
    """Support-relation extraction (§3.3, parameters of §3.4.1)."""

    contact_margin_m: float = 0.010
    """δc: objects are enlarged by this margin for contact detection (§3.4.1: 10 mm)."""
    vertical_plane_angle_max_rad: float = radians(10.0)
    """α_max: separating planes closer than this to vertical give unknown ACT (§3.3.1)."""
    support_area_ratio_min: float = 0.7
    """r_s,min: below this supported-area ratio an object may be held from above (§3.4.1)."""
    centre_of_mass_margin_m: float | None = 0.0
    """Deviation from Algorithm 2, None restores it. The thesis adds the top-down edge (B, A)
    whenever r_s < r_s,min and names the centre of gravity as the "more sophisticated model"
    (§3.3.1). With a number, such an edge is dropped when A's centre of mass (its primitive's
    centre: uniform density) lies inside the support polygon P_s by at least this margin: A
    then stands by itself and does not fall when B is removed. Why: r_s is the probability
    that a centre of mass spread uniformly over A's footprint lies in P_s; on the generated
    benchmark (ground truth by removal, uniform objects) 15 of SPA's 16 false top-down edges
    with true geometry are packages over a smaller support with their centre inside P_s
    (docs/benchmarks.md). 0 assumes uniform density exactly; a larger margin keeps more
    top-down edges (the safe error: a second hand that was not needed)."""
    holders_beyond_tipping_line: bool = True
    """Deviation from Algorithm 2, False restores it. The thesis gives every object B on A
    the top-down edge (B, A) when A may tip (r_s < r_s,min). With True, only the objects
    that can keep A from tipping get it: those whose load on A (the centroid of their
    footprints' overlap) lies beyond the tipping line, the line through the point of P_s
    nearest to A's centre of mass, normal to the way from there to the centre. A load on the
    side A tips to only adds to the tipping. When no object qualifies (the perceived
    geometry cannot be at rest), every object on A keeps the edge (the safe error). Same
    uniform-density model as `centre_of_mass_margin_m`; applies only where that check
    finds A's centre outside P_s (with None: wherever r_s < r_s,min)."""
    probability_threshold: float = 0.5
    """P(SUPP) at or above which `supp` holds in the symbolic state (docs/DESIGN.md §2)."""
    monte_carlo_samples: int = 100
    """m: sampled scene geometries for the probabilistic extraction (§3.3.2)."""
    bimanual_joint_probability_min: float = 0.1
    """Above this P(SUPP(B, A) ∧ SUPP(A, B)), manipulating A needs a second hand on B (§5.1.2;
    the thesis leaves the threshold open)."""


@dataclass(frozen=True)
class FallDetectionParameters:
    """Wrist force/torque filter and fall detector (§5.1.2, experiments of §5.1.3)."""

    force_threshold_n: float = 0.2
    """F_max: filtered force along gravity above which a fall is detected (§5.1.3)."""
    short_window_s: float = 0.3
    """Median window of the recent force, v = 11 samples at the thesis's rate (§5.1.3)."""
    long_window_s: float = 3.0
    """Median window of the reference force, w = 101 samples at the thesis's rate (§5.1.3)."""


@dataclass(frozen=True)
class LookAgainParameters:
    """When the support of a perceived pile is in doubt and the robot looks again from a
    second viewpoint (the thesis names single-viewpoint clouds as the limit of its support
    estimates, §3.4.2; the numbers are this project's, issue 21)."""

    uncertain_probability_min: float = 0.2
    """A top-down edge with P(SUPP) in [min, max] is in doubt."""
    uncertain_probability_max: float = 0.8
    hidden_extent_std_m: float = 0.015
    """An object whose fitted extents (box e, cylinder r and h) have a standard deviation at
    least this large is in doubt: its hidden sides were not seen."""
    completion_m: float = 0.02
    """An object whose fit the resting prior extended by this much (bottom and top moved,
    summed) has doubt 0.5, twice as much 1: its support was assumed, not seen."""
    min_doubt: float = 0.5
    """The robot looks again when an object's doubt (0-1, `perception.support.doubt`) is at
    least this large."""
    min_gain: float = 0.1
    """A second viewpoint is taken only when it sees this much more of the doubtful region
    (share of its sample points) than the first."""


SUPPORT = SupportParameters()
LOOK_AGAIN = LookAgainParameters()
FALL_DETECTION = FallDetectionParameters()
