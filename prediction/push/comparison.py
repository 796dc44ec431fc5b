"""The thesis's claim measured (§4.1, §4.3; issue 20 item 3): a learned model against physics.

On held-out pushes of a data set whose true masses and frictions were drawn from the
perception's priors, four predictors of the recorded outcome, side by side:

- `learned`: the graph network, one pass per push;
- `learned, rolled out`: the same network chained in segments as the planner uses it
  (`prediction.push.rollout.segment_for`: 5 cm for a model of the `boxes` profile);
- `mujoco, estimated`: MuJoCo with the parameters a robot has, the prior's median mass for
  the object's shape and size and the prior's mean friction (`perception.physics_priors`);
- `mujoco, true`: MuJoCo with the true parameters, an oracle no robot has. It does not
  reproduce the record exactly: the record's push started from the state the previous
  push left (contacts, velocities below the rest threshold), this one from rest.

Every predictor gets the true geometry and poses; they differ only in what they know
about physics. Errors are per object (pooled over the objects of all pushes), as `stacktamp
eval push` reports them, and by object shape and by scene kind (on the table only, or
with a pile). Times are wall seconds per 1000 pushes on this process's threads.
"""

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from perception.physics_priors import PHYSICS_PRIORS
from perception.pose import Pose
from perception.primitives import Box, Cylinder, Primitive
from perception.scene import Scene, SceneObject, Table
from prediction.push.data import split_by_scene
from prediction.push.datagen import SHAPE_KINDS, DatagenConfig
from prediction.push.predictor import PushPredictor
from prediction.push.rollout import rollout_poses, segment_for
from prediction.push.shards import read_dataset, spec_of
from prediction.push.simulate import PushSimulator
from prediction.push.training import Errors, rotation_angle
from prediction.push.trajectory import PUSH_MOTION, PushAction, PushMotion, contact_distance_m
from robot.physics import PUSH_PHYSICS, PhysicsConfig

__all__ = ["PREDICTORS", "PushCase", "compare_predictors", "held_out_cases", "learned_outcomes",
           "object_errors", "simulated_outcomes"]

PREDICTORS = ("learned", "learned, rolled out", "mujoco, estimated", "mujoco, true")

PILE_HEIGHT_M = 0.01
"""An object whose bottom is this far above the table top stands on another: a pile."""


@dataclass(frozen=True)
class PushCase:
    """One recorded push: the scene before (true parameters), the action, the poses after."""

    scene: Scene
    action: PushAction
    qpos_after: np.ndarray
    """Shape (N, 7): position and quaternion [w, x, y, z]."""
    push_index: int
    """The push's place in its scene's sequence (0: the scene's first, from rest)."""

    @property
    def pile(self) -> bool:
        return any(o.bottom_z_m > self.scene.table.top_z_m + PILE_HEIGHT_M
                   for o in self.scene.objects)


def _primitive(size_m: np.ndarray, kind: int) -> Primitive:
    if SHAPE_KINDS[int(kind)] == "cylinder":
        return Cylinder(float(size_m[0]) / 2, float(size_m[2]))
    return Box(tuple(float(s) for s in size_m))


def held_out_cases(data_dir: Path, n_pushes: int, seed: int = 0, split_seed: int = 0,
                   test_split: bool = True) -> tuple[list[PushCase], DatagenConfig]:
    """`n_pushes` pushes drawn with `seed` from the test split (split by scene with
    `split_seed`, as training does) or, with `test_split` False, from every scene."""
    config = spec_of(data_dir).config
    arrays = read_dataset(data_dir)
    pool = split_by_scene(arrays["scene_index"], split_seed)["test"] if test_split \
        else np.arange(len(arrays["scene_index"]))
    rng = np.random.default_rng(seed)
    chosen = np.sort(rng.choice(pool, min(n_pushes, len(pool)), replace=False))
    table_xy = config.region_center_m
    cases = []
    for i in chosen:
        n = int(arrays["n_objects"][i])
        table = Table(config.table_size_m, float(arrays["table_top_z_m"][i]), table_xy)
        objects = tuple(
            SceneObject(name=f"object_{k}",
                        primitive=_primitive(arrays["size_m"][i, k], arrays["shape_kind"][i, k]),
                        pose=Pose(arrays["qpos_before"][i, k, :3], arrays["qpos_before"][i, k, 3:]),
                        mass_kg=float(arrays["mass_kg"][i, k]),
                        friction=float(arrays["friction"][i, k]))
            for k in range(n))
        cases.append(PushCase(Scene(table, objects),
                              PushAction(arrays["direction"][i], arrays["end_m"][i]),
                              arrays["qpos_after"][i, :n], int(arrays["push_index"][i])))
    return cases, config


