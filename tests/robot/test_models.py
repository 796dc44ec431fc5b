"""Every robot model compiles, steps cleanly, holds a posture, and round-trips through XML."""

import mujoco
import numpy as np
import pytest

from perception.errors import InputError
from robot.models.hands import HAND_GEOMETRY
from robot.models.mjcf_builder import build_robot_spec, model_joint_names, repair_inertia
from robot.models.robot_data import ROBOT_NAMES, load_robot_data


@pytest.fixture(scope="module", params=ROBOT_NAMES)
def robot(request):
    spec = build_robot_spec(request.param)
    return request.param, spec, spec.compile()


def test_unknown_robot_is_input_error():
    with pytest.raises(InputError, match="armar6"):
        build_robot_spec("armar9")


def test_named_elements(robot):
    name, _, model = robot
    for side in ("left", "right"):
        for site in (f"tcp_{side}", f"ft_{side}"):
            model.site(site)
        model.sensor(f"ft_{side}_force")
        model.sensor(f"ft_{side}_torque")
        model.actuator(f"gripper_{side}")
    model.camera("head_depth")
    for joint in model_joint_names(load_robot_data(name)):
        assert model.actuator(joint).trnid[0] == model.joint(joint).id


def test_steps_with_varied_controls_without_warnings(robot):
    _, _, model = robot
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    lo, hi = model.actuator_ctrlrange.T
    limited = model.actuator_ctrllimited.astype(bool)
    for step in range(200):
        if step % 50 == 0:
            data.ctrl[:] = np.where(limited, rng.uniform(lo, hi), rng.uniform(-1, 1, model.nu))
        mujoco.mj_step(model, data)
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))
    assert all(w.number == 0 for w in data.warning), [w.number for w in data.warning]


def test_actuators_hold_a_posture_without_oscillation(robot):
    _, _, model = robot
    data = mujoco.MjData(model)
    index = model.jnt_qposadr[model.actuator_trnid[:, 0]]
    target = np.clip(0.1, *model.actuator_ctrlrange.T)
    target[~model.actuator_ctrllimited.astype(bool)] = 0.1
    data.ctrl[:] = target
    trace = []
    for _ in range(600):
        mujoco.mj_step(model, data)
        trace.append(data.qpos[index] - target)
    trace = np.asarray(trace)
    assert np.abs(trace[-1]).max() < 2e-3  # settled
    assert np.abs(trace[-100:]).max() < 2e-3  # and stays there (no oscillation)
    assert np.abs(data.qvel).max() < 1e-2


def test_wrist_sensor_reads_hand_weight(robot):
    name, _, model = robot
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    palm = model.body(HAND_GEOMETRY[name].palm_link["left"]).id
    weight = model.body_subtreemass[palm] * 9.81
    assert np.linalg.norm(data.sensor("ft_left_force").data) == pytest.approx(weight, rel=1e-6)


def test_gripper_closes(robot):
    _, _, model = robot
    data = mujoco.MjData(model)
    data.ctrl[model.actuator("gripper_left").id] = model.actuator("gripper_left").ctrlrange[1]
    for _ in range(300):
        mujoco.mj_step(model, data)
    a, b = (data.qpos[model.jnt_qposadr[model.joint(f"gripper_left_{s}").id]] for s in "ab")
    assert a == pytest.approx(model.actuator("gripper_left").ctrlrange[1], abs=2e-3)
    assert b == pytest.approx(a, abs=1e-3)


def test_export_round_trip(robot, tmp_path):
    _, spec, model = robot
    path = tmp_path / "robot.xml"
    path.write_text(spec.to_xml())
    reloaded = mujoco.MjModel.from_xml_path(str(path))
    names = [model.joint(j).name for j in range(model.njnt)]
    assert [reloaded.joint(j).name for j in range(reloaded.njnt)] == names
    assert reloaded.nu == model.nu and reloaded.nsensor == model.nsensor


def test_repaired_inertia_is_valid():
    bad = np.array(
        [[0.042, 0.0002, 0.00015], [0.0002, 0.00037, -0.0129], [0.00015, -0.0129, 0.0389]]
    )
    fixed = repair_inertia(bad)
    values = np.linalg.eigvalsh(fixed)
    assert values.min() > 0 and values.max() <= values.sum() - values.max()
