"""The arm's contacts with the robot's own body: what MuJoCo would collide, and nothing else."""

import mujoco
import numpy as np
import pytest

from perception.scene import Scene
from robot.models.robot_data import load_robot_data
from robot.scene_world import RobotHandles, build_robot_world, new_robot_data
from robot.skills.motion import robot_geom_ids
from robot.skills.self_clearance import SelfClearance, arm_geoms
from tests.robot.scenes import TABLE, TABLE_TOP_Z_M, box


def _world(robot: str):
    scene = Scene(TABLE, (box("cube", (0.08, 0.08, 0.08), 0.7, 0.3, TABLE_TOP_Z_M),))
    world = build_robot_world(scene, robot)
    return world, new_robot_data(world), RobotHandles.from_model(world.model, robot)


def _mujoco_self_contact(model: mujoco.MjModel, data: mujoco.MjData, moving: set[int],
                         body: set[int]) -> bool:
    """Whether MuJoCo's own collision detection finds a contact between the moving arm's
    geoms and the rest of the robot at `data`'s configuration."""
    mujoco.mj_forward(model, data)
    return any((c.geom1 in moving and c.geom2 in body) or (c.geom2 in moving and c.geom1 in body)
               for c in data.contact[:data.ncon])


@pytest.mark.parametrize("robot", ["armar6", "armar3"])
def test_the_start_posture_keeps_both_arms_off_the_body(robot) -> None:
    world, data, handles = _world(robot)
    for arm in ("left", "right"):
        clearance = SelfClearance(world.model, handles, arm, gripper_closing_m=0.05)
        assert clearance.pairs  # the forearm and hand may touch the body
        assert clearance.first_contact(data, [{}]) is None


def test_the_fingers_are_checked_closed_within_their_range() -> None:
    world, _, handles = _world("armar3")
    model = world.model
    clearance = SelfClearance(model, handles, "right", gripper_closing_m=10.0)
    assert len(clearance.fingers) == 2
    for address, travel in clearance.fingers.items():
        joint = next(j for j in range(model.njnt) if model.jnt_qposadr[j] == address)
        assert travel == pytest.approx(model.jnt_range[joint][1])


def test_contacts_agree_with_mujocos_collision_detection() -> None:
    """Over random configurations of ARMAR-III's right arm (some drive the hand into the
    hip or the other arm), the check finds a contact exactly where MuJoCo's collision
    does. (ARMAR-6's arm, hung farther from its torso, touches it in none of 400.)"""
    robot = "armar3"
    world, data, handles = _world(robot)
    model = world.model
    arm = "right"
    joints = load_robot_data(robot).arm_joints(arm)
    moving = set(arm_geoms(model, handles, arm).tolist())
    body = robot_geom_ids(model, handles) - moving
    clearance = SelfClearance(model, handles, arm)
    rng = np.random.default_rng(0)
    agree, touching = 0, 0
    trials = 400
    for _ in range(trials):
        pose = {name: float(rng.uniform(*model.jnt_range[model.joint(name).id]))
                for name in joints}
        predicted = clearance.first_contact(data, [pose]) is not None
        probe = mujoco.MjData(model)
        probe.qpos[:] = data.qpos
        for name, value in pose.items():
            probe.qpos[model.joint(name).qposadr[0]] = value
        truth = _mujoco_self_contact(model, probe, moving, body)
        agree += predicted == truth
        touching += truth
    assert touching >= 10  # the sample does reach into the body
    assert agree >= trials - 2  # distance and contact may differ at exactly touching