def estimated(scene: Scene) -> Scene:
    """The scene with the parameters a robot estimates: the prior's median mass and mean
    friction."""
    return Scene(scene.table, tuple(
        SceneObject(name=o.name, primitive=o.primitive, pose=o.pose,
                    mass_kg=PHYSICS_PRIORS.mass_kg(o.primitive),
                    friction=PHYSICS_PRIORS.friction_mean, rgba=o.rgba)
        for o in scene.objects))


def simulated_outcomes(cases: list[PushCase], config: DatagenConfig, estimate: bool = False,
                       physics: PhysicsConfig = PUSH_PHYSICS, motion: PushMotion = PUSH_MOTION,
                       ) -> tuple[list[np.ndarray], float]:
    """Each case's push simulated from rest at its start poses, with its true parameters or
    (`estimate`) the robot's estimates, under `physics` and `motion`; also the time [s]."""
    outcomes, start = [], time.perf_counter()
    for case in cases:
        simulator = PushSimulator(estimated(case.scene) if estimate else case.scene,
                                  hand=config.hand, motion=motion, physics=physics)
        simulator.reach_far = config.reach_far
        outcomes.append(simulator.push(case.action).qpos_after)
    return outcomes, time.perf_counter() - start


def learned_outcomes(cases: list[PushCase], predictor: PushPredictor, config: DatagenConfig,
                     rolled_out: bool = False) -> tuple[list[np.ndarray], float]:
    """Each case's outcome by the learned model, in one batch (or `rolled_out` as the
    planner chains it); also the time [s]."""
    start = time.perf_counter()
    if not rolled_out:
        poses = predictor.predict_each([c.scene for c in cases],
                                       [(c.action.direction, c.action.end_m) for c in cases])
        outcomes = [np.hstack(p) for p in poses]
        return outcomes, time.perf_counter() - start
    outcomes = []
    for case in cases:  # one scene per push: the rollout batches pushes of one scene
        contact = contact_distance_m(case.scene, case.action, config.hand, PUSH_MOTION,
                                     reach_far=True) or 0.0
        p, q = rollout_poses(predictor, case.scene, case.action.direction[None],
                             case.action.end_m[None], np.array([contact]),
                             segment_for(predictor))
        outcomes.append(np.hstack([p[0], q[0]]))
    return outcomes, time.perf_counter() - start


def object_errors(cases: list[PushCase], outcomes: list[np.ndarray], keep) -> Errors:
    position, angle = [], []
    for case, outcome in zip(cases, outcomes, strict=True):
        for k, obj in enumerate(case.scene.objects):
            if not keep(case, obj):
                continue
            position.append(np.linalg.norm(outcome[k, :3] - case.qpos_after[k, :3]))
            angle.append(rotation_angle(Pose([0, 0, 0], case.qpos_after[k, 3:]).rotation[None],
                                        Pose([0, 0, 0], outcome[k, 3:]).rotation[None])[0])
    return Errors(np.array(position), np.array(angle))


GROUPS = {
    "all": lambda case, obj: True,
    "boxes": lambda case, obj: isinstance(obj.primitive, Box),
    "cylinders": lambda case, obj: isinstance(obj.primitive, Cylinder),
    "table only": lambda case, obj: not case.pile,
    "piles": lambda case, obj: case.pile,
}
"""Which objects each row of the table counts."""


def compare_predictors(data_dir: Path, model_path: Path, n_pushes: int, seed: int = 0,
                       test_split: bool = True) -> dict:
    """Errors and times of the `PREDICTORS` on `n_pushes` held-out pushes of `data_dir`."""
    cases, config = held_out_cases(data_dir, n_pushes, seed, test_split=test_split)
    predictor = PushPredictor.load(model_path)
    no_motion = [np.hstack([[o.pose.position_m for o in c.scene.objects],
                            [o.pose.quat_wxyz for o in c.scene.objects]]) for c in cases]
    runs = {
        "learned": learned_outcomes(cases, predictor, config, rolled_out=False),
        "learned, rolled out": learned_outcomes(cases, predictor, config, rolled_out=True),
        "mujoco, estimated": simulated_outcomes(cases, config, estimate=True),
        "mujoco, true": simulated_outcomes(cases, config),
        "no motion": (no_motion, 0.0),
    }
    rows = {name: {"s_per_1000": 1000 * seconds / max(len(cases), 1),
                   **{group: object_errors(cases, outcomes, keep).summary()
                      for group, keep in GROUPS.items()}}
            for name, (outcomes, seconds) in runs.items()}
    return {"data": str(data_dir), "model": str(model_path), "pushes": len(cases),
            "piles": int(sum(c.pile for c in cases)), "seed": seed,
            "test_split": test_split, "predictors": rows}
