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
`LearnedEffects` wraps `prediction.push.predictor.PushPredictor` (thesis chapter 4), imported
only when used, so the planner runs before that model exists.
"""

import contextlib
import dataclasses
import functools
import importlib
import threading
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np

from perception.errors import InputError
from perception.pose import Pose
from perception.scene import Scene
from prediction.push import (
    PADDLE_HAND,
    PUSH_MOTION,
    PUSH_REST,
    HandGeometry,
    PushAction,
    PushMotion,
    PushSimulator,
)
from robot.settle import settle

__all__ = ["EFFECT_MODELS", "PADDLE_HAND", "PREDICTION_MOTION", "EffectModel", "LearnedEffects",
           "ReachingPushSimulator", "SimulatedEffects", "checker_for", "effect_model",
           "learned_trained_on_piles", "predict_each", "resolve_effects"]

PREDICTION_MOTION = dataclasses.replace(PUSH_MOTION, push_speed_m_s=0.25)
"""The hand's path for predictions: as executed, but pushing at 0.25 m/s instead of 0.1."""

class ReachingPushSimulator(PushSimulator):
    """`PushSimulator` whose hand starts `approach_m` before the first object behind e,
    however far e lies beyond it (long pushes, as the robot's push skill makes them)."""

    reach_far = True


@runtime_checkable
class EffectModel(Protocol):
    """Predicts the scene after each push, every push starting from `scene`."""

    name: str

    def predict(self, scene: Scene, pushes: Sequence[PushAction],
                held: tuple[str, ...] = ()) -> list[Scene]:
        """`held`: objects a second hand holds in place (push-secured)."""
        ...


class SimulatedEffects:
    """Physics as the effect model: each push simulated in MuJoCo from the settled scene."""

    name = "simulated"

    def __init__(self, motion: PushMotion = PREDICTION_MOTION,
                 hand: HandGeometry = PADDLE_HAND) -> None:
        self.motion, self.hand = motion, hand

    def predict(self, scene: Scene, pushes: Sequence[PushAction],
                held: tuple[str, ...] = ()) -> list[Scene]:
        if not pushes:
            return []
        simulator = ReachingPushSimulator(scene, hand=self.hand, motion=self.motion, held=held)
        settle(simulator.world, simulator.data, PUSH_REST)
        return simulator.pushes_from(simulator.object_qpos(), pushes)


class LearnedEffects:
    """The learned push predictor (`prediction.push.predictor.PushPredictor`), batched."""

    name = "learned"

    def __init__(self, predictor=None, model_path: Path | None = None,
                 segment_m: float | None = None, motion: PushMotion = PREDICTION_MOTION,
                 hand: HandGeometry = PADDLE_HAND) -> None:
        """`segment_m`: contact travel per predicted segment (None: what the model's
        training pushes cover, `prediction.push.rollout.segment_for`)."""
        if predictor is None:
            predictor = _load_predictor(model_path)
        self.predictor = predictor
        self.motion, self.hand = motion, hand
        if segment_m is None:
            from prediction.push.rollout import segment_for

            segment_m = segment_for(predictor)
        self.segment_m = segment_m

    def predict(self, scene: Scene, pushes: Sequence[PushAction],
                held: tuple[str, ...] = ()) -> list[Scene]:
        """Each push rolled out in segments the model was trained on
        (`prediction.push.rollout`), the hand meeting objects where the simulated hand
        does. `held` is ignored: the graph network was trained without a securing hand
        (the secured object's motion is not judged, `planner.refinement.plan_refinement`)."""
        if not pushes:
            return []
        from prediction.push.rollout import rollout_poses
        from prediction.push.trajectory import contact_distance_m

        contact = np.array([contact_distance_m(scene, push, self.hand, self.motion,
                                               reach_far=True) or 0.0 for push in pushes])
        positions, quats = rollout_poses(
            self.predictor, scene, np.array([p.direction for p in pushes]),
            np.array([p.end_m for p in pushes]), contact, self.segment_m)
        names = scene.names
        return [scene.with_poses({name: Pose(p, q) for name, p, q in
                                  zip(names, ps, qs, strict=True)})
                for ps, qs in zip(positions, quats, strict=True)]

    def predict_each(self, scenes: Sequence[Scene], pushes: Sequence[PushAction]) -> list[Scene]:
        """Push k from `scenes[k]`, in one batch; the scenes hold the same objects in the
        same order, in different poses (where earlier strokes left them)."""
        if not pushes:
            return []
        from prediction.push.rollout import rollout_poses
        from prediction.push.trajectory import contact_distance_m

        contact = np.array([contact_distance_m(scene, push, self.hand, self.motion,
                                               reach_far=True) or 0.0
                            for scene, push in zip(scenes, pushes, strict=True)])
        starts = (np.array([[o.pose.position_m for o in s.objects] for s in scenes]),
                  np.array([[o.pose.quat_wxyz for o in s.objects] for s in scenes]))
        positions, quats = rollout_poses(
            self.predictor, scenes[0], np.array([p.direction for p in pushes]),
            np.array([p.end_m for p in pushes]), contact, self.segment_m, starts)
        names = scenes[0].names
        return [scene.with_poses({name: Pose(p, q) for name, p, q in
                                  zip(names, ps, qs, strict=True)})
                for scene, ps, qs in zip(scenes, positions, quats, strict=True)]


