"""A precomputed map of where each hand reaches fingers down over the table (issue 18 item 2).

    reach = load_reach_map("armar6", scene.table)
    reach.reaches(points_m, headings_rad, side="left")     # (N,) bool
    push_arms(reach, begin_m, end_m, directions)            # (N, 2) bool, one column per arm

The map holds, for each arm, TCP height, hand heading and cell of an x-y grid in front of
the robot, whether IK (the push skill's solver, `robot.ik.arm_solver`: the arm with the
torso, its joint-limit margin, the table as an obstacle) reaches a fingers-down hand there
with the arm off the robot's own body (`robot.skills.self_clearance`). Built
once per robot and table (`build_reach_map`: a warm-started sweep, about 20 ms per cell),
looked up in microseconds: refinement judges all N = 256 candidates of an action with it
before any effect is predicted. It is a necessary condition sampled on a grid, not the
robot's plan: the push skill still plans the whole motion, and whether the arm would sweep
another object, for the candidate it executes (`planner.execution.robot_push_plan`).

Maps of the standard table (1.2 x 1.6 m, top 0.85 m, centre (0.75, 0)) ship in
`robot/models/reach/` and serve any table whose top is at that height; a map for a table
at another height is built at first use (`stacktamp datagen reach-map` builds it ahead)
and kept in the cache folder (`STACKTAMP_CACHE`, default `~/.cache/stacktamp`).
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from perception.atomic_files import atomic_path
from perception.scene import Scene, Table
from robot.models.robot_data import SIDES, RobotName, Side

__all__ = ["REACH_GRID", "ReachGrid", "ReachMap", "build_reach_map", "cached_path",
           "load_reach_map", "parts_path", "push_arms", "push_points_m", "reach_map_stored"]

SHIPPED_FOLDER = Path(__file__).parent / "models" / "reach"


@dataclass(frozen=True)
class ReachGrid:
    """Where the map is sampled: a grid of TCP positions in the robot's frame (it stands at
    the origin facing +x), hand headings and heights above the table top."""

    x_m: tuple[float, float] = (0.10, 1.10)
    y_m: tuple[float, float] = (-0.90, 0.90)
    step_m: float = 0.05
    headings: int = 12
    """Hand headings 2 pi k / headings: a query takes the nearest (within 15 degrees)."""
    heights_above_push_line_m: tuple[float, ...] = (0.0, 0.12)
    """TCP heights above the push line of an object on the table (the push skill's
    `push_tcp_height_m` over the top): the push itself, and its pre-pose (`PUSH.pre_height_m`)."""
    torso: bool = True
    """Whether the IK moves the torso with the arm, as the push skill does (`PUSH.use_torso`)."""
    robot_body: bool = True
    """Whether a solution that drives the arm into the robot's own body counts as not
    reached, as the push skill's plans do (`robot.skills.self_clearance`); maps built
    before it was checked load with False, so they no longer pass for `REACH_GRID`."""

    def axis(self, bounds: tuple[float, float]) -> np.ndarray:
        count = int(round((bounds[1] - bounds[0]) / self.step_m)) + 1
        return bounds[0] + self.step_m * np.arange(count)


REACH_GRID = ReachGrid()


@dataclass(frozen=True, eq=False)
class ReachMap:
    """Where each arm of `robot` reaches fingers down, over `grid`, for `table`."""

    robot: RobotName
    table: Table
    grid: ReachGrid
    heights_m: np.ndarray
    """Absolute TCP heights of the levels, shape (Z,)."""
    reachable: np.ndarray
    """Shape (arms, Z, headings, X, Y) bool, arms in `SIDES` order."""

    @property
    def x_m(self) -> np.ndarray:
        return self.grid.axis(self.grid.x_m)

    @property
    def y_m(self) -> np.ndarray:
        return self.grid.axis(self.grid.y_m)

    def reaches(self, points_m: np.ndarray, headings_rad: np.ndarray, side: Side) -> np.ndarray:
        """Whether the `side` hand reaches each TCP point, shape (N, 3), at its heading,
        shape (N,): the nearest cell, level and heading; a point off the grid is not."""
        points = np.asarray(points_m, dtype=float).reshape(-1, 3)
        grid = self.grid
        ix = np.rint((points[:, 0] - grid.x_m[0]) / grid.step_m).astype(int)
        iy = np.rint((points[:, 1] - grid.y_m[0]) / grid.step_m).astype(int)
        on_grid = (ix >= 0) & (ix < len(self.x_m)) & (iy >= 0) & (iy < len(self.y_m))
        iz = np.abs(points[:, 2][:, None] - self.heights_m[None]).argmin(axis=1)
        step_rad = 2 * np.pi / grid.headings
        ih = np.rint(np.asarray(headings_rad, dtype=float).reshape(-1) / step_rad).astype(int)
        ih %= grid.headings
        found = self.reachable[SIDES.index(side), iz, ih, np.clip(ix, 0, len(self.x_m) - 1),
                               np.clip(iy, 0, len(self.y_m) - 1)]
        return on_grid & found

    def save(self, path: Path) -> None:
        """Writes the map atomically (a partial file never takes the name)."""
        grid = self.grid
        _write_atomically(path, lambda f: np.savez_compressed(
            f, robot=self.robot, table=_table_vector(self.table),
            grid=np.array([*grid.x_m, *grid.y_m, grid.step_m, grid.headings, grid.torso,
                           grid.robot_body]),
            levels=np.array(grid.heights_above_push_line_m), heights_m=self.heights_m,
            reachable=np.packbits(self.reachable), shape=np.array(self.reachable.shape)))

    @classmethod
    def load(cls, path: Path) -> ReachMap:
        with np.load(path) as saved:
            x0, x1, y0, y1, step, headings, *flags = saved["grid"]
            flags = [bool(f) for f in flags] + [False] * (2 - len(flags))
            grid = ReachGrid((float(x0), float(x1)), (float(y0), float(y1)), float(step),
                             int(headings), tuple(float(h) for h in saved["levels"]),
                             flags[0], flags[1])
            shape = tuple(int(n) for n in saved["shape"])
            reachable = np.unpackbits(saved["reachable"])[:int(np.prod(shape))].reshape(shape)
            t = saved["table"]
            table = Table((float(t[0]), float(t[1]), float(t[2])), float(t[3]),
                          (float(t[4]), float(t[5])))
            return cls(str(saved["robot"]), table, grid, saved["heights_m"].copy(),
                       reachable.astype(bool))


def _table_vector(table: Table) -> np.ndarray:
    return np.array([*table.size_m, table.top_z_m, *table.center_xy_m], dtype=float)


def _same_height(a: Table, b: Table) -> bool:
    """Whether a map built for table `a` serves table `b`: the hands' heights are what
    the map is about; the table's extent matters only where a forearm would dip below its
    top, which the robot's own plan of the chosen push checks."""
    return abs(a.top_z_m - b.top_z_m) <= 5e-3


