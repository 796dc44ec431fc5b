"""The simulated world `stacktamp run` acts in: the robot (or a floating hand), the objects,
and a robot-less copy of the scene for the depth camera.

Pushes go to `robot.skills.push` (or the floating hand of `planner.effect_models`), lifts
to `robot.skills.grasp`, the secured actions to Algorithm 5 (`robot.skills.bimanual`,
`robot.skills.secured_push`). A lifted object is held: the camera no longer sees it
(`held`), and `put_away` hands it over, out of the scene, as a person taking it from the
robot's hand would (the simulation parks it far from the table, floating).
"""

import mujoco
import numpy as np

from perception.errors import StacktampError
from perception.scene import Scene
from perception.support_graph import SupportGraph
from planner.effect_models import PADDLE_HAND, ReachingPushSimulator
from planner.push_sampling import PushCandidate
from planner.scenario import Scenario
from planner.symbolic import GroundAction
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
        world: World | None = None
        if executor in ("auto", "robot"):
            try:
                from robot.scene_world import build_robot_world, new_robot_data

                world = build_robot_world(scenario.scene, scenario.robot)
                self.data = new_robot_data(world)
                self.robot = scenario.robot
                self.note = (f"{scenario.robot} push skill where an arm reaches the trajectory"
                             + (", else the floating hand" if executor == "auto" else ""))
            except (RuntimeError, ValueError, KeyError) as error:
                if executor == "robot":
                    raise StacktampError(f"cannot put {scenario.robot} in the world: "
                                         f"{error}") from None
                world = None
                self.note = f"floating hand ({scenario.robot} could not be built: {error})"
        if world is None:
            world = build_world(scenario.scene)
            self.data = world.new_data()
        self.world = world
        self.executor = executor
        self.settle_result = settle(world, self.data)
        self.camera_world = build_world(scenario.scene)
        self.camera_data = self.camera_world.new_data()
        self.sync_camera()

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
        visible = self.visible_scene()
        simulator = ReachingPushSimulator(visible, hand=PADDLE_HAND)
        outcome = simulator.push(candidate.push)
        qpos = self.world.object_qpos(self.data).copy()
        names = [obj.name for obj in self.scene().objects]
        qpos[[names.index(obj.name) for obj in visible.objects]] = outcome.qpos_after
        self.set_object_qpos(qpos)
        settle(self.world, self.data, RestCriteria(max_time_s=1.0))
        return "" if outcome.settled else "objects still moving when the push ended"

    def push_end_m(self, candidate: PushCandidate, perceived: Scene) -> np.ndarray:
        """The robot's TCP endpoint for `candidate`, from the perceived geometry."""
        from robot.skills.push import PUSH, push_tcp_height_m

        d = np.asarray(candidate.push.direction)
        obj = perceived.object(candidate.moved)
        end = np.asarray(candidate.push.end_m) - d * PUSH.hand_half_width_m
        end[2] = obj.bottom_z_m + push_tcp_height_m(self.robot)
        return end

    def push_with_robot(self, candidate: PushCandidate, perceived: Scene,
                        world: World | None = None, data: mujoco.MjData | None = None):
        """The robot's push skill for `candidate` (endpoint and height from the perceived
        geometry), in this world or in `world`/`data` (a dry run)."""
        from robot.skills.push import execute_push

        # The skill plans its arm motion where it runs, aiming the approach at the object
        # as it is there (a look before the push); a dry run in a drawn scene does the
        # same in that scene. One motion planned from the perceived object and followed
        # everywhere was measured worse (docs/benchmarks.md, End to end, sixth session).
        d = np.asarray(candidate.push.direction)
        return execute_push(world or self.world, self.data if data is None else data,
                            self.robot, candidate.moved, d, self.push_end_m(candidate, perceived))

    def dry_run(self, candidate: PushCandidate, perceived: Scene):
        """The robot's push in a world built from the perceived scene (the robot's own model
        of the table, arm and all): (skill outcome, resulting scene)."""
        _, outcome, after = self.dry_run_in(candidate, perceived, perceived)
        return outcome, after

    def dry_run_in(self, candidate: PushCandidate, perceived: Scene, imagined: Scene):
        """The robot's push for `candidate`, aimed by the `perceived` geometry, in a world
        built from `imagined` (the perceived scene, or one drawn from its uncertainty):
        (`imagined` settled, skill outcome, resulting scene)."""
        from robot.scene_world import build_robot_world, new_robot_data

        world = build_robot_world(imagined, self.robot)
        data = new_robot_data(world)
        settle(world, data, RestCriteria(max_time_s=1.0))
        start = world.current_scene(data)
        outcome = self.push_with_robot(candidate, perceived, world, data)
        return start, outcome, world.current_scene(data)

    def push_secured(self, candidate: PushCandidate, perceived: Scene, secured: str,
                     graph: SupportGraph):
        """Algorithm 5 with the push `candidate`, the second hand securing `secured`."""
        from robot.skills.secured_push import execute_secured_push

        return execute_secured_push(self.world, self.data, self.robot, candidate.moved, secured,
                                    np.asarray(candidate.push.direction),
                                    self.push_end_m(candidate, perceived), graph)

    # --- lifts ----------------------------------------------------------------------------

    def lift(self, name: str):
        """The robot's grasp-and-lift of `name` (`robot.skills.grasp`) with an arm that holds
        nothing."""
        from robot.models.robot_data import SIDES
        from robot.skills.grasp import execute_grasp

        busy = {hand.removesuffix("_hand") for hand in self.held.values()}
        outcome = execute_grasp(self.world, self.data, self.robot, name,
                                tuple(side for side in SIDES if side not in busy))
        if outcome.success:
            self.held[name] = f"{outcome.arm}_hand"
        return outcome

    def lift_secured(self, name: str, secured: str, graph: SupportGraph):
        """Algorithm 5: lift `name` while the second hand secures `secured`."""
        from robot.skills.bimanual import execute_bimanual

        outcome = execute_bimanual(self.world, self.data, self.robot, name, secured, graph)
        if outcome.grasp is not None and outcome.grasp.success:
            self.held[name] = f"{outcome.action_hand}_hand"
        return outcome

    def held_name(self, pddl_name: str) -> str:
        """The scene name of the held object `pddl_name` (PDDL names are lower case)."""
        return next(name for name in self.held if name.lower() == pddl_name.lower())

    def with_hands_used(self, lift: GroundAction) -> GroundAction:
        """The done `lift` (or `lift-secured`) with the hands the robot used: its grasp
        planner chooses the arm, not the plan."""
        hand = self.held[self.held_name(lift.args[0])]
        if lift.args[2] == hand:
            return lift
        if lift.name == "lift":
            return GroundAction(lift.name, (*lift.args[:2], hand))
        return GroundAction(lift.name, (*lift.args[:2], lift.args[3], lift.args[2]))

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
