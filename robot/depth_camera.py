"""A simulated depth camera: MuJoCo depth and segmentation images of a world, and their
back-projection to a labelled world-frame point cloud (N, 3).

A view is a named camera of the model (`NamedCamera("overview")`, a robot's head camera)
or a free pose (`FreeCamera(eye_m, target_m)`), which needs no camera in the model: the
renderer's OpenGL camera is set to it directly.
"""

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import mujoco
import numpy as np
import shapely

from perception.depth_noise import CameraIntrinsics, DepthNoiseModel, apply_depth_noise
from perception.errors import InputError
from perception.rotations import rotation_from_quat
from perception.scene import TABLE, SceneObject
from robot.renderers import shared_renderer
from robot.world import World, look_at_quat

BACKGROUND = -1
"""Label of pixels that show no object and no table (floor, sky, robot)."""


TOP_FACE_GRID = 9
"""Lattice points per side sampling an object's footprint
(`FreeCamera.footprint_share_seen`)."""
_TOP_FACE_LATTICE = np.stack(np.meshgrid(*[(np.arange(TOP_FACE_GRID) + 0.5) / TOP_FACE_GRID] * 2,
                                         indexing="ij"), axis=-1).reshape(-1, 2)
"""The lattice in a footprint's bounds, as fractions of its extent (G, 2)."""


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.asarray(array)
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class NamedCamera:
    """A camera of the model, by name; its fovy comes from the model."""

    name: str


@dataclass(frozen=True)
class FreeCamera:
    """A camera at `eye_m` (3,) looking at `target_m` (3,), image y axis toward world up."""

    eye_m: tuple[float, float, float]
    target_m: tuple[float, float, float]
    fovy_deg: float = 45.0

    def __post_init__(self) -> None:
        forward = np.subtract(self.target_m, self.eye_m)
        norm = np.linalg.norm(forward)
        if norm < 1e-9 or np.linalg.norm(np.cross(forward / norm, [0.0, 0.0, 1.0])) < 1e-6:
            raise InputError(f"FreeCamera: eye and target must differ and not be vertically "
                             f"aligned; got {self}")

    @cached_property
    def rotation(self) -> np.ndarray:
        """Camera-to-world rotation (3, 3), read-only: columns are the camera's x (right),
        y (up), z (backward) axes. Computed once: refinement asks for it per candidate."""
        return _frozen(rotation_from_quat(look_at_quat(np.asarray(self.eye_m, float),
                                                       np.asarray(self.target_m, float))))


    def sees(self, points_m: np.ndarray, aspect: float = 4 / 3,
             margin: float = 0.9) -> np.ndarray:
        """Which world points (N, 3) project inside the central `margin` of an image of
        width/height `aspect` (bool, shape (N,)); occlusion is not considered."""
        local = (np.asarray(points_m, dtype=float).reshape(-1, 3) - self.eye_m) @ self.rotation
        depth = -local[:, 2]
        half_y = np.tan(np.radians(self.fovy_deg) / 2) * margin
        with np.errstate(divide="ignore", invalid="ignore"):
            inside = (np.abs(local[:, 0] / depth) <= half_y * aspect) & \
                (np.abs(local[:, 1] / depth) <= half_y)
        return (depth > 0) & inside

    def sees_whole(self, obj: SceneObject, margin: float) -> bool:
        """Whether the corners of `obj`'s footprint, at its bottom and at its top, project
        inside the central `margin` of the image (occlusion aside)."""
        return bool(self.sees_each_whole([obj], margin)[0])

    def sees_each_whole(self, objects: Sequence[SceneObject], margin: float) -> np.ndarray:
        """`sees_whole` of each of `objects` (bool, shape (K,)), projected in one batch."""
        if not objects:
            return np.zeros(0, dtype=bool)
        # each footprint's ring (its first corner repeated at the end, which changes nothing)
        xy, owner = shapely.get_coordinates([obj.footprint() for obj in objects],
                                            return_index=True)
        bottom = np.array([obj.bottom_z_m for obj in objects])[owner]
        top = np.array([obj.top_z_m for obj in objects])[owner]
        points = np.vstack([np.column_stack([xy, bottom]), np.column_stack([xy, top])])
        hidden = ~self.sees(points, margin=margin)
        return np.bincount(np.r_[owner, owner], weights=hidden, minlength=len(objects)) == 0

    def footprint_share_seen(self, objects: Sequence[SceneObject], margin: float
                             ) -> np.ndarray:
        """The share of each object's footprint that projects inside the central `margin`
        of the image at its bottom height and at its top height, the smaller of the two
        (float in [0, 1], shape (K,)); a `TOP_FACE_GRID` x `TOP_FACE_GRID` lattice over
        each footprint's bounds samples it."""
        if not objects:
            return np.zeros(0)
        footprints = np.array([obj.footprint() for obj in objects], dtype=object)
        low, high = np.split(shapely.bounds(footprints), 2, axis=1)  # (K, 2) each
        xy = low[:, None, :] + _TOP_FACE_LATTICE * (high - low)[:, None, :]  # (K, G, 2)
        on_face = shapely.contains_xy(footprints[:, None], xy[..., 0], xy[..., 1])
        shares = []
        for heights in ([obj.bottom_z_m for obj in objects], [obj.top_z_m for obj in objects]):
            z = np.repeat(heights, len(_TOP_FACE_LATTICE))
            seen = self.sees(np.column_stack([xy.reshape(-1, 2), z]),
                             margin=margin).reshape(on_face.shape)
            shares.append((seen & on_face).sum(axis=1) / np.maximum(on_face.sum(axis=1), 1))
        return np.minimum(*shares)


