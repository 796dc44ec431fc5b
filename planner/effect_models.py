"""Effect models for refinement: what a scene looks like after each of a batch of pushes.

    model = SimulatedEffects()              # MuJoCo physics (default)
    model = LearnedEffects()                # the learned push predictor, once it ships
    scenes = model.predict(scene, pushes)   # one predicted Scene per PushAction

`SimulatedEffects` runs every push in MuJoCo with the floating hand of
`prediction.push.PushSimulator`, from the scene settled once (perceived geometry is
rarely exactly at rest). It pushes faster than execution does (`PREDICTION_MOTION`):
quasi-static table-top pushes barely depend on the speed, and simulation time is the
cost of refinement. Its hand starts 10 cm before the first object behind e however far
that is (`ReachingPushSimulator`), as the robot's push skill does; the data generator's
path starts no more than 12 cm behind e and so misses objects pushed further.
`LearnedEffects` wraps `prediction.predictor.PushPredictor` (thesis chapter 4), imported
only when used, so the planner runs before that model exists.
"""

import dataclasses
import importlib
from collections.abc import Sequence
from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np
import shapely
from shapely.geometry import Polygon

from perception.errors import InputError
from perception.pose import quat_from_yaw
from perception.scene import Scene
from prediction.push import (
    PUSH_MOTION,
    PUSH_REST,
    HandGeometry,
    PushAction,
    PushMotion,
    PushSimulator,
)
from prediction.push.simulate import SIM_TABLE_TOP_Z_M
from prediction.push.trajectory import sample_path
from robot.settle import settle

__all__ = ["EFFECT_MODELS", "PADDLE_HAND", "PREDICTION_MOTION", "EffectModel", "LearnedEffects",
           "ReachingPushSimulator", "SimulatedEffects", "effect_model"]

PREDICTION_MOTION = dataclasses.replace(PUSH_MOTION, push_speed_m_s=0.25)
"""The hand's path for predictions: as executed, but pushing at 0.25 m/s instead of 0.1."""

PADDLE_HAND = HandGeometry(palm_size_m=(0.02, 0.044, 0.08), finger_size_m=(0.015, 0.02, 0.02),
                           finger_gap_m=0.004)
"""ARMAR-6's hand as its push skill holds it (fingers down and closed: a 4.4 cm wide
paddle), for predictions and for the floating hand that stands in for the robot. Against
the robot's own pushes on the default scene its predictions of the pushed object were
off by a median 4.5 cm, the 9 cm open hand's (`ARMAR6_HAND`) by 6.5 cm."""


def _reach_contact_m(scene: Scene, action: PushAction, simulator: PushSimulator) -> float:
    """How far before e the hand's front face meets the first object on its way back from
    e, however far that is, then chained as `prediction.push.trajectory` chains: objects
    less than `approach_m` plus the hand's depth behind the farthest found also count."""
    hand, motion = simulator.hand, simulator.motion
    d, lateral = action.direction[:2], action.lateral[:2]
    half_width = hand.half_width_m + motion.clearance_m
    low, high = (action.end_m[2] + z for z in hand.z_range_m)
    strip = shapely.box(-1e3, -half_width, 1e3, half_width)
    spans = []
    for obj in scene.objects:
        half_height = obj.primitive.half_height_m(obj.pose.rotation)
        z = obj.pose.position_m[2]
        if z + half_height < low - motion.clearance_m or z - half_height > high:
            continue
        xy = np.asarray(obj.footprint().exterior.coords)[:, :2] - action.end_m[:2]
        local = Polygon(np.column_stack([xy @ d, xy @ lateral])).intersection(strip)
        if not local.is_empty and local.area > 0.0 and local.bounds[0] < 0.0:
            spans.append((local.bounds[0], local.bounds[2]))
    reach = None
    for u_min, u_max in sorted(spans, key=lambda span: -span[1]):
        if reach is None or u_max > reach - motion.approach_m - hand.depth_m:
            reach = min(0.0 if reach is None else reach, u_min)
    return 0.0 if reach is None else -reach


