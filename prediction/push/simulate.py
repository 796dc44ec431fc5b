"""Executing pushes in MuJoCo: a scene's world plus the mocap hand, stepped in C.

The hand's positions for every step are computed up front and handed to
`mujoco.rollout` as mocap controls, so the push runs without a Python round trip per
step; the objects then settle (`robot.settle`). Physics settings are `robot.physics`'s.
The world is built with its table top at `SIM_TABLE_TOP_Z_M` and results are shifted
back, so a scene may stand at any height (the world builder's table legs need > 4 cm).
"""

import copy
import dataclasses
import os
import time
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import mujoco
import mujoco.rollout
import numpy as np

from perception.pose import Pose
from perception.rotations import quat_from_yaw
from perception.scene import Scene
from prediction.push.hand import (
    ARMAR6_HAND,
    HAND_BODY,
    HandGeometry,
    add_hand,
    strip_visual_assets,
)
from prediction.push.trajectory import PUSH_MOTION, PushAction, PushMotion, hand_path, sample_path
from robot.physics import PUSH_PHYSICS, PhysicsConfig
from robot.settle import RestCriteria, settle
from robot.world import World, build_world_spec

SIM_TABLE_TOP_Z_M = 0.85

PUSH_REST = RestCriteria(hold_s=0.15, max_time_s=3.0)
"""After a push: every object slower than 5 mm/s and 0.05 rad/s for 0.15 s, at most 3 s."""

_STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS
_CONTROL = mujoco.mjtState.mjSTATE_MOCAP_POS | mujoco.mjtState.mjSTATE_MOCAP_QUAT
_PARK_M = np.array([0.0, 0.0, 10.0])
"""Where the hand waits between pushes, far from everything."""


@dataclass(frozen=True)
class PushOutcome:
    """Object poses after one push and how the simulation went."""

    qpos_after: np.ndarray
    """Positions and quaternions [w, x, y, z] of the objects in scene order, shape (N, 7)."""
    settled: bool
    """Whether all objects came to rest within `PUSH_REST.max_time_s` after the push."""
    push_steps: int
    settle_steps: int


