"""Where the head looks: the first look's aim, turned by the neck toward the objects when
that aim would not see them all (a head follows the work; a fixed camera does not), and
several turned aims, one view each, where no single aim sees them all.

The eye stays where it is (the neck's own small offset when it turns is left out, as in
`robot.viewpoints`); only the direction turns, within the neck's range (`neck_turn_rad`).
"""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from perception.scene import SceneObject
from robot.depth_camera import FreeCamera
from robot.models.robot_data import RobotName


@dataclass(frozen=True)
class FollowingGaze:
    """The camera of each look: `home` while it sees every object, else `home` turned
    toward the objects' centre, at most `max_yaw_rad` and `max_pitch_rad` either way."""

    home: FreeCamera
    max_yaw_rad: float = 0.0
    max_pitch_rad: float = 0.0

    @classmethod
    def of_head(cls, robot: RobotName, home: FreeCamera) -> "FollowingGaze":
        """The head camera `home` of `robot`, turned as far as its neck turns."""
        from robot.viewpoints import neck_turn_rad

        return cls(home, *neck_turn_rad(robot))

    @property
    def turns(self) -> bool:
        return self.max_yaw_rad > 0.0 or self.max_pitch_rad > 0.0

    def camera_for(self, objects: Sequence[SceneObject], margin: float, share: float
                   ) -> FreeCamera:
        """The camera that looks at `objects`: `home` where it sees at least `share` of each
        one's footprint inside its central `margin` (`FreeCamera.footprint_share_seen`),
        else `turned_to` them."""
        if not self.turns or not objects or self._sees_all(self.home, objects, margin, share):
            return self.home
        return self.turned_to(objects)

    def cameras_for(self, objects: Sequence[SceneObject], margin: float, share: float,
                    max_views: int) -> tuple[FreeCamera, ...]:
        """The cameras of a look at `objects`: `camera_for` them where that one sees each;
        else `covering` them with up to `max_views` turned aims."""
        if not self.turns or not objects or self._sees_all(self.home, objects, margin, share):
            return (self.home,)
        return self.turned_cameras(objects, margin, share, max_views)

    def turned_cameras(self, objects: Sequence[SceneObject], margin: float, share: float,
                       max_views: int) -> tuple[FreeCamera, ...]:
        """`cameras_for` where `home` is known not to see every object: `turned_to` them
        where that sees each, else `covering` them."""
        camera = self.turned_to(objects)
        if max_views < 2 or self._sees_all(camera, objects, margin, share):
            return (camera,)
        return self.covering(objects, margin, share, max_views) or (camera,)

    def covering(self, objects: Sequence[SceneObject], margin: float, share: float,
                 max_views: int) -> tuple[FreeCamera, ...]:
        """Turned aims, at most `max_views`, each `turned_to` a group of `objects` neighbouring
        in bearing that it sees (`share` of each footprint inside `margin`), the group with
        the most objects first; an object no aim of the neck sees is left out."""
        eye = np.asarray(self.home.eye_m, dtype=float)
        bearing = [np.arctan2(o.pose.position_m[1] - eye[1], o.pose.position_m[0] - eye[0])
                   for o in objects]
        groups: list[list[SceneObject]] = []
        for obj in (objects[i] for i in np.argsort(bearing, kind="stable")):
            grown = [*groups[-1], obj] if groups else []
            if grown and self._sees_all(self.turned_to(grown), grown, margin, share):
                groups[-1] = grown
            elif self._sees_all(self.turned_to([obj]), [obj], margin, share):
                groups.append([obj])
        groups.sort(key=len, reverse=True)  # stable: ties keep their bearing order
        return tuple(self.turned_to(group) for group in groups[:max_views])

    @staticmethod
    def _sees_all(camera: FreeCamera, objects: Sequence[SceneObject], margin: float,
                  share: float) -> bool:
        return bool((camera.footprint_share_seen(objects, margin) >= share).all())

    def turned_to(self, objects: Sequence[SceneObject]) -> FreeCamera:
        """The neck's aim at the centre of the bounds of `objects`' footprints."""
        low_x, low_y, high_x, high_y = shapely.total_bounds([o.footprint() for o in objects])
        return self.aimed_at(((low_x + high_x) / 2, (low_y + high_y) / 2, self.home.target_m[2]))

    def aimed_at(self, target_m: Sequence[float]) -> FreeCamera:
        """`home` turned toward `target_m` (3,), its yaw and pitch clipped to the neck's."""
        eye = np.asarray(self.home.eye_m, dtype=float)
        direction = np.asarray(target_m, dtype=float) - eye
        (yaw0, pitch0), (turn, tilt) = (yaw_pitch_rad(np.subtract(self.home.target_m, eye)),
                                        turn_rad(self.home, direction))
        yaw = yaw0 + float(np.clip(turn, -self.max_yaw_rad, self.max_yaw_rad))
        pitch = pitch0 + float(np.clip(tilt, -self.max_pitch_rad, self.max_pitch_rad))
        unit = np.array([np.cos(pitch) * np.cos(yaw), np.cos(pitch) * np.sin(yaw), np.sin(pitch)])
        target = eye + unit * np.linalg.norm(direction)
        return FreeCamera(self.home.eye_m, tuple(float(v) for v in target), self.home.fovy_deg)


def shares_seen(cameras: Sequence[FreeCamera], objects: Sequence[SceneObject], margin: float
                ) -> np.ndarray:
    """The largest share of each object's footprint that one of `cameras` sees
    (`FreeCamera.footprint_share_seen`; shape (K,))."""
    return np.max([camera.footprint_share_seen(objects, margin) for camera in cameras], axis=0)


def yaw_pitch_rad(direction: np.ndarray) -> tuple[float, float]:
    """The yaw and pitch of a direction (3,), in the world frame."""
    return (float(np.arctan2(direction[1], direction[0])),
            float(np.arctan2(direction[2], np.hypot(direction[0], direction[1]))))


def turn_rad(camera: FreeCamera, direction: np.ndarray) -> tuple[float, float]:
    """The yaw (wrapped to [-pi, pi)) and pitch that turn `camera`'s gaze to `direction`
    (3,)."""
    yaw0, pitch0 = yaw_pitch_rad(np.subtract(camera.target_m, camera.eye_m))
    yaw, pitch = yaw_pitch_rad(np.asarray(direction, dtype=float))
    return (yaw - yaw0 + np.pi) % (2 * np.pi) - np.pi, pitch - pitch0
