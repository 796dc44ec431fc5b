"""The push action a = (d, e) and the hand's path for it (thesis §4.1.1, §5.2.3).

The hand starts `approach_m` (10 cm) before the first object on its way, moves fast
through free space, slows to the push speed `slow_down_m` before the first contact,
pushes along d until its front face is at e, then withdraws backward and upward.
"""

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon

from perception.scene import Scene
from prediction.push.hand import ARMAR6_HAND, HandGeometry


@dataclass(frozen=True)
class PushAction:
    """A horizontal push: unit direction d and endpoint e where the hand's front face stops."""

    direction: np.ndarray
    """Unit vector, shape (3,), z = 0."""
    end_m: np.ndarray
    """Shape (3,)."""

    def __post_init__(self) -> None:
        direction = np.array(self.direction, dtype=float).reshape(3)
        horizontal = float(np.hypot(direction[0], direction[1]))
        if not np.isfinite(direction).all() or horizontal < 1e-9:
            raise ValueError(f"push direction must be horizontal and non-zero, got {direction}")
        direction = np.array([direction[0] / horizontal, direction[1] / horizontal, 0.0])
        end = np.array(self.end_m, dtype=float).reshape(3)
        if not np.isfinite(end).all():
            raise ValueError(f"push end must be finite, got {end}")
        for name, array in (("direction", direction), ("end_m", end)):
            array.setflags(write=False)
            object.__setattr__(self, name, array)

    @property
    def yaw_rad(self) -> float:
        return float(np.arctan2(self.direction[1], self.direction[0]))

    @property
    def lateral(self) -> np.ndarray:
        """z × d: the hand's local y axis, shape (3,)."""
        return np.array([-self.direction[1], self.direction[0], 0.0])


@dataclass(frozen=True)
class PushMotion:
    """Speeds and distances of the hand's path."""

    push_speed_m_s: float = 0.1
    """Hand speed while it may touch objects (ARMAR-6 pushes at about 10 cm/s)."""
    approach_m: float = 0.10
    """Free distance before the first object on the way (thesis §5.2.3)."""
    approach_speed_m_s: float = 0.5
    """Speed through free space, up to `slow_down_m` before the first contact."""
    slow_down_m: float = 0.01
    withdraw_back_m: float = 0.02
    withdraw_up_m: float = 0.03
    withdraw_speed_m_s: float = 0.3
    """Then the hand leaves the scene and the objects settle (`simulate.PUSH_REST`)."""
    clearance_m: float = 0.005
    """Lateral and vertical margin when deciding which objects lie on the hand's way."""


PUSH_MOTION = PushMotion()


def _in_push_frame(polygon: Polygon, action: PushAction) -> np.ndarray:
    """Footprint vertices as (along d, along z × d) from the endpoint, shape (K, 2)."""
    xy = np.asarray(polygon.exterior.coords)[:, :2] - action.end_m[:2]
    return np.column_stack([xy @ action.direction[:2], xy @ action.lateral[:2]])


def contact_distance_m(
    scene: Scene, action: PushAction, hand: HandGeometry = ARMAR6_HAND,
    motion: PushMotion = PUSH_MOTION, reach_far: bool = False,
) -> float | None:
    """How far before e the hand's front face first meets an object, or None if it meets none.

    Objects are chained backward from e: an object is on the way when it lies in the
    hand's swept strip (laterally and vertically) and starts less than `approach_m` plus
    the hand's depth behind the farthest object found so far, so the start pose is clear.
    With `reach_far` the first object counts however far behind e it lies (long pushes,
    as the robot's push skill makes them).
    """
    half_width = hand.half_width_m + motion.clearance_m
    hand_low, hand_high = (action.end_m[2] + z for z in hand.z_range_m)
    strip = shapely.box(-1e3, -half_width, 1e3, half_width)
    spans = []
    for obj in scene.objects:
        half_height = obj.primitive.half_height_m(obj.pose.rotation)
        z = obj.pose.position_m[2]
        if z + half_height < hand_low - motion.clearance_m or z - half_height > hand_high:
            continue
        local = Polygon(_in_push_frame(obj.footprint(), action)).intersection(strip)
        if local.is_empty or local.area <= 0.0:
            continue
        u_min, _, u_max, _ = local.bounds
        if u_min < 0.0:
            spans.append((u_min, u_max))
    reach = None
    for u_min, u_max in sorted(spans, key=lambda span: -span[1]):
        front = 0.0 if reach is None else reach
        if (reach_far and reach is None) or u_max > front - motion.approach_m - hand.depth_m:
            reach = min(front, u_min)
    return None if reach is None else -reach


def hand_path(
    scene: Scene, action: PushAction, hand: HandGeometry = ARMAR6_HAND,
    motion: PushMotion = PUSH_MOTION, reach_far: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """Waypoints of the hand frame, shape (W, 3), and the time (s) to reach each, shape (W,)."""
    contact = contact_distance_m(scene, action, hand, motion, reach_far) or 0.0
    d, e = action.direction, action.end_m
    start = e - (contact + motion.approach_m) * d
    slow = e - (contact + min(motion.slow_down_m, motion.approach_m)) * d
    withdrawn = e - motion.withdraw_back_m * d + np.array([0.0, 0.0, motion.withdraw_up_m])
    waypoints = np.array([start, slow, e, withdrawn])
    speeds = [motion.approach_speed_m_s, motion.push_speed_m_s, motion.withdraw_speed_m_s]
    lengths = np.linalg.norm(np.diff(waypoints, axis=0), axis=1)
    times = np.concatenate([[0.0], np.cumsum(lengths / np.asarray(speeds))])
    return waypoints, times


def sample_path(waypoints: np.ndarray, times_s: np.ndarray, timestep_s: float) -> np.ndarray:
    """Hand positions at every simulation step, shape (S, 3), ending at the last waypoint."""
    n_steps = max(1, int(np.ceil(times_s[-1] / timestep_s - 1e-9)))
    t = np.minimum(np.arange(1, n_steps + 1) * timestep_s, times_s[-1])
    return np.column_stack([np.interp(t, times_s, waypoints[:, k]) for k in range(3)])
