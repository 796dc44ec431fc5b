"""The simulated world `stacktamp run` acts in: the robot (or a floating hand), the objects,
and a robot-less copy of the scene for the depth camera.

Pushes go to `robot.skills.push` (or the floating hand of `planner.refinement.effect_models`), lifts
to `robot.skills.grasp`, the secured actions to Algorithm 5 (`robot.skills.bimanual`,
`robot.skills.secured_push`). A lifted object is held: the camera no longer sees it
(`held`), and `put_away` hands it over, out of the scene, as a person taking it from the
robot's hand would (the simulation parks it far from the table, floating).
"""

from contextlib import contextmanager

import mujoco
import numpy as np

from perception.errors import StacktampError
from perception.scene import Scene
from planner.refinement.effect_models import PADDLE_HAND, ReachingPushSimulator
from planner.refinement.push_sampling import PushCandidate
from planner.reporting.action_film import Film, Recorder, Take
from planner.scenario.loading import Scenario
from robot.settle import RestCriteria, settle
from robot.world import World, build_world

__all__ = ["STASH_M", "SimWorld"]

STASH_M = np.array([-3.0, 0.0, 0.5])
"""Where put-away objects float, 0.3 m apart along y: far from the table and the camera."""


def stash_position_m(index: int) -> np.ndarray:
    """Where the scene's object number `index` floats once out of the scene."""
    return STASH_M + [0.0, 0.3 * index, 0.0]


