"""The push predictor for the planner: N candidate pushes on one scene, one batched pass.

    predictor = PushPredictor.load()            # prediction/weights/push_gnn.pt
    scenes = predictor.predict(scene, [(direction, end), ...])

Every candidate push becomes one action-centric graph of the scene's objects; the N
graphs are evaluated together (in chunks of `chunk` graphs, which keeps the working set
in cache on CPUs) and each predicted pose is transformed back to the world frame.
Every object is given to the network as its bounding box (as the thesis represents every
object, §4.1.1) and its shape kind, which models trained on shapes read
(`PushModelConfig.shape_feature`); the boxes-only model sees cylinders and spheres as boxes.

Timing (docs/benchmarks.md, "Push prediction"): 1000 pushes on a 5-object scene take about
0.12 s on one core here. On a CPU shared with other jobs call `torch.set_num_threads(1)`:
torch's default of one thread per core stalls badly when another process holds a core.
`predict_poses` returns arrays and skips building the `Scene` objects (about a third of
`predict`'s time).
"""

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch
from numpy.typing import ArrayLike

from perception.errors import InputError
from perception.pose import Pose
from perception.primitives import Primitive
from perception.scene import Scene
from prediction.push.datagen import SHAPE_KINDS
from prediction.push.graphs import (
    action_frames,
    build_graphs,
    dense_edges,
    node_features,
    quat_to_rotation,
    rotation_to_quat,
    to_action_frame,
    to_world,
    unflatten,
)
from prediction.push.model import PushGNN, fold_batch_norm
from prediction.push.training import load_weights
from prediction.shipped import DEFAULT_WEIGHTS


def bounding_size_m(obj) -> np.ndarray:
    """Extents of an object's bounding box in its own frame, shape (3,)."""
    if not isinstance(obj.primitive, Primitive):
        raise InputError(f"object {obj.name!r}: unknown shape {type(obj.primitive).__name__}; "
                         "the push predictor handles box, cylinder, sphere")
    return np.asarray(obj.primitive.bounding_size_m, dtype=float)


def shape_descriptor(obj) -> np.ndarray:
    """The network's shape of an object: bounding-box extents and shape kind, shape (4,)
    (a sphere, never in the data, counts as a box)."""
    kind = SHAPE_KINDS.index(obj.primitive.shape) if obj.primitive.shape in SHAPE_KINDS else 0
    return np.append(bounding_size_m(obj), float(kind))


def validate_pushes(pushes: Sequence[tuple[ArrayLike, ArrayLike]]) -> tuple[np.ndarray,
                                                                            np.ndarray]:
    """Directions and endpoints of `pushes` as arrays (N, 3), (N, 3); `InputError` names
    the first bad push."""
    directions, ends = [], []
    for i, push in enumerate(pushes):
        try:
            direction, end = push
            direction = np.asarray(direction, dtype=float).reshape(3)
            end = np.asarray(end, dtype=float).reshape(3)
        except (TypeError, ValueError):
            raise InputError(f"push {i}: expected (direction (3,), end (3,)), got {push!r}") \
                from None
        if not (np.isfinite(direction).all() and np.isfinite(end).all()):
            raise InputError(f"push {i}: direction and end must be finite, got "
                             f"{direction.tolist()}, {end.tolist()}")
        if np.hypot(direction[0], direction[1]) < 1e-9 or abs(direction[2]) > 1e-9:
            raise InputError(f"push {i}: direction must be a non-zero horizontal vector "
                             f"[dx, dy, 0], got {direction.tolist()}")
        directions.append(direction)
        ends.append(end)
    return np.array(directions).reshape(-1, 3), np.array(ends).reshape(-1, 3)


def validate_scene(scene: Scene) -> None:
    if not scene.objects:
        raise InputError("scene: expected at least one object, got none")
    for obj in scene.objects:
        pose = obj.pose
        if not (np.isfinite(pose.position_m).all() and np.isfinite(pose.quat_wxyz).all()):
            raise InputError(f"object {obj.name!r}: pose must be finite, got position "
                             f"{pose.position_m.tolist()}, quat {pose.quat_wxyz.tolist()}")
        size = bounding_size_m(obj)
        if not (np.isfinite(size).all() and (size > 0).all()):
            raise InputError(f"object {obj.name!r}: size must be positive, got {size.tolist()}")


