"""Parameters of table-top segmentation: table plane, Euclidean clusters, LCCP split."""

from dataclasses import dataclass
from math import radians

from perception.errors import InputError


@dataclass(frozen=True)
class SegmentationParameters:
    """Settings of `segment_cloud`, validated on construction. Lengths in m, angles in rad."""

    plane_iterations: int = 200
    """RANSAC hypotheses for the table plane."""
    plane_sample_points: int = 4000
    """Points (drawn by the rng) that score the plane hypotheses; inliers are then taken
    from the whole cloud."""
    plane_threshold_m: float = 0.01
    """A point this close to a plane hypothesis is its inlier (RANSAC scoring)."""
    plane_max_tilt_rad: float = radians(15.0)
    """The table top is horizontal (docs/DESIGN.md §2): plane normals further than this from
    world z are not table candidates."""
    table_band_sigmas: float = 3.0
    """Points less than this many residual standard deviations (robust, of the plane's
    inliers) above the plane count as table; at least `min_table_band_m`."""
    min_table_band_m: float = 0.004
    max_object_height_m: float = 0.6
    """Points higher above the table are not table-top objects."""
    table_margin_m: float = 0.02
    """Points up to this far outside the convex hull of the table's inliers are kept."""
    voxel_size_m: float = 0.006
    """Edge of the voxels that points are pooled into (the LCCP voxel resolution)."""
    cluster_tolerance_m: float = 0.012
    """Voxels closer than this are adjacent: one Euclidean cluster, one adjacency edge."""
    min_cluster_points: int = 50
    """Euclidean clusters with fewer points are dropped (noise, flying pixels)."""
    normal_neighbours: int = 12
    """Voxels in the PCA normal of each voxel."""
    seed_resolution_m: float = 0.03
    """Spacing of the supervoxel seeds (VCCS's R_seed)."""
    normal_weight: float = 1.0
    """Weight of normal difference (1 − |n_a·n_b|) against distance / R_seed in growing
    supervoxels, so that patch borders follow creases."""
    supervoxel_iterations: int = 2
    """Growth passes; after each, a patch's seed moves to the voxel nearest its centroid."""
    concavity_tolerance_rad: float = radians(10.0)
    """LCCP β_thresh: concave connections whose normals differ by less are taken as convex
    (sensor noise on flat surfaces)."""
    sanity_max_rad: float = radians(60.0)
    """LCCP sanity criterion ϑ_max (Stein et al. 2014, eq. 7)."""
    sanity_offset_rad: float = radians(25.0)
    """LCCP sanity criterion β_off."""
    sanity_slope_per_rad: float = 0.25 * 180.0 / 3.141592653589793
    """LCCP sanity criterion slope a (0.25 per degree)."""
    min_segment_points: int = 60
    """Segments with fewer points are merged into their largest adjacent segment, or
    dropped when they have none."""

    def __post_init__(self) -> None:
        checks = {
            "plane_iterations": self.plane_iterations >= 1,
            "plane_sample_points": self.plane_sample_points >= 3,
            "plane_threshold_m": self.plane_threshold_m > 0.0,
            "plane_max_tilt_rad": 0.0 < self.plane_max_tilt_rad < radians(90.0),
            "table_band_sigmas": self.table_band_sigmas >= 0.0,
            "min_table_band_m": self.min_table_band_m >= 0.0,
            "max_object_height_m": self.max_object_height_m > 0.0,
            "table_margin_m": self.table_margin_m >= 0.0,
            "voxel_size_m": self.voxel_size_m > 0.0,
            "cluster_tolerance_m": self.cluster_tolerance_m > 0.0,
            "min_cluster_points": self.min_cluster_points >= 1,
            "normal_neighbours": self.normal_neighbours >= 3,
            "seed_resolution_m": self.seed_resolution_m > self.voxel_size_m,
            "normal_weight": self.normal_weight >= 0.0,
            "supervoxel_iterations": self.supervoxel_iterations >= 1,
            "concavity_tolerance_rad": 0.0 <= self.concavity_tolerance_rad < radians(90.0),
            "sanity_max_rad": 0.0 <= self.sanity_max_rad <= radians(90.0),
            "sanity_slope_per_rad": self.sanity_slope_per_rad > 0.0,
            "min_segment_points": self.min_segment_points >= 1,
        }
        bad = [name for name, ok in checks.items() if not ok]
        if bad:
            raise InputError(f"SegmentationParameters: invalid value for {', '.join(bad)}: "
                             f"{self}")


DEFAULT_SEGMENTATION_PARAMETERS = SegmentationParameters()
