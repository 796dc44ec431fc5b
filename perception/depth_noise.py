"""Pinhole intrinsics and a structured-light (Kinect / ASUS Xtion) depth noise model.

The thesis perceived scenes with an ASUS Xtion on ARMAR-III's head. `KINECT` follows

- Nguyen, Izadi, Lovell, "Modeling Kinect Sensor Noise for Improved 3D Reconstruction
  and Tracking", 3DIMPVT 2012: axial σ_z(z, θ) = 0.0012 + 0.0019 (z − 0.4)² m, plus
  0.0001 / √z · θ² / (π/2 − θ)² m above 60°; lateral σ_L(θ) = 0.8 + 0.035 θ / (π/2 − θ) px,
  where θ is the angle between the surface normal and the camera ray;
- Khoshelham, Oude Elberink, "Accuracy and Resolution of Kinect Depth Data for Indoor
  Mapping Applications", Sensors 2012: depth comes from disparity d = b f / z measured in
  1/8 pixel steps, so depth is quantized with steps ≈ z² / (8 b f);
- dropped pixels (no depth) at grazing angles, at depth discontinuities (the projector's
  pattern is occluded or smeared there) and outside the working range.

Images are (H, W) float arrays of planar depth (m, along the optical axis); missing
depth is NaN.
"""

from dataclasses import dataclass
from math import radians, tan

import numpy as np

from perception.errors import InputError

NOISE_MODES = ("none", "kinect")


@dataclass(frozen=True)
class CameraIntrinsics:
    """A pinhole camera with square pixels and its principal point at the image centre."""

    width_px: int = 640
    height_px: int = 480
    fovy_deg: float = 45.0
    """Vertical field of view."""

    def __post_init__(self) -> None:
        if self.width_px < 1 or self.height_px < 1 or not 0.0 < self.fovy_deg < 180.0:
            raise InputError(f"CameraIntrinsics: need positive image size and 0 < fovy_deg < "
                             f"180; got {self}")

    @property
    def focal_px(self) -> float:
        return self.height_px / 2 / tan(radians(self.fovy_deg) / 2)

    def rays(self) -> np.ndarray:
        """Camera-frame direction of each pixel centre scaled to unit depth, shape (H, W, 3).

        Camera frame as MuJoCo's: x right, y up, looking along −z; so the depth-z point of
        pixel (row, column) is z · rays[row, column]."""
        columns = (np.arange(self.width_px) + 0.5 - self.width_px / 2) / self.focal_px
        rows = (np.arange(self.height_px) + 0.5 - self.height_px / 2) / self.focal_px
        x, y = np.meshgrid(columns, -rows)
        return np.stack([x, y, -np.ones_like(x)], axis=-1)


def camera_points(depth_m: np.ndarray, intrinsics: CameraIntrinsics) -> np.ndarray:
    """Camera-frame points (H, W, 3) of a depth image (H, W); NaN where depth is missing."""
    return depth_m[..., None] * intrinsics.rays()


def incidence_angles(depth_m: np.ndarray, intrinsics: CameraIntrinsics) -> np.ndarray:
    """Angle θ (H, W) in [0, π/2] between each pixel's surface normal (from central
    differences of the back-projected image) and its camera ray; NaN where undefined."""
    points = camera_points(depth_m, intrinsics)
    du = np.full_like(points, np.nan)
    dv = np.full_like(points, np.nan)
    du[:, 1:-1] = points[:, 2:] - points[:, :-2]
    dv[1:-1] = points[2:] - points[:-2]
    normals = np.cross(du, dv)
    rays = intrinsics.rays()
    with np.errstate(invalid="ignore", divide="ignore"):
        cosine = np.abs(np.einsum("hwi,hwi->hw", normals, rays)) / (
            np.linalg.norm(normals, axis=-1) * np.linalg.norm(rays, axis=-1)
        )
    return np.arccos(np.clip(cosine, 0.0, 1.0))