class PushPredictor:
    """A trained push model ready for batched prediction."""

    def __init__(self, model: PushGNN, metadata: dict | None = None, chunk: int | None = 128,
                 dense: bool = False, fold: bool = True) -> None:
        """`chunk`: graphs per pass (None: all at once); `dense`: complete-graph layout
        (`PushGNN.forward_dense`) instead of edge lists; `fold`: batch norm folded into the
        linear layers. None of them changes the predictions beyond float rounding."""
        model.eval()
        self.model = fold_batch_norm(model) if fold else model
        self.metadata = metadata or {}
        self.chunk = chunk
        self.dense = dense

    @property
    def training_profile(self) -> str:
        """The `datagen push --profile` of the model's training data (`boxes` for models
        whose data set predates profiles)."""
        return str((self.metadata.get("dataset") or {}).get("profile", "boxes"))

    @classmethod
    def load(cls, path: Path | str = DEFAULT_WEIGHTS, chunk: int | None = 128,
             dense: bool = False) -> "PushPredictor":
        model, metadata = load_weights(Path(path))
        return cls(model, metadata, chunk, dense)

    def predict_poses(self, scene: Scene, directions: np.ndarray, ends: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
        """Object positions (N, K, 3) and quaternions [w, x, y, z] (N, K, 4) after each of
        the N pushes `directions` (N, 3), `ends` (N, 3); inputs are not validated."""
        n = len(directions)
        positions = np.array([o.pose.position_m for o in scene.objects])
        quats = np.array([o.pose.quat_wxyz for o in scene.objects])
        return self.predict_poses_from(
            np.broadcast_to(positions, (n, *positions.shape)),
            np.broadcast_to(quats, (n, *quats.shape)),
            np.array([shape_descriptor(o) for o in scene.objects]), directions, ends)

    def predict_poses_from(self, positions_m: np.ndarray, quats_wxyz: np.ndarray,
                           shapes: np.ndarray, directions: np.ndarray, ends: np.ndarray
                           ) -> tuple[np.ndarray, np.ndarray]:
        """As `predict_poses`, but push i starts from its own object poses: positions
        (N, K, 3), quaternions (N, K, 4); `shapes` (K, 4), or (N, K, 4) per push, are the
        objects' `shape_descriptor`s."""
        n, k = len(directions), np.shape(shapes)[-2]
        with torch.inference_mode():
            position = torch.tensor(np.asarray(positions_m), dtype=torch.float32)
            rotation = quat_to_rotation(torch.tensor(np.asarray(quats_wxyz),
                                                     dtype=torch.float32))
            shape = torch.tensor(np.asarray(shapes), dtype=torch.float32)
            frames = action_frames(torch.tensor(directions, dtype=torch.float32),
                                   torch.tensor(ends, dtype=torch.float32))
            # local: [N, K, 3], [N, K, 3, 3]
            local_position, local_rotation = to_action_frame(frames, position, rotation)
            features = node_features(local_position, local_rotation, shape.expand(n, k, 4))
            mask = torch.ones(n, k, dtype=torch.bool)
            chunk = self.chunk or n
            outputs = []
            for start in range(0, n, chunk):
                part = features[start:start + chunk]
                if self.dense:
                    new_position, new_rotation = self.model.predict_dense(part,
                                                                          dense_edges(part))
                    outputs.append(torch.cat([new_position, new_rotation.flatten(-2)], dim=-1))
                    continue
                graphs = build_graphs(part, mask[start:start + chunk])
                new_position, new_rotation = self.model.predict(graphs)
                outputs.append(unflatten(torch.cat([new_position, new_rotation.flatten(-2)],
                                                   dim=-1), graphs))
            out = torch.cat(outputs)
            world_position, world_rotation = to_world(frames, out[..., :3],
                                                      out[..., 3:].reshape(n, k, 3, 3))
            quat = rotation_to_quat(world_rotation.double())
        return world_position.double().numpy(), quat.numpy()

    def predict(self, scene: Scene, pushes: Sequence[tuple[ArrayLike, ArrayLike]]
                ) -> list[Scene]:
        """The scene after each push (direction (3,), horizontal; end (3,)), in order."""
        validate_scene(scene)
        directions, ends = validate_pushes(pushes)
        if len(directions) == 0:
            return []
        positions, quats = self.predict_poses(scene, directions, ends)
        names = scene.names
        return [scene.with_poses({name: Pose(p, q) for name, p, q in zip(names, ps, qs,
                                                                         strict=True)})
                for ps, qs in zip(positions, quats, strict=True)]


    def predict_each(self, scenes: Sequence[Scene], pushes: Sequence[tuple[ArrayLike, ArrayLike]]
                     ) -> list[tuple[np.ndarray, np.ndarray]]:
        """Object positions (K, 3) and quaternions (K, 4) after push i in scene i, for scenes
        of any sizes: one batched pass for all the scenes of the same object count."""
        if len(scenes) != len(pushes):
            raise InputError(f"expected one push per scene, got {len(pushes)} pushes for "
                             f"{len(scenes)} scenes")
        for scene in scenes:
            validate_scene(scene)
        directions, ends = validate_pushes(pushes)
        by_count: dict[int, list[int]] = {}
        for i, scene in enumerate(scenes):
            by_count.setdefault(len(scene.objects), []).append(i)
        poses: list[tuple[np.ndarray, np.ndarray]] = [None] * len(scenes)  # type: ignore
        for index in by_count.values():
            group = [scenes[i].objects for i in index]
            positions, quats = self.predict_poses_from(
                np.array([[o.pose.position_m for o in objects] for objects in group]),
                np.array([[o.pose.quat_wxyz for o in objects] for objects in group]),
                np.array([[shape_descriptor(o) for o in objects] for objects in group]),
                directions[index], ends[index])
            for i, position, quat in zip(index, positions, quats, strict=True):
                poses[i] = (position, quat)
        return poses


def benchmark_predict(model_path: Path | None, n_objects: int = 5, n_pushes: int = 1000,
                      n_simulated: int = 100, repeats: int = 7, seed: int = 0,
                      threads: int | None = None, config: str | None = None,
                      chunk: int | None = 128, dense: bool = False) -> dict:
    """Wall time of predicting `n_pushes` candidate pushes on one random settled scene in
    one batched call vs simulating the first `n_simulated` of them, in one run.

    Simulation is timed per push twice: building the world for every push (what
    `stacktamp simulate` does per line) and reusing one compiled world reset to the scene
    (the cheapest use of MuJoCo for candidate evaluation). Medians throughout.
    `predict_s` is the whole `predict` call (validation, network, 1000 `Scene`s);
    `predict_poses_s` the arrays only (`predict_poses`). With
    `config` (a `CONFIGS` name) an untrained network of that architecture is timed instead
    of the weights at `model_path` (the time does not depend on the weights).
    """
    import time

    from prediction.push.datagen import DATAGEN, sample_push, sample_scene
    from prediction.push.simulate import PushSimulator, simulate_push
    from robot.settle import REST, settle

    if threads is not None:
        torch.set_num_threads(threads)
    torch.set_flush_denormal(True)
    rng = np.random.default_rng(seed)
    while True:
        simulator = PushSimulator(sample_scene(rng, DATAGEN, n_objects=n_objects))
        if settle(simulator.world, simulator.data, REST).at_rest:
            break
    scene = simulator.scene
    actions = [sample_push(rng, scene) for _ in range(n_pushes)]
    pushes = [(a.direction, a.end_m) for a in actions]
    if config is not None:
        from prediction.push.model import CONFIGS

        torch.manual_seed(seed)
        predictor = PushPredictor(PushGNN(CONFIGS[config]).eval(), chunk=chunk, dense=dense)
    else:
        predictor = PushPredictor.load(model_path, chunk=chunk, dense=dense)
    predictor.predict(scene, pushes[:8])  # warm-up
    directions, ends = validate_pushes(pushes)
    predict_s, poses_s = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        predictor.predict(scene, pushes)
        predict_s.append(time.perf_counter() - start)
        start = time.perf_counter()
        predictor.predict_poses(scene, directions, ends)
        poses_s.append(time.perf_counter() - start)
    build_ms, reuse_ms = [], []
    start_qpos = simulator.object_qpos()
    for action in actions[:n_simulated]:
        start = time.perf_counter()
        simulate_push(scene, action)
        build_ms.append(1e3 * (time.perf_counter() - start))
        simulator.reset(start_qpos)
        start = time.perf_counter()
        simulator.push(action)
        reuse_ms.append(1e3 * (time.perf_counter() - start))
    predict = float(np.median(predict_s))
    per_push = 1e3 * predict / n_pushes
    simulate_ms, simulate_reuse = float(np.median(build_ms)), float(np.median(reuse_ms))
    return {
        "model": config or str(model_path), "chunk": chunk, "dense": dense,
        "n_objects": n_objects, "n_pushes": n_pushes, "simulated": n_simulated,
        "threads": torch.get_num_threads(), "predict_s": predict,
        "predict_s_min": float(np.min(predict_s)), "predict_ms_per_push": per_push,
        "predict_poses_s": float(np.median(poses_s)),
        "simulate_ms_per_push": simulate_ms, "simulate_reuse_ms_per_push": simulate_reuse,
        "simulate_ms_per_push_mean": float(np.mean(build_ms)),
        "simulate_n_s_extrapolated": simulate_ms * n_pushes / 1e3,
        "speedup": simulate_ms / per_push, "speedup_reuse": simulate_reuse / per_push,
    }