def _heights_m(robot: RobotName, table: Table, grid: ReachGrid) -> np.ndarray:
    from robot.skills.push import push_tcp_height_m

    return table.top_z_m + push_tcp_height_m(robot) + np.array(grid.heights_above_push_line_m)


def _sweep(solver, rotation: np.ndarray, xs: np.ndarray, ys: np.ndarray,
           z: float, side: Side, clear: Callable[[dict[str, float]], bool]) -> np.ndarray:
    """One level and heading: a serpentine sweep over the grid, each solve warm-started
    from the last success and, when that fails or touches the robot's own body (`clear`
    of the solved joints), started again from the posture."""
    from robot.scene_world import tcp_pose

    mask = np.zeros((len(xs), len(ys)), dtype=bool)
    previous = None

    def reached(result) -> bool:
        return result.success and clear(dict(zip(solver.active, solver.active_q(result.q),
                                                 strict=True)))

    for i, x in enumerate(xs):
        for j in (range(len(ys)) if i % 2 == 0 else range(len(ys) - 1, -1, -1)):
            target = {side: tcp_pose(np.array([x, ys[j], z]), rotation)}
            result = solver.solve(target, previous)
            ok = reached(result)
            if not ok and previous is not None:
                result = solver.solve(target, None)
                ok = reached(result)
            mask[i, j] = ok
            if ok:
                previous = solver.active_q(result.q)
    return mask


def _self_clearances(robot: RobotName, table: Table
                     ) -> dict[Side, Callable[[dict[str, float]], bool]]:
    """For each arm: whether a configuration of it (joint name -> value, the rest in the
    start posture) keeps it off the robot's own body, its fingers closed as a push closes
    them (`robot.skills.self_clearance`); one robot world for both."""
    from robot.scene_world import RobotHandles, build_robot_world, new_robot_data
    from robot.skills.push import PUSH
    from robot.skills.self_clearance import SelfClearance

    world = build_robot_world(Scene(table, ()), robot)
    data = new_robot_data(world)
    handles = RobotHandles.from_model(world.model, robot)

    def clear(side: Side) -> Callable[[dict[str, float]], bool]:
        clearance = SelfClearance(world.model, handles, side, PUSH.gripper_closed_m)
        return lambda pose: clearance.first_contact(data, [pose]) is None

    return {side: clear(side) for side in SIDES}