class PushSimulator:
    """One scene's compiled world with the hand; pushes accumulate on its state."""

    def __init__(
        self, scene: Scene, hand: HandGeometry = ARMAR6_HAND, motion: PushMotion = PUSH_MOTION,
        physics: PhysicsConfig = PUSH_PHYSICS, rest: RestCriteria = PUSH_REST,
        held: tuple[str, ...] = (),
    ) -> None:
        """`held`: objects welded in place at their start pose, as a securing hand holds
        them (push-secured, thesis Algorithm 5)."""
        self.hand, self.motion, self.rest = hand, motion, rest
        self._dz_m = SIM_TABLE_TOP_Z_M - scene.table.top_z_m
        self._scene = scene
        spec = build_world_spec(_shifted(scene, self._dz_m), physics)
        strip_visual_assets(spec)
        add_hand(spec, hand, physics)
        shifted = _shifted(scene, self._dz_m)
        for name in held:
            add_hold(spec, name, shifted.object(name).pose, physics)
        self.world = World.from_spec(spec, _shifted(scene, self._dz_m))
        self.model = self.world.model
        self.data = mujoco.MjData(self.model)
        self._mocap_id = int(self.model.body(HAND_BODY).mocapid[0])
        self.reset()

    @property
    def scene(self) -> Scene:
        """The scene with every object at its current simulated pose."""
        return self._scene.with_poses({
            obj.name: Pose(q[:3], q[3:]) for obj, q in zip(self._scene.objects,
                                                          self.object_qpos(), strict=True)
        })

    def reset(self, qpos: np.ndarray | None = None) -> None:
        """Puts the objects at `qpos` (N, 7) (default: the scene's poses), at rest."""
        mujoco.mj_resetData(self.model, self.data)
        if qpos is None:
            qpos = np.array([np.concatenate([o.pose.position_m, o.pose.quat_wxyz])
                             for o in self._scene.objects])
        self.set_object_qpos(qpos)

    def set_object_qpos(self, qpos: np.ndarray) -> None:
        qpos = np.array(qpos, dtype=float).reshape(-1, 7)
        qpos[:, 2] += self._dz_m
        self.data.qpos[self.world.qpos_addresses[:, None] + np.arange(7)] = qpos
        self.data.qvel[:] = 0.0
        self.data.mocap_pos[self._mocap_id] = _PARK_M
        mujoco.mj_forward(self.model, self.data)

    def object_qpos(self) -> np.ndarray:
        """Current object poses in the scene's frame, shape (N, 7)."""
        qpos = self.world.object_qpos(self.data)
        qpos[:, 2] -= self._dz_m
        return qpos

    reach_far = False
    """Whether the hand starts before the first object behind e however far it lies
    (`contact_distance_m`); subclasses for long pushes set it."""

    def hand_controls(self, action: PushAction) -> np.ndarray:
        """Mocap position and quaternion of the hand at every step, shape (S, 7)."""
        shifted = PushAction(action.direction, action.end_m + [0.0, 0.0, self._dz_m])
        waypoints, times = hand_path(self.world.current_scene(self.data), shifted, self.hand,
                                     self.motion, self.reach_far)
        positions = sample_path(waypoints, times, self.model.opt.timestep)
        quat = np.broadcast_to(quat_from_yaw(action.yaw_rad), (len(positions), 4))
        return np.hstack([positions, quat])

    def push(self, action: PushAction) -> PushOutcome:
        """Executes `action` from the current state, withdraws the hand, lets objects settle."""
        model, data = self.model, self.data
        controls = self.hand_controls(action)
        state = np.empty(mujoco.mj_stateSize(model, _STATE))
        mujoco.mj_getState(model, data, state, _STATE)
        states, _ = mujoco.rollout.rollout(
            model, data, state[None], controls[None], control_spec=_CONTROL,
            initial_warmstart=data.qacc_warmstart[None].copy(),
        )
        mujoco.mj_setState(model, data, states[0, -1], _STATE)
        data.mocap_pos[self._mocap_id] = _PARK_M
        mujoco.mj_forward(model, data)
        start_s = data.time
        result = settle(self.world, data, self.rest)
        settle_steps = int(round((data.time - start_s) / model.opt.timestep))
        return PushOutcome(self.object_qpos(), result.at_rest, len(controls), settle_steps)


    def pushes_from(self, qpos: np.ndarray, actions: Sequence[PushAction],
                    threads: int | None = None) -> list[Scene]:
        """The scene after each of `actions`, every one pushed from the objects at `qpos`
        (N, 7), at rest. The pushes are independent, so they run on `threads` threads
        (default `simulation_threads()`), each with its own `MjData` of this model (MuJoCo
        steps without the GIL): the same scenes as one after another."""
        threads = max(1, min(threads or simulation_threads(), len(actions)))

        def run(simulator: PushSimulator, chunk: Sequence[PushAction]) -> list[Scene]:
            scenes = []
            for action in chunk:
                simulator.reset(qpos)
                simulator.push(action)
                scenes.append(simulator.scene)
            return scenes

        if threads == 1:
            return run(self, actions)
        copies = [self] + [self._with_own_data() for _ in range(threads - 1)]
        chunks = [actions[k::threads] for k in range(threads)]
        with ThreadPoolExecutor(threads) as pool:
            done = list(pool.map(run, copies, chunks))
        return [done[i % threads][i // threads] for i in range(len(actions))]

    def _with_own_data(self) -> "PushSimulator":
        """This simulator's compiled model with a data of its own."""
        twin = copy.copy(self)
        twin.data = mujoco.MjData(self.model)
        return twin


def simulation_threads() -> int:
    """Threads for independent simulations: `STACKTAMP_SIMULATION_THREADS`, else the CPUs
    this process may use (`bench run --workers` gives each worker its share)."""
    configured = os.environ.get(SIMULATION_THREADS_VARIABLE, "")
    if configured.isdigit() and int(configured) >= 1:
        return int(configured)
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else \
        (os.cpu_count() or 1)


SIMULATION_THREADS_VARIABLE = "STACKTAMP_SIMULATION_THREADS"


def add_hold(spec: mujoco.MjSpec, name: str, pose: Pose, physics: PhysicsConfig) -> None:
    """Welds body `name` at `pose` to the world (a second hand holding it in place), as
    stiff as contacts (`physics.solref`): it holds within a few millimetres."""
    weld = spec.add_equality(type=mujoco.mjtEq.mjEQ_WELD, name1=name,
                             objtype=mujoco.mjtObj.mjOBJ_BODY)
    rotation = pose.rotation
    data = np.zeros(12)
    # relpose: the world's pose in the body's frame (the inverse of the body's pose)
    data[3:6] = -rotation.T @ pose.position_m
    w, x, y, z = pose.quat_wxyz
    data[6:10] = [w, -x, -y, -z]
    data[10] = 1.0  # torque scale
    weld.data = data
    weld.solref = list(physics.solref)


def _shifted(scene: Scene, dz_m: float) -> Scene:
    table = dataclasses.replace(scene.table, top_z_m=scene.table.top_z_m + dz_m)
    objects = tuple(
        obj.with_pose(obj.pose.with_position(obj.pose.position_m + [0.0, 0.0, dz_m]))
        for obj in scene.objects
    )
    return Scene(table, objects)


def simulate_push(
    scene: Scene, action: PushAction, hand: HandGeometry = ARMAR6_HAND,
    motion: PushMotion = PUSH_MOTION, physics: PhysicsConfig = PUSH_PHYSICS,
) -> PushOutcome:
    """Object poses after pushing `scene` (objects at rest at their poses) with `action`."""
    return PushSimulator(scene, hand, motion, physics).push(action)


def benchmark_simulate(n_pushes: int = 50, n_objects: int = 5, seed: int = 0) -> dict[str, float]:
    """Wall time of simulated pushes on random `n_objects` scenes (one scene per push).

    Returns the median milliseconds per push with the world compiled once per scene
    and reused (as in data generation: `push_ms`), including the compile
    (`push_with_build_ms`, as `stacktamp simulate` does per line), and mean steps per push.
    """
    from prediction.push.datagen import DATAGEN, sample_push, sample_scene

    rng = np.random.default_rng(seed)
    push_ms, total_ms, steps = [], [], []
    for _ in range(n_pushes):
        scene = sample_scene(rng, DATAGEN, n_objects=n_objects)
        action = sample_push(rng, scene)
        t0 = time.perf_counter()
        simulator = PushSimulator(scene)
        t1 = time.perf_counter()
        outcome = simulator.push(action)
        t2 = time.perf_counter()
        push_ms.append(1e3 * (t2 - t1))
        total_ms.append(1e3 * (t2 - t0))
        steps.append(outcome.push_steps + outcome.settle_steps)
    return {
        "n_pushes": float(n_pushes), "n_objects": float(n_objects),
        "push_ms": float(np.median(push_ms)), "push_with_build_ms": float(np.median(total_ms)),
        "steps_per_push": float(np.mean(steps)),
    }