class SimWorld:
    """The simulated world the robot acts in, and a robot-less copy for the camera."""

    def __init__(self, scenario: Scenario, executor: str) -> None:
        self.scenario = scenario
        self.robot: str | None = None
        self.note = "floating hand only (--executor hand)"
        self.held: dict[str, str] = {}
        """Lifted objects -> the hand holding them."""
        self.put_away_names: list[str] = []
        self.placed_names: list[str] = []
        """Objects the robot put down in a place region, in that order."""
        self.trace: list[Scene] = []
        """The true scene after each command to the body (`acted`): the scorer's, never the
        executive's."""
        world: World | None = None
        if executor == "robot":
            try:
                from robot.scene_world import build_robot_world, new_robot_data

                world = build_robot_world(scenario.scene, scenario.robot)
                self.data = new_robot_data(world)
                self.robot = scenario.robot
                self.note = f"{scenario.robot}: every action by its own arms"
            except (RuntimeError, ValueError, KeyError) as error:
                raise StacktampError(f"cannot put {scenario.robot} in the world: "
                                     f"{error}") from None
        if world is None:
            world = build_world(scenario.scene)
            self.data = world.new_data()
        self.world = world
        self.executor = executor
        self.settle_result = settle(world, self.data)
        self.recorder = Recorder(world.model, self.data)
        self.takes: list[Take | None] = []
        """What the robot did during each action, for the report's videos (`acted`)."""
        self.camera_world = build_world(scenario.scene)
        self.camera_data = self.camera_world.new_data()
        self.sync_camera()
        self.acted()

    # --- state ----------------------------------------------------------------------------

    def scene(self) -> Scene:
        """Every object, held and put away ones included."""
        return self.world.current_scene(self.data)

    def visible_scene(self) -> Scene:
        """The objects on the table: neither held nor put away."""
        gone = set(self.held) | set(self.put_away_names)
        scene = self.scene()
        return Scene(scene.table, tuple(o for o in scene.objects if o.name not in gone))

    def sync_camera(self) -> None:
        """The camera's copy shows the objects where they are, without the held ones."""
        qpos = self.world.object_qpos(self.data).copy()
        names = [obj.name for obj in self.scene().objects]
        for k, name in enumerate(names):
            if name in self.held or name in self.put_away_names:
                qpos[k, :3] = stash_position_m(k)
        addresses = self.camera_world.qpos_addresses[:, None] + np.arange(7)
        self.camera_data.qpos[addresses] = qpos
        self.camera_data.qvel[:] = 0.0
        mujoco.mj_forward(self.camera_world.model, self.camera_data)

    def set_object_qpos(self, qpos: np.ndarray) -> None:
        self.data.qpos[self.world.qpos_addresses[:, None] + np.arange(7)] = qpos
        self.data.qvel[self.world.qvel_addresses[:, None] + np.arange(6)] = 0.0
        mujoco.mj_forward(self.world.model, self.data)

    # --- pushes ---------------------------------------------------------------------------

    def push_with_hand(self, candidate: PushCandidate) -> str:
        """The floating paddle of `--executor hand`: an ablation that simulates the push
        from the true scene (it is the world's stand-in, not the robot)."""
        visible = self.visible_scene()
        simulator = ReachingPushSimulator(visible, hand=PADDLE_HAND)
        outcome = simulator.push(candidate.push)
        qpos = self.world.object_qpos(self.data).copy()
        names = [obj.name for obj in self.scene().objects]
        qpos[[names.index(obj.name) for obj in visible.objects]] = outcome.qpos_after
        # filmed from here: the push itself ran in `mujoco.rollout`, whose steps no
        # observer sees; the video shows before, after and the settling
        with self.filming():
            self.set_object_qpos(qpos)
            settle(self.world, self.data, RestCriteria(max_time_s=1.0))
        return "" if outcome.settled else "objects still moving when the push ended"

    # --- sensing (for `planner.execution.robot_body`)
    # ------------------------------------------------

    def render(self, view, noise: str, rng: np.random.Generator):
        """An RGB-D image of the objects on the table from `view` (default: the head
        camera), with the scenario's noise model."""
        from perception.depth_noise import noise_model
        from robot.depth_camera import head_camera, render_depth

        self.sync_camera()
        view = head_camera(self.camera_world) if view is None else view
        return render_depth(self.camera_world, self.camera_data, view, 640, 480,
                            noise_model(noise), rng)

    @contextmanager
    def filming(self):
        """The world's motion inside the block goes into the current action's take."""
        with self.recorder.recording():
            yield

    def acted(self) -> None:
        """Records the true scene on the table after a command of the robot's body, for the
        scorer, and the action's take, for the report."""
        self.trace.append(self.visible_scene())
        self.takes.append(self.recorder.take())

    def film(self) -> Film:
        """The run's takes, aligned with `trace`."""
        table = self.scenario.scene.table
        return Film(self.world.model, tuple(self.takes), table.top_z_m,
                    (float(table.center_xy_m[0]), float(table.center_xy_m[1])))

    def put_down(self, name: str) -> None:
        """The robot opened its hand on the table (`robot.skills.place`): `name` is no
        longer held. The put-down is filmed into the take of the action before it."""
        self.held.pop(name)
        self.placed_names.append(name)
        take = self.recorder.take()
        if take is not None and self.takes:
            last = self.takes[-1]
            self.takes[-1] = take if last is None else Take(
                np.vstack([last.qpos, take.qpos]), last.fps)

    def put_away(self, name: str) -> None:
        """Hands the held `name` over: it floats far from the table; the hand opens and the
        arms go back to the start posture."""
        from robot.skills.retreat import execute_retreat

        hand = self.held.pop(name)
        self.put_away_names.append(name)
        body = self.world.model.body(name).id
        self.world.model.body_gravcomp[body] = 1.0
        k = [obj.name for obj in self.scene().objects].index(name)
        qpos = self.world.object_qpos(self.data).copy()
        qpos[k, :3] = stash_position_m(k)
        qpos[k, 3:] = [1.0, 0.0, 0.0, 0.0]
        self.set_object_qpos(qpos)
        if self.robot is not None:
            execute_retreat(self.world, self.data, self.robot, (hand.removesuffix("_hand"),))
        settle(self.world, self.data, RestCriteria(max_time_s=1.0))