class ReachingPushSimulator(PushSimulator):
    """`PushSimulator` whose hand starts `approach_m` before the first object behind e,
    however far e lies beyond it (long pushes, as the robot's push skill makes them)."""

    def __init__(self, scene: Scene, *args, **kwargs) -> None:
        super().__init__(scene, *args, **kwargs)
        self._shift_m = SIM_TABLE_TOP_Z_M - scene.table.top_z_m

    def hand_controls(self, action: PushAction) -> np.ndarray:
        """Mocap position and quaternion of the hand at every step, shape (S, 7)."""
        shifted = PushAction(action.direction, action.end_m + [0.0, 0.0, self._shift_m])
        contact = _reach_contact_m(self.world.current_scene(self.data), shifted, self)
        motion, d, e = self.motion, shifted.direction, shifted.end_m
        start = e - (contact + motion.approach_m) * d
        slow = e - (contact + min(motion.slow_down_m, motion.approach_m)) * d
        withdrawn = e - motion.withdraw_back_m * d + np.array([0.0, 0.0, motion.withdraw_up_m])
        waypoints = np.array([start, slow, e, withdrawn])
        speeds = [motion.approach_speed_m_s, motion.push_speed_m_s, motion.withdraw_speed_m_s]
        lengths = np.linalg.norm(np.diff(waypoints, axis=0), axis=1)
        times = np.concatenate([[0.0], np.cumsum(lengths / np.asarray(speeds))])
        positions = sample_path(waypoints, times, self.model.opt.timestep)
        quat = np.broadcast_to(quat_from_yaw(action.yaw_rad), (len(positions), 4))
        return np.hstack([positions, quat])


@runtime_checkable
class EffectModel(Protocol):
    """Predicts the scene after each push, every push starting from `scene`."""

    name: str

    def predict(self, scene: Scene, pushes: Sequence[PushAction]) -> list[Scene]: ...


class SimulatedEffects:
    """Physics as the effect model: each push simulated in MuJoCo from the settled scene."""

    name = "simulated"

    def __init__(self, motion: PushMotion = PREDICTION_MOTION,
                 hand: HandGeometry = PADDLE_HAND) -> None:
        self.motion, self.hand = motion, hand

    def predict(self, scene: Scene, pushes: Sequence[PushAction]) -> list[Scene]:
        if not pushes:
            return []
        simulator = ReachingPushSimulator(scene, hand=self.hand, motion=self.motion)
        settle(simulator.world, simulator.data, PUSH_REST)
        start = simulator.object_qpos()
        predicted = []
        for push in pushes:
            simulator.reset(start)
            simulator.push(push)
            predicted.append(simulator.scene)
        return predicted


class LearnedEffects:
    """The learned push predictor (`prediction.predictor.PushPredictor`), batched."""

    name = "learned"

    def __init__(self, predictor=None, model_path: Path | None = None) -> None:
        if predictor is None:
            predictor = _load_predictor(model_path)
        self.predictor = predictor

    def predict(self, scene: Scene, pushes: Sequence[PushAction]) -> list[Scene]:
        if not pushes:
            return []
        # PushPredictor takes the thesis's a = (d, e) as pairs
        predicted = list(self.predictor.predict(scene, [(p.direction, p.end_m) for p in pushes]))
        if len(predicted) != len(pushes):
            raise InputError(f"the learned push model returned {len(predicted)} scenes for "
                             f"{len(pushes)} pushes")
        return predicted


def _load_predictor(model_path: Path | None):
    try:
        module = importlib.import_module("prediction.predictor")
    except ModuleNotFoundError:
        raise InputError(
            "--effects learned: the learned push model (prediction/predictor.py) is not "
            "installed in this checkout yet; use --effects simulated"
        ) from None
    predictor_class = getattr(module, "PushPredictor", None)
    if predictor_class is None:
        raise InputError("--effects learned: prediction.predictor has no PushPredictor")
    try:
        if hasattr(predictor_class, "load"):  # PushPredictor.load(path=shipped weights)
            return (predictor_class.load(model_path) if model_path is not None
                    else predictor_class.load())
        return predictor_class(model_path) if model_path is not None else predictor_class()
    except (OSError, ValueError, RuntimeError, TypeError) as error:
        raise InputError(f"--effects learned: cannot load the push model ({error})") from None


EFFECT_MODELS = ("simulated", "learned")


def effect_model(name: str, model_path: Path | None = None) -> EffectModel:
    """The effect model called `name` (one of `EFFECT_MODELS`)."""
    if name == "simulated":
        return SimulatedEffects()
    if name == "learned":
        return LearnedEffects(model_path=model_path)
    raise InputError(f"--effects: found {name!r}, expected one of: {', '.join(EFFECT_MODELS)}")
