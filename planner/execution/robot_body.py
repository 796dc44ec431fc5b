"""The robot as the executive has it: a camera, joint encoders, and commands to its body.

`RobotBody` is the one boundary between the deciding code and the simulated world. It has
no method that returns where an object truly is. Its camera renders depth and colour; its
motions are planned in the robot's own model of the scene (a MuJoCo world built from the
*perceived* scene, the arm posed as its encoders read) and then followed, joint by joint,
in the world; its skills feel contacts and forces through the hand, as a robot does. What
an action did to the objects the executive learns only by looking again. The true state
is read after the run by `planner.execution.scorer`, never here.

A push's motion is planned once, in the model of the perceived scene, and that same plan is
followed in every dry run (the perceived scene and scenes drawn from its uncertainty) and
then in the world: the dry runs show what the real execution will do.
"""

from dataclasses import replace

import mujoco
import numpy as np

from perception.scene import Scene, SceneObject
from perception.support_graph import SupportGraph
from planner.action_bindings import bind
from planner.execution.sim_world import SimWorld
from planner.pddl.symbolic import GroundAction
from planner.refinement.push_sampling import PushCandidate
from robot.depth_camera import DepthImage, View
from robot.skills.place import HeldGrasp
from robot.world import World

__all__ = ["RobotBody"]


