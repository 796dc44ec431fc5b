"""Long pushes as a chain of short ones, each inside the push model's training range.

    positions, quats = rollout_poses(predictor, scene, directions, ends, contact_m)

The model was trained on pushes whose endpoint e lies inside the pushed object
(`prediction.push.datagen`): the hand's contact travel is at most the object's depth,
a few cm. The planner's pushes carry an object up to 40 cm. A push whose hand first
touches an object `contact_m` before e is split into ⌈contact_m / segment_m⌉ equal
segments along d; segment j ends at e − (contact_m − j·contact_m/n)·d and starts from
the poses the previous segment predicted. Table-top pushes are quasi-static, so pushing
on from where the hand stopped is the same push. One batched pass per segment index.
"""

import numpy as np

from perception.scene import Scene
from prediction.push.predictor import PushPredictor, shape_descriptor

__all__ = ["LONG_SEGMENT_M", "SEGMENT_M", "rollout_poses", "segment_counts", "segment_for"]

SEGMENT_M = 0.05
"""Contact travel per predicted segment for a model trained on the `boxes` profile: within
its training pushes' (0 to the object's depth, 5-20 cm). Median errors against simulation
on the default scene's candidates changed by < 0.5 cm between 3 and 8 cm
(docs/benchmarks.md)."""
LONG_SEGMENT_M = 0.35
"""Contact travel per segment for a model trained on the `mixed` profile, whose pushes
travel up to the target's depth plus 30 cm beyond its centre: a planner's push (up to
40 cm) is one pass, or two."""


def segment_for(predictor: PushPredictor) -> float:
    """The segment length that keeps each pass within `predictor`'s training pushes."""
    profile = getattr(predictor, "training_profile", "boxes")
    return LONG_SEGMENT_M if profile == "mixed" else SEGMENT_M


def segment_counts(contact_m: np.ndarray, segment_m: float = SEGMENT_M) -> np.ndarray:
    """Segments per push, shape (N,): at least one, each at most `segment_m` long."""
    return np.maximum(1, np.ceil(np.asarray(contact_m) / segment_m - 1e-9)).astype(int)


def rollout_poses(predictor: PushPredictor, scene: Scene, directions: np.ndarray,
                  ends: np.ndarray, contact_m: np.ndarray, segment_m: float = SEGMENT_M,
                  starts: tuple[np.ndarray, np.ndarray] | None = None,
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Object positions (N, K, 3) and quaternions (N, K, 4) after each push (d, e), the
    hand first touching an object `contact_m` (N,) before e (0 where it touches none).
    `starts`: each push's own start poses, positions (N, K, 3) and quaternions (N, K, 4)
    of `scene`'s objects (default: `scene`'s poses for every push)."""
    directions, ends = np.asarray(directions, float), np.asarray(ends, float)
    contact_m = np.asarray(contact_m, float)
    n = len(directions)
    if starts is None:
        positions = np.repeat(np.array([o.pose.position_m for o in scene.objects])[None], n, 0)
        quats = np.repeat(np.array([o.pose.quat_wxyz for o in scene.objects])[None], n, 0)
    else:
        positions, quats = (np.array(a, dtype=float) for a in starts)
    shapes = np.array([shape_descriptor(o) for o in scene.objects])
    counts = segment_counts(contact_m, segment_m)
    for step in range(1, int(counts.max(initial=0)) + 1):
        active = np.nonzero(counts >= step)[0]
        left = contact_m[active] * (1.0 - step / counts[active])  # travel after this one
        segment_ends = ends[active] - left[:, None] * directions[active]
        p, q = predictor.predict_poses_from(positions[active], quats[active], shapes,
                                            directions[active], segment_ends)
        positions[active], quats[active] = p, q
    return positions, quats
