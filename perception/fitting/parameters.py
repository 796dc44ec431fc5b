"""Parameters of probabilistic primitive fitting (thesis §3.2)."""

from dataclasses import dataclass
from math import radians

from perception.errors import InputError


@dataclass(frozen=True)
class FitParameters:
    """RANSAC and uncertainty-quantification settings, validated on construction."""

    iterations: int = 200
    """j_max: RANSAC iterations; each proposes one hypothesis of every primitive type."""
    inlier_threshold_m: float = 0.006
    """δ: a point closer than this to a hypothesis' surface is an inlier."""
    beta: float = 0.03
    """β of the Boltzmann weights exp(-ε/β); ε is the dimensionless error of `ransac`."""
    max_points: int = 320
    """Points scored per hypothesis; larger segments are subsampled (randomly, by the rng)."""
    min_points: int = 20
    """Segments with fewer finite points are rejected."""
    histogram_bins: int = 128
    """Bins of the box face-displacement histogram (§3.2)."""
    extent_percentiles: tuple[float, float] = (1.0, 99.0)
    """Percentiles of inlier projections giving box extents (§3.2)."""
    max_size_m: float = 1.0
    """Hypotheses with a radius, height or extent above this are discarded."""
    normal_neighbours: int = 16
    """Least neighbours for PCA normals when the caller gives none."""
    normal_radius_m: float = 0.01
    """PCA normals (and the edge test's surface variation) of the scored points use every
    point of the segment within this radius (if more than `normal_neighbours`): about
    five times the depth noise of a structured-light sensor at 1 m."""
    guided_sampling: bool = True
    """Guide the draw of minimal sample sets: same-face and second-face points by their
    normals for boxes, pairs of clearly different normals for cylinders, the largest of
    four random tetrahedra for spheres. False draws them uniformly as Algorithm 1.
    Either way the hypotheses are built exactly as §3.2 describes."""
    same_face_angle_rad: float = radians(20.0)
    """Guided sampling: normals within this angle count as the same face direction."""
    cylinder_pair_angle_rad: tuple[float, float] = (radians(25.0), radians(75.0))
    """Guided sampling: angle range between the two normals of a cylinder sample."""
    edge_variation_ratio: float = 3.0
    """Guided sampling skips points whose PCA surface variation exceeds this multiple of
    the segment's median (edges, where normals blend faces)..."""
    min_edge_variation: float = 0.005
    """...or, if larger, this (about 2 σ² / r² of 0.5 mm noise in 1 cm neighbourhoods):
    on noise-free surfaces the median is near 0 and would flag every curved or narrow
    patch as an edge."""
    min_sample_spread: float = 0.25
    """Guided sampling: same-face box sample points are at least this fraction of the
    segment's spread (twice its RMS distance to the centroid) apart."""
    refine_cylinder: bool = False
    """Refine each cylinder hypothesis once by least squares on its side inliers (axis from
    their normals, centre and radius from a circle fit of their positions, ends on the
    cap points; a local-optimisation step kept only if it loses no side inliers)...
    False (default) keeps the thesis' minimal-sample hypotheses."""
    refine_hypotheses: bool = False
    """...and each box and sphere hypothesis (box: each face plane on its own inliers,
    then the nearest rotation; sphere: an algebraic fit), as LO-RANSAC (Chum et al. 2003).
    Turn on both or neither: P(t) counts per-iteration wins, so refining one type only
    biases the type decision. Refined hypotheses agree closely, so the Gaussians shrink
    and stop looking normal (docs/benchmarks.md, "Perception evaluation"); False keeps
    the spread of minimal-sample hypotheses that §3.2 turns into uncertainty."""
    min_size_m: float = 0.001
    """Sampled radii, heights and extents are clipped to at least this."""
    one_face_boxes: bool = True
    """Where no two-face box hypothesis is valid (one face seen), box hypotheses from that
    face (`fitting.box_one_face`); False: the box type drops out there (ablation)."""

    def __post_init__(self) -> None:
        checks = {
            "iterations": self.iterations >= 1,
            "inlier_threshold_m": self.inlier_threshold_m > 0.0,
            "beta": self.beta > 0.0,
            "max_points": self.max_points >= 5,
            "min_points": self.min_points >= 5,
            "histogram_bins": self.histogram_bins >= 2,
            "extent_percentiles": 0.0
            <= self.extent_percentiles[0]
            < self.extent_percentiles[1]
            <= 100.0,
            "max_size_m": self.max_size_m > 0.0,
            "normal_neighbours": self.normal_neighbours >= 3,
            "normal_radius_m": self.normal_radius_m >= 0.0,
            "same_face_angle_rad": 0.0 < self.same_face_angle_rad < radians(45.0),
            "cylinder_pair_angle_rad": 0.0
            <= self.cylinder_pair_angle_rad[0]
            < self.cylinder_pair_angle_rad[1]
            <= radians(90.0),
            "min_size_m": self.min_size_m > 0.0,
            "edge_variation_ratio": self.edge_variation_ratio >= 1.0,
            "min_edge_variation": 0.0 <= self.min_edge_variation < 1.0,
            "min_sample_spread": 0.0 <= self.min_sample_spread < 1.0,
        }
        bad = [name for name, ok in checks.items() if not ok]
        if bad:
            raise InputError(f"FitParameters: invalid value for {', '.join(bad)}: {self}")


DEFAULT_FIT_PARAMETERS = FitParameters()
"""The defaults, shared so function signatures need not construct one."""