@dataclass(frozen=True)
class DepthNoiseModel:
    """Parameters of the structured-light noise model (module docstring)."""

    axial_base_m: float = 0.0012
    axial_quadratic_m: float = 0.0019
    """Coefficient of (z − axial_offset_m)², in m per m²."""
    axial_offset_m: float = 0.4
    axial_angle_m: float = 0.0001
    """Coefficient of θ² / (π/2 − θ)² / √z, applied above `axial_angle_from_rad`."""
    axial_angle_from_rad: float = radians(60.0)
    lateral_base_px: float = 0.8
    lateral_angle_px: float = 0.035
    """Coefficient of θ / (π/2 − θ)."""
    baseline_m: float = 0.075
    """Projector–camera baseline b."""
    disparity_step_px: float = 1.0 / 8.0
    """Disparity resolution; 0 disables quantization."""
    min_depth_m: float = 0.4
    max_depth_m: float = 4.5
    grazing_angle_rad: float = radians(78.0)
    """Pixels whose surface is seen more obliquely than this return no depth."""
    edge_jump_m: float = 0.02
    """A pixel whose 4-neighbours differ from it by more than this lies on a depth edge..."""
    edge_dropout: float = 0.5
    """...and returns no depth with this probability."""
    random_dropout: float = 0.002
    """Probability of any pixel returning no depth."""

    def __post_init__(self) -> None:
        probabilities = (self.edge_dropout, self.random_dropout)
        if not all(0.0 <= p <= 1.0 for p in probabilities) or self.baseline_m <= 0.0 \
                or not 0.0 <= self.min_depth_m < self.max_depth_m:
            raise InputError(f"DepthNoiseModel: invalid parameters {self}")

    def axial_std_m(self, depth_m: np.ndarray, angle_rad: np.ndarray | float = 0.0) -> np.ndarray:
        """σ_z(z, θ) of Nguyen et al. (2012), same shape as `depth_m`."""
        z = np.asarray(depth_m, dtype=float)
        theta = np.minimum(np.asarray(angle_rad, dtype=float), np.pi / 2 - 1e-3)
        sigma = self.axial_base_m + self.axial_quadratic_m * (z - self.axial_offset_m) ** 2
        with np.errstate(invalid="ignore", divide="ignore"):
            angle_term = self.axial_angle_m / np.sqrt(z) * theta**2 / (np.pi / 2 - theta) ** 2
        return sigma + np.where(theta > self.axial_angle_from_rad, angle_term, 0.0)

    def lateral_std_px(self, angle_rad: np.ndarray | float) -> np.ndarray:
        """σ_L(θ) of Nguyen et al. (2012), in pixels."""
        theta = np.minimum(np.asarray(angle_rad, dtype=float), np.pi / 2 - 1e-3)
        return self.lateral_base_px + self.lateral_angle_px * theta / (np.pi / 2 - theta)

    def quantize(self, depth_m: np.ndarray, focal_px: float) -> np.ndarray:
        """Depth rounded to the nearest disparity step (Khoshelham & Oude Elberink 2012)."""
        if self.disparity_step_px <= 0.0:
            return depth_m
        scale = self.baseline_m * focal_px
        with np.errstate(invalid="ignore", divide="ignore"):
            steps = np.round(scale / depth_m / self.disparity_step_px)
            return scale / (np.maximum(steps, 1.0) * self.disparity_step_px)


KINECT = DepthNoiseModel()


@dataclass(frozen=True)
class NoisyDepth:
    """A depth image with sensor noise, and where each pixel's value came from."""

    depth_m: np.ndarray
    """(H, W) planar depth; NaN where the sensor returns nothing."""
    source_index: np.ndarray
    """(H, W) flat index of the clean pixel each value was sampled from (lateral noise);
    carries per-pixel labels along: `labels.ravel()[source_index]`."""


def noise_model(mode: str) -> DepthNoiseModel | None:
    """The noise model of a scenario's `perception.noise` value (None for `none`)."""
    if mode not in NOISE_MODES:
        raise InputError(f"unknown depth noise {mode!r}; expected one of {list(NOISE_MODES)}")
    return KINECT if mode == "kinect" else None


def apply_depth_noise(
    depth_m: np.ndarray,
    intrinsics: CameraIntrinsics,
    rng: np.random.Generator,
    model: DepthNoiseModel | None = KINECT,
) -> NoisyDepth:
    """Simulated sensor reading of a clean depth image (H, W); `model=None` returns it as is.

    Order: lateral jitter (each pixel samples a neighbour displaced by N(0, σ_L²) px per
    axis), axial noise N(0, σ_z²), disparity quantization, then dropped pixels.
    """
    depth_m = np.asarray(depth_m, dtype=float)
    height, width = depth_m.shape
    if (height, width) != (intrinsics.height_px, intrinsics.width_px):
        raise InputError(f"depth image is {width}x{height}, intrinsics say "
                         f"{intrinsics.width_px}x{intrinsics.height_px}")
    index = np.arange(height * width).reshape(height, width)
    if model is None:
        return NoisyDepth(depth_m.copy(), index)
    angle = incidence_angles(depth_m, intrinsics)
    lateral = model.lateral_std_px(np.nan_to_num(angle, nan=0.0))
    rows = np.clip(np.rint(np.arange(height)[:, None] + rng.normal(size=(height, width))
                           * lateral), 0, height - 1).astype(int)
    columns = np.clip(np.rint(np.arange(width)[None, :] + rng.normal(size=(height, width))
                              * lateral), 0, width - 1).astype(int)
    source = rows * width + columns
    clean = depth_m.ravel()[source]
    theta = angle.ravel()[source]
    noisy = clean + rng.normal(size=clean.shape) * model.axial_std_m(clean, np.nan_to_num(theta))
    noisy = model.quantize(noisy, intrinsics.focal_px)
    padded = np.pad(depth_m, 1, mode="edge")
    jump = np.nanmax(np.abs(np.stack([
        padded[:-2, 1:-1], padded[2:, 1:-1], padded[1:-1, :-2], padded[1:-1, 2:]
    ]) - depth_m), axis=0).ravel()[source]
    dropped = (
        ~np.isfinite(noisy) | (noisy < model.min_depth_m) | (noisy > model.max_depth_m)
        | (np.nan_to_num(theta, nan=np.pi / 2) > model.grazing_angle_rad)
        | ((jump > model.edge_jump_m) & (rng.random(clean.shape) < model.edge_dropout))
        | (rng.random(clean.shape) < model.random_dropout)
    )
    noisy[dropped] = np.nan
    return NoisyDepth(noisy, source)