class RobotBody:
    """Sensors and commands of the robot in `world`; nothing else of the world."""

    def __init__(self, world: SimWorld) -> None:
        self._world = world
        self.arm_preference = None
        """(object, perceived scene, free arms) -> the arms a lift tries first (clear-table:
        those with room to put it down), or None: every free arm alike."""
        self._grasps: dict[str, tuple[HeldGrasp, SceneObject]] = {}
        """What the robot knows of each object it holds: its grasp, and the object as seen
        when it was lifted."""
        self._compiled: dict[int, tuple[Scene, World, dict[bool, mujoco.MjData]]] = {}
        """id(scene) -> (scene, its robot world, its data at the start posture as placed
        (False) and settled (True)): each imagined scene is compiled once (0.3-0.6 s), for
        planning and dry runs alike, and its data copied per use."""

    # --- what the robot knows of itself ---------------------------------------------------

    @property
    def robot(self) -> str | None:
        """The robot's name, None when only the floating hand acts (`--executor hand`)."""
        return self._world.robot

    @property
    def note(self) -> str:
        return self._world.note

    @property
    def held(self) -> dict[str, str]:
        """Object -> hand for what the robot's hands hold (it closed them on it)."""
        return dict(self._world.held)

    @property
    def placed(self) -> tuple[str, ...]:
        """What the robot put down in a place region, in that order."""
        return tuple(self._world.placed_names)

    @property
    def handed_over(self) -> tuple[str, ...]:
        """What the robot handed over, in that order."""
        return tuple(self._world.put_away_names)

    def held_name(self, pddl_name: str) -> str:
        """The scene name of the held object `pddl_name` (PDDL names are lower case)."""
        return next(name for name in self._world.held if name.lower() == pddl_name.lower())

    def with_hands_used(self, lift: GroundAction) -> GroundAction:
        """The done `lift` (or `lift-secured`) with the hands the robot used: its grasp
        planner chooses the arm, not the plan."""
        bound = bind(lift)
        hand = self._world.held[self.held_name(bound.moved)]
        if bound.hand == hand:
            return lift
        if bound.second_hand is None:
            return bound.with_roles(hand=hand)
        return bound.with_roles(hand=bound.second_hand, second_hand=bound.hand)

    # --- sensing --------------------------------------------------------------------------

    def look(self, view: View | None, noise: str, rng: np.random.Generator) -> DepthImage:
        """One RGB-D image from the head camera (or the scenario's `view`)."""
        return self._world.render(view, noise, rng)

    def camera_table(self):
        """The table as the scenario describes it (its plane is also what segmentation
        finds): the frame the camera's points are expressed against."""
        return self._world.scenario.scene.table

    # --- the robot's model of the scene ---------------------------------------------------

    def _imagined(self, scene: Scene, settled: bool) -> tuple[World, mujoco.MjData]:
        """The robot world of `scene` (compiled once, settled or not) and a fresh copy of
        its data at the start posture, settled or as placed."""
        import copy

        from robot.scene_world import build_robot_world, new_robot_data
        from robot.settle import RestCriteria, settle

        entry = self._compiled.get(id(scene))  # dry runs call this from several threads
        if entry is None:
            world = build_robot_world(scene, self.robot)
            entry = (scene, world, {})
            if len(self._compiled) > 32:  # scenes of earlier looks are not asked for again
                self._compiled.clear()
            self._compiled[id(scene)] = entry
        _, world, datas = entry
        data = datas.get(settled)
        if data is None:
            data = new_robot_data(world)
            if settled:
                settle(world, data, RestCriteria(max_time_s=1.0))
            datas[settled] = data
        return world, copy.deepcopy(data)

    def model_of(self, perceived: Scene) -> tuple[World, mujoco.MjData]:
        """A world built from `perceived` with the robot in it, posed as its encoders read."""
        from robot.scene_world import RobotHandles

        model, data = self._imagined(perceived, settled=False)
        if self._world.data is not None and self.robot is not None:
            real = RobotHandles.from_model(self._world.world.model, self.robot)
            mine = RobotHandles.from_model(model.model, self.robot)
            data.qpos[mine.qpos_addresses] = real.q(self._world.data)
            mujoco.mj_forward(model.model, data)
        return model, data

    def push_end_m(self, candidate: PushCandidate, perceived: Scene) -> np.ndarray:
        """The TCP endpoint for `candidate`, from the perceived geometry."""
        from planner.execution.robot_push_plan import push_end_m

        return push_end_m(self.robot, candidate.push, perceived.object(candidate.moved))

    def plan_push(self, candidate: PushCandidate, perceived: Scene):
        """The push skill's arm motion for `candidate` (§5.2.3), planned in the model of
        `perceived`: of the motions over every arm, hand yaw and IK solution whose whole
        sweep keeps off the other perceived objects (the move to the start, the push and
        retreat, the move back to the posture), the one with the largest Δq_min; when every
        one would touch another object, the best of them (the dry run simulates the touch
        and judges whether it shoves the object). None when none reaches the whole
        trajectory."""
        return self.plan_push_why(candidate, perceived)[0]

    def plan_push_why(self, candidate: PushCandidate, perceived: Scene):
        """`plan_push`; for each arm it did not use, why: its IK found no path along the
        push at any hand yaw (and where the hand would have gone), or its motions would
        sweep another object (the first named); the objects so swept (not empty with a
        plan: every plan touches one of them); and for each, where its arm passes low
        enough to touch it (`planner.execution.robot_push_plan.arm_footprint`)."""
        from planner.execution.robot_push_plan import (
            candidate_plans_and_self_blocks,
            clear_plan_and_reasons,
        )

        model, data = self.model_of(perceived)
        plans, self_blocks = candidate_plans_and_self_blocks(
            self.robot, model, data, perceived.object(candidate.moved), candidate.push)
        return clear_plan_and_reasons(self.robot, model, data, plans, candidate,
                                      self.push_end_m(candidate, perceived), self_blocks)

    def dry_run(self, plan, imagined: Scene):
        """`plan` followed in a world built from `imagined` (the perceived scene, or one
        drawn from its uncertainty): (`imagined` settled, skill outcome, resulting scene).
        Imagination only: the world is not touched."""
        from robot.skills.push_execution import execute_push_plan

        world, data = self._imagined(imagined, settled=True)
        start = world.current_scene(data)
        outcome = execute_push_plan(world, data, self.robot, plan)
        return start, outcome, world.current_scene(data)

    # --- acting ---------------------------------------------------------------------------

    def push(self, plan):
        """Follows the planned push in the world. The outcome says how the arm did (its
        tracking), not where the objects went: that takes a look."""
        from robot.skills.push_execution import execute_push_plan

        with self._world.filming():
            outcome = execute_push_plan(self._world.world, self._world.data, self.robot, plan)
        return replace(outcome, object_poses={})

    def push_with_hand(self, candidate: PushCandidate) -> str:
        """The floating paddle of `--executor hand` (an ablation, never a fallback)."""
        return self._world.push_with_hand(candidate)

    def push_secured(self, candidate: PushCandidate, perceived: Scene, secured: str,
                     graph: SupportGraph):
        """Algorithm 5 with the push `candidate`, the second hand securing `secured`,
        planned in the model of `perceived`."""
        from robot.skills.secured_push import execute_secured_push

        model = self.model_of(perceived)
        with self._world.filming():
            return execute_secured_push(
                self._world.world, self._world.data, self.robot, candidate.moved, secured,
                np.asarray(candidate.push.direction), self.push_end_m(candidate, perceived),
                graph, model=model)

    def lift(self, name: str, perceived: Scene):
        """Grasp-and-lift of `name` with an arm that holds nothing, planned in the model of
        `perceived`."""
        from robot.models.robot_data import SIDES
        from robot.skills.grasp import GraspStatus, execute_grasp

        busy = {hand.removesuffix("_hand") for hand in self._world.held.values()}
        free = tuple(side for side in SIDES if side not in busy)
        preferred = free if self.arm_preference is None else \
            self.arm_preference(name, perceived, free)
        model = self.model_of(perceived)
        with self._world.filming():
            outcome = execute_grasp(self._world.world, self._world.data, self.robot, name,
                                    preferred, model=model)
            if outcome.status in (GraspStatus.NO_GRASP, GraspStatus.NO_TRAJECTORY) \
                    and preferred != free:  # nothing moved: the other arm may
                outcome = execute_grasp(self._world.world, self._world.data, self.robot,
                                        name, free, model=model)
        if outcome.success:
            self._world.held[name] = f"{outcome.arm}_hand"
            self._remember_grasp(name, outcome, perceived)
        return replace(outcome, object_poses={})

    def lift_secured(self, name: str, secured: str, graph: SupportGraph, perceived: Scene):
        """Algorithm 5: lift `name` while the second hand secures `secured`."""
        from robot.skills.bimanual import execute_bimanual

        model = self.model_of(perceived)
        with self._world.filming():
            outcome = execute_bimanual(self._world.world, self._world.data, self.robot, name,
                                       secured, graph, model=model)
        if outcome.grasp is not None and outcome.grasp.success:
            self._world.held[name] = f"{outcome.action_hand}_hand"
            self._remember_grasp(name, outcome.grasp, perceived)
        return outcome

    def _remember_grasp(self, name: str, grasp, perceived: Scene) -> None:
        """The grasp by the robot's own kinematics, the object as it was seen."""
        obj = perceived.object(name)
        self._grasps[name] = (HeldGrasp(grasp.arm, grasp.grasp_tcp_m, grasp.grasp_rotation,
                                        obj.pose.position_m,
                                        float(grasp.grasp_tcp_m[2] - obj.bottom_z_m)), obj)

    def held_object(self, name: str) -> SceneObject:
        """The held `name` as the robot saw it before lifting it, where it hangs now (moved
        with the hand since the grasp)."""
        from perception.pose import Pose

        grasp, obj = self._grasps[name]
        tcp = self._world.data.site(f"tcp_{grasp.side}").xpos  # its encoders' kinematics
        return obj.with_pose(Pose(obj.pose.position_m + (tcp - grasp.tcp_m),
                                  obj.pose.quat_wxyz))

    def put_down(self, name: str, spots, perceived: Scene):
        """Carries the held `name` to the first of `spots` (x, y, turn) its arm reaches and
        puts it down (`robot.skills.place`), planned in the model of `perceived`."""
        from robot.skills.place import execute_place_plan, plan_place

        grasp, _ = self._grasps[name]
        other_busy = any(hand != f"{grasp.side}_hand" for hand in self._world.held.values())
        model, data = self.model_of(perceived)
        tallest = max((o.top_z_m for o in perceived.objects), default=perceived.table.top_z_m)
        reasons: list[str] = []
        plan = plan_place(self.robot, model, data, grasp, spots, perceived.table.top_z_m,
                          tallest, with_torso=not other_busy, reasons=reasons)
        if plan is None:
            outcome = execute_place_plan(self._world.world, self._world.data, self.robot, None)
            return replace(outcome, reason=f"{outcome.reason} ({'; '.join(reasons[:3])})")
        with self._world.filming():
            outcome = execute_place_plan(self._world.world, self._world.data, self.robot,
                                         plan, with_torso=not other_busy)
        self._world.put_down(name)  # filmed as part of the lift before it
        del self._grasps[name]
        return outcome

    def mark_step(self) -> None:
        """Tells the run's recorder that an action ended (the scorer reads the world then;
        nothing comes back here)."""
        self._world.acted()

    def hand_over(self, name: str) -> str:
        """Gives the held `name` away (a person takes it); the hand that held it."""
        hand = self._world.held[name]
        with self._world.filming():
            self._world.put_away(name)
        return hand