View = NamedCamera | FreeCamera

HEAD_CAMERA_EYE_M = (0.1, 0.0, 1.55)
"""A humanoid head's viewpoint above the robot base (ARMAR-III's head is about 1.5 m up)."""


def head_camera_over(table, fovy_deg: float = 45.0) -> FreeCamera:
    """A free camera at the head pose looking at the centre of `table`'s top."""
    (cx, cy), top_z = table.center_xy_m, table.top_z_m
    return FreeCamera(HEAD_CAMERA_EYE_M, (float(cx), float(cy), float(top_z)), fovy_deg)


def head_camera(world: World, fovy_deg: float = 45.0) -> FreeCamera:
    """A free camera at the head pose looking at the centre of the table top."""
    return head_camera_over(world.scene.table, fovy_deg)


@dataclass(frozen=True)
class DepthImage:
    """A depth image with per-pixel labels and the camera that took it."""

    depth_m: np.ndarray
    """(H, W) planar depth along the optical axis; NaN where nothing is seen or the sensor
    returned nothing."""
    labels: np.ndarray
    """(H, W) int index into `label_names`; `BACKGROUND` (−1) for anything else."""
    label_names: tuple[str, ...]
    """`table`, then the world's objects in scene order."""
    intrinsics: CameraIntrinsics
    position_m: np.ndarray
    """Camera position in the world (3,)."""
    rotation: np.ndarray
    """Camera-to-world rotation (3, 3); the camera looks along its −z axis."""
    colour: np.ndarray | None = None
    """(H, W, 3) RGB in [0, 1] from the same camera (an RGB-D sensor's registered colour),
    lateral noise applied as to the depth; None where only depth was rendered."""

    def __post_init__(self) -> None:
        for name in ("depth_m", "labels", "position_m", "rotation"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        if self.colour is not None:
            object.__setattr__(self, "colour", _frozen(self.colour))

    def point_cloud(self, keep_table: bool = True) -> "PointCloud":
        """World-frame points of every labelled pixel with a depth (background dropped)."""
        points = self.depth_m[..., None] * self.intrinsics.rays()
        keep = np.isfinite(self.depth_m) & (self.labels != BACKGROUND)
        if not keep_table:
            keep &= self.labels != self.label_names.index(TABLE)
        world = points[keep] @ self.rotation.T + self.position_m
        return PointCloud(world, self.labels[keep], self.label_names, self.position_m)


@dataclass(frozen=True)
class PointCloud:
    """Labelled world-frame points from one viewpoint."""

    points_m: np.ndarray
    """(N, 3) world frame."""
    labels: np.ndarray
    """(N,) index into `label_names`."""
    label_names: tuple[str, ...]
    viewpoint_m: np.ndarray
    """Camera position (3,), for orienting normals."""

    def __post_init__(self) -> None:
        for name in ("points_m", "labels", "viewpoint_m"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))

    def of(self, name: str) -> np.ndarray:
        """The points (K, 3) labelled `name` (oracle segmentation)."""
        if name not in self.label_names:
            raise InputError(f"no label {name!r}; labels: {list(self.label_names)}")
        return self.points_m[self.labels == self.label_names.index(name)]

    def counts(self) -> dict[str, int]:
        """Number of points of each label."""
        return {name: int(np.sum(self.labels == i)) for i, name in enumerate(self.label_names)}


GEOM_TYPE = int(mujoco.mjtObj.mjOBJ_GEOM)
"""A segmentation pixel's object type for a geom, as a plain int: compared with the enum
itself, numpy calls its `__eq__` once per pixel (0.7 s for a 640 x 480 image)."""


def _geom_labels(world: World) -> tuple[np.ndarray, tuple[str, ...]]:
    """Label (index into names) of each geom id, shape (ngeom,), and the label names."""
    model = world.model
    names = (TABLE, *world.scene.names)
    body_label = {model.body(name).id: i for i, name in enumerate(names)}
    labels = np.array([body_label.get(int(b), BACKGROUND) for b in model.geom_bodyid], dtype=int)
    return labels, names


