"""The reach map: its round trip through a file, its lookups, and agreement with IK."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from perception.scene import Scene
from planner.scenario.task_drafts import TABLE
from robot.hand_frames import fingers_down_rotation
from robot.ik import IkOptions, arm_solver
from robot.reach_map import (
    REACH_GRID,
    ReachGrid,
    ReachMap,
    build_reach_map,
    load_reach_map,
    push_arms,
)
from robot.scene_world import ik_spec, start_posture, tcp_pose
from robot.skills.push import PUSH

TINY = ReachGrid(x_m=(0.4, 0.6), y_m=(-0.3, -0.2), step_m=0.1, headings=4,
                 heights_above_push_line_m=(0.0,))


@pytest.fixture(scope="module")
def tiny() -> ReachMap:
    return build_reach_map("armar6", TABLE, TINY)


def test_a_map_survives_its_file(tiny: ReachMap, tmp_path: Path) -> None:
    tiny.save(tmp_path / "map.npz")
    again = ReachMap.load(tmp_path / "map.npz")
    assert again.grid == TINY and again.robot == "armar6" and again.table == TABLE
    np.testing.assert_array_equal(again.reachable, tiny.reachable)
    np.testing.assert_allclose(again.heights_m, tiny.heights_m)


def test_an_interrupted_build_resumes_to_the_same_map(tiny: ReachMap, tmp_path: Path) -> None:
    parts = tmp_path / "parts"
    build_reach_map("armar6", TABLE, TINY, parts=parts)
    (first, *rest) = sorted(parts.glob("*.npy"))
    first.unlink()  # as if the build had stopped before that slice
    stamps = {p: p.stat().st_mtime_ns for p in rest}
    resumed = build_reach_map("armar6", TABLE, TINY, parts=parts)
    np.testing.assert_array_equal(resumed.reachable, tiny.reachable)
    assert all(p.stat().st_mtime_ns == stamp for p, stamp in stamps.items())


def test_every_cell_the_map_reaches_is_reached_by_a_fresh_solve(tiny: ReachMap) -> None:
    scene = Scene(TABLE, ())
    xs, ys = TINY.axis(TINY.x_m), TINY.axis(TINY.y_m)
    assert tiny.reachable.any()
    for a, side in enumerate(("left", "right")):
        solver = arm_solver("armar6", side, with_torso=TINY.torso, spec=ik_spec(scene, "armar6"),
                            posture=start_posture(scene, "armar6"),
                            options=IkOptions(max_attempts=6,
                                              limit_margin_rad=PUSH.ik_limit_margin_rad))
        for k, i, j in zip(*np.nonzero(tiny.reachable[a, 0]), strict=True):
            rotation = fingers_down_rotation("armar6", side, 2 * np.pi * k / TINY.headings)
            point = np.array([xs[i], ys[j], tiny.heights_m[0]])
            assert solver.solve({side: tcp_pose(point, rotation)}).success


def test_lookups_wrap_headings_and_refuse_points_off_the_grid(tiny: ReachMap) -> None:
    rng = np.random.default_rng(0)
    points = np.column_stack([rng.uniform(0.35, 0.65, 50), rng.uniform(-0.35, -0.15, 50),
                              np.full(50, tiny.heights_m[0])])
    headings = rng.uniform(-np.pi, np.pi, 50)
    for side in ("left", "right"):
        np.testing.assert_array_equal(tiny.reaches(points, headings, side),
                                      tiny.reaches(points, headings + 2 * np.pi, side))
        far = points + [1.0, 0.0, 0.0]
        assert not tiny.reaches(far, headings, side).any()


def shipped(robot: str) -> ReachMap:
    return load_reach_map(robot, TABLE)


@pytest.mark.parametrize("robot", ["armar6", "armar3"])
def test_the_shipped_maps_are_the_standard_tables(robot: str) -> None:
    reach = shipped(robot)
    assert reach.grid == REACH_GRID and reach.table.top_z_m == TABLE.top_z_m
    assert 0.05 < reach.reachable.mean() < 0.8


@pytest.mark.parametrize("robot", ["armar6", "armar3"])
def test_the_robots_are_mirror_images_in_their_maps(robot: str) -> None:
    """Left hand at (x, y, heading) as the right at (x, -y, -heading): the robots are
    symmetric, and so must their maps be, up to the cells where IK is on the edge."""
    reach = shipped(robot)
    left, right = reach.reachable
    k = np.arange(REACH_GRID.headings)
    mirrored = right[:, (-k) % REACH_GRID.headings, :, ::-1]
    agree = (left == mirrored).mean()
    assert agree > 0.9, agree


def test_a_push_before_a_shoulder_is_that_arms_and_one_past_the_reach_is_none() -> None:
    reach = shipped("armar6")
    z = reach.heights_m[0]
    begin = np.array([[0.45, 0.25, z], [0.45, -0.25, z], [1.0, 0.0, z]])
    arms = push_arms(reach, begin, begin + [0.15, 0.0, 0.0], np.tile([1.0, 0.0], (3, 1)))
    assert arms[0, 0] and arms[1, 1]  # left before the left shoulder, right before the right
    assert not arms[2].any()


def test_cells_where_the_arm_would_touch_the_robots_body_are_not_reached() -> None:
    """Before the hip the IK (which sees only the table) reaches cells where the arm hits
    the body; the map counts only solutions off it. A touching solution is solved again
    from the posture, which changes later warm starts, so a few cells may be gained; many
    more are lost."""
    near = ReachGrid(x_m=(0.15, 0.25), y_m=(-0.1, 0.1), step_m=0.1, headings=4,
                     heights_above_push_line_m=(0.0,))
    body = build_reach_map("armar3", TABLE, near)
    blind = build_reach_map("armar3", TABLE, dataclasses.replace(near, robot_body=False))
    lost = (blind.reachable & ~body.reachable).sum()
    gained = (body.reachable & ~blind.reachable).sum()
    assert lost >= 5 and lost > 5 * gained, (lost, gained)


def test_a_map_built_before_the_body_check_is_not_the_standard_map(tmp_path: Path) -> None:
    """A map file whose grid has no body flag (written before the check) loads as a map
    that did not check it, so it no longer passes for `REACH_GRID` and is built again."""
    grid = REACH_GRID
    shape = (2, 1, grid.headings, len(grid.axis(grid.x_m)), len(grid.axis(grid.y_m)))
    np.savez_compressed(tmp_path / "old.npz", robot="armar6", table=np.array(
        [*TABLE.size_m, TABLE.top_z_m, *TABLE.center_xy_m]), grid=np.array(
        [*grid.x_m, *grid.y_m, grid.step_m, grid.headings, grid.torso]),
        levels=np.array([0.0]), heights_m=np.array([0.9]),
        reachable=np.packbits(np.ones(shape, bool)), shape=np.array(shape))
    old = ReachMap.load(tmp_path / "old.npz")
    assert not old.grid.robot_body and old.grid.torso == grid.torso
    assert old.grid != dataclasses.replace(REACH_GRID, heights_above_push_line_m=(0.0,))
    assert dataclasses.replace(old.grid, robot_body=True) == dataclasses.replace(
        REACH_GRID, heights_above_push_line_m=(0.0,))