def predict_each(effects: EffectModel, scenes: Sequence[Scene],
                 pushes: Sequence[PushAction]) -> list[Scene]:
    """Push k predicted from `scenes[k]`: in one batch where the model can (the learned
    one), else one batch per distinct scene."""
    if hasattr(effects, "predict_each"):
        return effects.predict_each(scenes, pushes)
    out: list[Scene | None] = [None] * len(pushes)
    groups: dict[int, tuple[Scene, list[int]]] = {}
    for k, scene in enumerate(scenes):
        groups.setdefault(id(scene), (scene, []))[1].append(k)
    for scene, ks in groups.values():
        for k, predicted in zip(ks, effects.predict(scene, [pushes[k] for k in ks]),
                                strict=True):
            out[k] = predicted
    return out


def prefetch_learned_model(effects: str) -> None:
    """Starts importing the learned model's code (torch: about 2.5 s) on a background
    thread when `effects` may use it, so that the import overlaps building the world and
    the first look. `_load_predictor` then finds it imported, or imports it itself (and
    reports any error) if the prefetch failed. `effect_model` waits for it to end: a
    process forked mid-import (the planner's child) would inherit its module locks held."""
    global _prefetch
    if effects == "simulated" or _prefetch is not None:
        return

    def quietly_import() -> None:
        with contextlib.suppress(Exception):  # the import in `_load_predictor` reports it
            importlib.import_module("prediction.push.predictor")

    _prefetch = threading.Thread(target=quietly_import, name="prefetch-torch", daemon=True)
    _prefetch.start()


_prefetch: threading.Thread | None = None


@functools.lru_cache(maxsize=4)
def _load_predictor(model_path: Path | None):
    """The push predictor at `model_path` (None: the shipped weights), loaded once per
    process (it keeps no state between predictions)."""
    import torch

    # one thread: the planner's batches are small, and on a shared CPU two threads stall
    # whenever another process holds a core (docs/benchmarks.md, push prediction)
    torch.set_num_threads(1)
    try:
        module = importlib.import_module("prediction.push.predictor")
    except ModuleNotFoundError:
        raise InputError(
            "--effects learned: the learned push model (prediction/push/predictor.py) is not "
            "installed in this checkout yet; use --effects simulated"
        ) from None
    predictor_class = getattr(module, "PushPredictor", None)
    if predictor_class is None:
        raise InputError("--effects learned: prediction.push.predictor has no PushPredictor")
    try:
        if hasattr(predictor_class, "load"):  # PushPredictor.load(path=shipped weights)
            return (predictor_class.load(model_path) if model_path is not None
                    else predictor_class.load())
        return predictor_class(model_path) if model_path is not None else predictor_class()
    except (OSError, ValueError, RuntimeError, TypeError) as error:
        raise InputError(f"--effects learned: cannot load the push model ({error})") from None


EFFECT_MODELS = ("auto", "simulated", "learned")
ON_TABLE_TOLERANCE_M = 0.01


def resolve_effects(name: str, scene: Scene,
                    trained_on_piles: Callable[[], bool] = lambda: False) -> tuple[str, str]:
    """The effect model `name` means for `scene`, and why: `auto` is the learned model
    where the scene is like its training scenes (every object resting on the table, or
    piles where `trained_on_piles()`: a model of `datagen push --profile mixed` data), else
    MuJoCo (a model that never saw a stack cannot foresee one falling)."""
    if name != "auto":
        return name, "as asked"
    stacked = [obj.name for obj in scene.objects
               if obj.bottom_z_m > scene.table.top_z_m + ON_TABLE_TOLERANCE_M]
    if not stacked:
        return "learned", "auto: every object rests on the table, as in the push model's " \
            "training"
    if trained_on_piles():
        return "learned", f"auto: {', '.join(stacked)} rest(s) on other objects, and the " \
            "learned push model was trained on piles"
    return "simulated", f"auto: {', '.join(stacked)} rest(s) on other objects, which " \
        "the learned push model was not trained on"


def learned_trained_on_piles(model_path: Path | None = None) -> bool:
    """Whether the push model at `model_path` (default the shipped one) was trained on
    piles (`datagen push --profile mixed`)."""
    return getattr(_load_predictor(model_path), "training_profile", "boxes") == "mixed"


def checker_for(name: str, check_top_k: int) -> EffectModel | None:
    """The model that checks the best candidates of effect model `name`
    (`RefinementConfig.check_top_k`): MuJoCo behind the learned model, else none."""
    return SimulatedEffects() if name == "learned" and check_top_k > 0 else None


def effect_model(name: str, model_path: Path | None = None) -> EffectModel:
    """The effect model called `name` (`simulated` or `learned`)."""
    if _prefetch is not None:
        _prefetch.join()
    if name == "simulated":
        return SimulatedEffects()
    if name == "learned":
        return LearnedEffects(model_path=model_path)
    raise InputError(f"--effects: found {name!r}, expected one of: {', '.join(EFFECT_MODELS)}")