def _set_gl_camera(scene: mujoco.MjvScene, camera: FreeCamera) -> None:
    rotation = camera.rotation
    for gl in scene.camera:
        gl.pos[:] = camera.eye_m
        gl.forward[:] = -rotation[:, 2]
        gl.up[:] = rotation[:, 1]
        half_height = gl.frustum_near * np.tan(np.deg2rad(camera.fovy_deg) / 2)
        gl.frustum_center = 0.0
        gl.frustum_top = half_height
        gl.frustum_bottom = -half_height
        gl.frustum_width = 0.0
        gl.orthographic = 0


def render_depth(
    world: World,
    data: mujoco.MjData,
    view: View,
    width_px: int = 640,
    height_px: int = 480,
    noise: DepthNoiseModel | None = None,
    rng: np.random.Generator | None = None,
) -> DepthImage:
    """Depth and oracle segmentation of the world from `view`, optionally with sensor noise
    (`noise` needs `rng`). Free cameras use their own fovy; named cameras the model's."""
    model = world.model
    if isinstance(view, NamedCamera):
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, view.name) < 0:
            available = [model.camera(i).name for i in range(model.ncam)]
            raise InputError(f"no camera {view.name!r} in the model; available: {available}")
        cam = model.camera(view.name).id
        intrinsics = CameraIntrinsics(width_px, height_px, float(model.cam_fovy[cam]))
        position, rotation = data.cam_xpos[cam].copy(), data.cam_xmat[cam].reshape(3, 3).copy()
    else:
        intrinsics = CameraIntrinsics(width_px, height_px, view.fovy_deg)
        position, rotation = np.asarray(view.eye_m, float), view.rotation
    if noise is not None and rng is None:
        raise InputError("render_depth: a noise model needs an explicit rng")
    geom_labels, names = _geom_labels(world)
    renderer = shared_renderer(model, height_px, width_px)
    renderer.update_scene(data, camera=view.name if isinstance(view, NamedCamera) else -1)
    if isinstance(view, FreeCamera):
        _set_gl_camera(renderer.scene, view)
    colour = renderer.render().astype(float) / 255.0
    renderer.enable_depth_rendering()
    depth = renderer.render().astype(float)
    renderer.disable_depth_rendering()
    renderer.enable_segmentation_rendering()
    segmentation = renderer.render()
    is_geom = (segmentation[..., 1] == GEOM_TYPE) & (segmentation[..., 0] >= 0)
    labels = np.full(depth.shape, BACKGROUND, dtype=int)
    labels[is_geom] = geom_labels[segmentation[..., 0][is_geom]]
    depth[~is_geom] = np.nan
    if noise is not None:
        noisy = apply_depth_noise(depth, intrinsics, rng, noise)
        depth, labels = noisy.depth_m, labels.ravel()[noisy.source_index]
        colour = colour.reshape(-1, 3)[noisy.source_index]
    return DepthImage(depth, labels, names, intrinsics, position, rotation, colour)


def visible_shares(world: World, data: mujoco.MjData, view: FreeCamera, width_px: int = 320,
                   height_px: int = 240) -> dict[str, float]:
    """How much of each object the camera sees: its pixels in the scene over its pixels with
    every other object moved out of view (1: unoccluded; 0 for an object out of view)."""
    labels, names = _geom_labels(world)
    objects = names[1:]
    work = mujoco.MjData(world.model)
    work.qpos[:] = data.qpos

    def counts(renderer: mujoco.Renderer) -> np.ndarray:
        mujoco.mj_forward(world.model, work)
        renderer.update_scene(work, camera=-1)
        _set_gl_camera(renderer.scene, view)
        segmentation = renderer.render()
        geoms = segmentation[..., 0][(segmentation[..., 1] == GEOM_TYPE)
                                     & (segmentation[..., 0] >= 0)]
        return np.bincount(labels[geoms] + 1, minlength=len(names) + 1)[2:]

    addresses = world.qpos_addresses[:, None] + np.arange(3)
    renderer = shared_renderer(world.model, height_px, width_px)
    renderer.enable_segmentation_rendering()
    together = counts(renderer)
    alone = np.zeros(len(objects))
    for k in range(len(objects)):
        work.qpos[:] = data.qpos
        away = [i for i in range(len(objects)) if i != k]
        work.qpos[addresses[away]] = data.qpos[addresses[away]] + [0.0, 0.0, 100.0]
        alone[k] = counts(renderer)[k]
    return {name: float(together[k] / alone[k]) if alone[k] else 0.0
            for k, name in enumerate(objects)}