def build_reach_map(robot: RobotName, table: Table, grid: ReachGrid = REACH_GRID,
                    on_slice: Callable[[int, int], None] | None = None,
                    parts: Path | None = None) -> ReachMap:
    """Samples the map with the push skill's IK (`on_slice(done, total)` after each of the
    arms x headings x levels slices). Deterministic: each slice's solver is made alike.
    With `parts`, each slice is also written there atomically as it is done, and slices
    found there are not computed again (an interrupted build resumes)."""
    from robot.hand_frames import fingers_down_rotation
    from robot.ik import IkOptions, arm_solver
    from robot.scene_world import ik_spec, start_posture
    from robot.skills.push import PUSH

    scene = Scene(table, ())
    spec, posture = ik_spec(scene, robot), start_posture(scene, robot)
    options = IkOptions(max_attempts=1, limit_margin_rad=PUSH.ik_limit_margin_rad)
    heights = _heights_m(robot, table, grid)
    xs, ys = grid.axis(grid.x_m), grid.axis(grid.y_m)
    reachable = np.zeros((len(SIDES), len(heights), grid.headings, len(xs), len(ys)), bool)
    total = reachable.shape[0] * reachable.shape[1] * reachable.shape[2]
    done = 0
    clearances = _self_clearances(robot, table) if grid.robot_body else \
        dict.fromkeys(SIDES, lambda _: True)
    for a, side in enumerate(SIDES):
        for k in range(grid.headings):
            rotation = fingers_down_rotation(robot, side, 2 * np.pi * k / grid.headings)
            for level, z in enumerate(heights):
                # slices of a build without the body check are not this build's
                body = "-body" if grid.robot_body else ""
                part = None if parts is None else parts / f"{side}-{k:02d}-{level}{body}.npy"
                if part is not None and part.exists():
                    reachable[a, level, k] = np.load(part)
                else:
                    # a fresh solver per slice: the same slice gives the same answer resumed
                    solver = arm_solver(robot, side, with_torso=grid.torso, spec=spec,
                                        posture=posture, options=options)
                    reachable[a, level, k] = _sweep(solver, rotation, xs, ys, float(z), side,
                                                     clearances[side])
                    if part is not None:
                        _write_atomically(part, lambda f, m=reachable[a, level, k]:
                                          np.save(f, m))
                done += 1
                if on_slice is not None:
                    on_slice(done, total)
    return ReachMap(robot, table, grid, heights, reachable)


def _write_atomically(path: Path, write: Callable) -> None:
    """`write(file)` into a temporary file beside `path`, renamed to it when complete."""
    with atomic_path(path) as temporary, temporary.open("wb") as f:
        write(f)


def cache_folder() -> Path:
    return Path(os.environ.get("STACKTAMP_CACHE", Path.home() / ".cache" / "stacktamp"))


def parts_path(target: Path) -> Path:
    """Where the slices of the map to be written at `target` wait while it is built."""
    return target.with_name(target.name + ".parts")


def cached_path(robot: RobotName, table: Table) -> Path:
    return cache_folder() / "reach" / f"{robot}-top-{table.top_z_m:.3f}.npz"


def _stored(robot: RobotName, table: Table) -> ReachMap | None:
    for path in (SHIPPED_FOLDER / f"{robot}.npz", cached_path(robot, table)):
        if path.exists():
            found = ReachMap.load(path)
            if found.robot == robot and _same_height(found.table, table) and \
                    found.grid == REACH_GRID:
                return found
    return None


def reach_map_stored(robot: RobotName, table: Table) -> bool:
    """Whether `load_reach_map` finds a map (shipped or cached) without building one."""
    return _stored(robot, table) is not None


def load_reach_map(robot: RobotName, table: Table,
                   on_slice: Callable[[int, int], None] | None = None) -> ReachMap:
    """The map of `robot` for a table at the height of `table`: the shipped one for the
    standard table's height, else the cached one, else built now (minutes; `on_slice`
    reports progress) and cached."""
    found = _stored(robot, table)
    if found is not None:
        return found
    target = cached_path(robot, table)
    parts = parts_path(target)
    built = build_reach_map(robot, table, REACH_GRID, on_slice, parts=parts)
    built.save(target)
    shutil.rmtree(parts, ignore_errors=True)
    return built


def push_points_m(begin_m: np.ndarray, end_m: np.ndarray, pre_height_m: float) -> np.ndarray:
    """The TCP points of straight pushes that the hand must reach, shape (N, 4, 3): the
    pre-pose above the start, the start, the middle and the end."""
    begin, end = (np.asarray(p, dtype=float).reshape(-1, 3) for p in (begin_m, end_m))
    pre = begin + np.array([0.0, 0.0, pre_height_m])
    return np.stack([pre, begin, (begin + end) / 2, end], axis=1)


def push_arms(reach: ReachMap, begin_m: np.ndarray, end_m: np.ndarray,
              directions: np.ndarray) -> np.ndarray:
    """Which arm can follow each straight TCP push from `begin_m` to `end_m` (N, 3) along
    `directions` (N, 2+) at one of the push skill's hand yaws: every point of
    `push_points_m` reached at that yaw, shape (N, arms) bool."""
    from robot.skills.push import PUSH

    points = push_points_m(begin_m, end_m, PUSH.pre_height_m)
    n, k = points.shape[:2]
    d = np.asarray(directions, dtype=float).reshape(n, -1)
    heading = np.arctan2(d[:, 1], d[:, 0])
    arms = np.zeros((n, len(SIDES)), dtype=bool)
    for yaw in np.linspace(-np.pi / 2, np.pi / 2, PUSH.yaw_samples):
        headings = np.repeat(heading + yaw, k)
        for a, side in enumerate(SIDES):
            arms[:, a] |= reach.reaches(points.reshape(-1, 3), headings, side).reshape(n, k).all(1)
    return arms
