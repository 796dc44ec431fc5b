"""IK reaches FK targets, fails cleanly on unreachable ones, and respects limits."""

import numpy as np
import pytest

from robot.ik import IkResult, arm_solver, bimanual_solver, sample_reachable_targets
from robot.models.robot_data import ROBOT_NAMES
from tests.robot.pinocchio_kinematics import robot_kinematics


@pytest.mark.parametrize("name", ROBOT_NAMES)
@pytest.mark.parametrize("side", ["left", "right"])
def test_single_arm_reaches_fk_targets(name, side):
    solver = arm_solver(name, side)
    targets = sample_reachable_targets(solver, 10, seed=5)
    results = [solver.solve(t) for t in targets]
    assert sum(r.success for r in results) >= 9
    kin = robot_kinematics(name)
    for target, result in zip(targets, results, strict=True):
        if result.success:  # FK of the returned q (Pinocchio) hits the target
            q = result.q[kin.qpos_indices(solver.full_model)]
            assert np.all(kin.distance_to_limits(q) > -1e-6)
            np.testing.assert_allclose(kin.tcp_pose(q, side)[:3, 3], target[side][:3, 3], atol=2e-3)


def test_bimanual_reaches_fk_targets():
    solver = bimanual_solver("armar6")
    targets = sample_reachable_targets(solver, 5, seed=2)
    assert sum(solver.solve(t).success for t in targets) >= 4


def test_unreachable_target_gives_failure_result():
    solver = arm_solver("armar3", "left")
    target = np.eye(4)
    target[:3, 3] = [3.0, 0.0, 1.0]
    result = solver.solve({"left": target})
    assert isinstance(result, IkResult)
    assert not result.success and result.position_error_m > 1.0
    assert not result.q.flags.writeable


def test_unknown_side_is_rejected():
    with pytest.raises(ValueError):
        arm_solver("armar6", "middle")


def test_stopping_a_stalled_attempt_changes_no_outcome():
    """An attempt stuck where the tolerances do not hold stops early; every solve, reachable
    or not, ends as it does when attempts run to `max_iterations`."""
    fewer = sum(_solves_stopped_early(name) for name in ROBOT_NAMES)
    assert fewer > 0


def _solves_stopped_early(name: str) -> int:
    from robot.ik import IkOptions

    stopping = arm_solver(name, "left", options=IkOptions(max_attempts=3))
    running = arm_solver(name, "left", options=IkOptions(max_attempts=3, stall_step_rad=-1.0))
    far = np.eye(4)
    far[:3, 3] = [3.0, 0.0, 1.0]
    targets = [*sample_reachable_targets(stopping, 6, seed=3), {"left": far}]
    starts = np.random.default_rng(1).uniform(stopping._lower, stopping._upper, (3, len(
        stopping.active)))
    fewer = 0
    for target in targets:
        for start in [None, *starts]:
            quick, full = stopping.solve(target, start), running.solve(target, start)
            assert quick.success == full.success
            if quick.success:
                np.testing.assert_array_equal(quick.q, full.q)
            fewer += quick.iterations < full.iterations
    return fewer


def test_the_push_skills_ik_limits_keep_nearly_every_solve_in_fewer_iterations():
    """The push skill's IK attempts stop at `PushOptions.ik_max_iterations` or a step under
    `ik_stall_step_rad`: random reachable targets from random starts are solved as with the
    solver's defaults (nearly always), in fewer iterations."""
    from dataclasses import replace

    from robot.ik import IkOptions
    from robot.skills.push import PUSH, push_ik_options

    limited = push_ik_options(PUSH)
    defaults = replace(limited, max_iterations=IkOptions().max_iterations,
                       stall_step_rad=IkOptions().stall_step_rad)
    same = total = iterations_limited = iterations_default = 0
    for name in ROBOT_NAMES:
        fast = arm_solver(name, "right", options=limited)
        slow = arm_solver(name, "right", options=defaults)
        starts = np.random.default_rng(7).uniform(fast._lower, fast._upper, (4, len(fast.active)))
        for target in sample_reachable_targets(fast, 6, seed=8):
            for start in starts:
                quick, full = fast.solve(target, start), slow.solve(target, start)
                same += quick.success == full.success
                total += 1
                iterations_limited += quick.iterations
                iterations_default += full.iterations
    assert same >= 0.9 * total, (same, total)
    assert iterations_limited < 0.8 * iterations_default, (iterations_limited, iterations_default)
