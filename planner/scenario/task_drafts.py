"""Drawing random push-planning tasks: objects on the table and a goal, as scenario YAML.

A draft is what `stacktamp datagen tasks` proposes before checking it
(`planner.scenario.task_generator`): 3-5 upright boxes and cylinders of distinct colours at random,
non-overlapping poses in the part of the table a robot sees and reaches, and a goal
``(on-side A B S)`` of the push-planning domain whose region lies within that reach and
the head camera's view (A, there, would be seen whole) and which A is clearly not in yet.
Everything is drawn from the `rng` it is given and rounded to what the file holds (mm,
mrad, g), so the file says exactly what was checked.
"""

from dataclasses import dataclass

import numpy as np
import yaml
from shapely.geometry import Point

from perception.errors import InputError
from perception.pose import Pose
from perception.primitives import primitive_from_size
from perception.rotations import quat_from_yaw
from perception.scene import Scene, SceneObject, Table
from planner.abstraction.grounding import SIDES, side_region
from planner.scenario.loading import PALETTE

__all__ = ["COLOURS", "ROBOTS", "TABLE", "TaskDraft", "Workspace", "check_object_range",
           "draw_task", "goal_choices"]

TABLE = Table(size_m=(1.2, 1.6, 0.04), top_z_m=0.85, center_xy_m=(0.75, 0.0))
"""The table of every shipped scenario."""

COLOURS = dict(zip(("brown", "red", "yellow", "blue", "green", "purple", "orange"),
                   PALETTE[:7], strict=True))
"""The loader's palette without its grey (the table's hue): colours the robot's
perception tells apart (chromaticity at least 0.077 apart, its threshold is 0.06)."""


@dataclass(frozen=True)
class Workspace:
    """Where a robot's tasks are set: object centres in `centre_x_m` x `centre_y_m`, goal
    regions' centres within `reach_x_m` (robot.scene_world's measured reach, less a
    margin for the hand behind the object) and `reach_y_m`."""

    centre_x_m: tuple[float, float]
    centre_y_m: tuple[float, float]
    reach_x_m: tuple[float, float]
    reach_y_m: tuple[float, float]


ROBOTS = {
    # ARMAR-6 reaches x 0.3-0.9 m with either hand, ARMAR-III x 0.3-0.7 m (robot.scene_world)
    "armar6": Workspace((0.48, 0.75), (-0.28, 0.28), (0.38, 0.82), (-0.38, 0.38)),
    "armar3": Workspace((0.45, 0.64), (-0.25, 0.25), (0.38, 0.64), (-0.32, 0.32)),
}

BOX_XY_M = (0.05, 0.16)
BOX_Z_M = (0.04, 0.12)
CYLINDER_RADIUS_M = (0.03, 0.05)
CYLINDER_HEIGHT_M = (0.06, 0.13)
CYLINDER_SHARE = 0.25
DENSITY_MEDIAN_KG_M3, DENSITY_LOG_SIGMA = 300.0, 0.7
"""The perception's density prior (perception.physics_priors): tasks drawn from what the
robot expects."""
MASS_KG = (0.03, 0.8)
FRICTION = (0.4, 0.8)
MIN_GAP_M = 0.03
"""Least distance between two footprints: room for a hand, and no contact at the start."""
MIN_GOAL_DISTANCE_M = 0.05
"""The goal's target starts at least this far outside its region: no task is done by a
nudge."""
PLACEMENT_TRIES = 60


@dataclass(frozen=True)
class TaskDraft:
    """A proposed task: robot, objects (scenario-file entries) and goal."""

    robot: str
    objects: tuple[dict, ...]
    goal: str

    def scene(self) -> Scene:
        """The objects standing on `TABLE` as the file places them."""
        return Scene(TABLE, tuple(_scene_object(entry) for entry in self.objects))

    def document(self, name: str) -> dict:
        """The scenario file (docs/DESIGN.md §3) of this draft."""
        return {
            "name": name, "robot": self.robot, "seed": 0,
            "table": {"size": list(TABLE.size_m), "top_z": TABLE.top_z_m,
                      "pos": list(TABLE.center_xy_m)},
            "objects": [dict(entry) for entry in self.objects],
            "perception": {"mode": "camera", "noise": "kinect", "support_samples": 100},
            "task": {"domain": "push-planning", "goal": self.goal},
            "planner": {"samples_per_action": 256, "max_replans": 3},
        }

    def yaml_text(self, name: str, header: str) -> str:
        body = yaml.safe_dump(self.document(name), sort_keys=False, default_flow_style=None,
                              width=100)
        return "".join(f"# {line}\n" for line in header.splitlines()) + body


def _scene_object(entry: dict) -> SceneObject:
    primitive = primitive_from_size(entry["shape"], entry["size"])
    quat = quat_from_yaw(entry.get("yaw", 0.0))
    lift = primitive.half_height_m(Pose(np.zeros(3), quat).rotation)
    pose = Pose(np.array([*entry["pos"], TABLE.top_z_m + lift]), quat)
    return SceneObject(entry["name"], primitive, pose, entry["mass"], entry["friction"],
                       rgba=tuple(entry["color"]))


def _round(value: float, digits: int = 3) -> float:
    return round(float(value), digits) + 0.0  # + 0.0: no "-0.0" in a file


def _object_entry(rng: np.random.Generator, colour: str, workspace: Workspace) -> dict:
    """One object at a random pose in the workspace (name, shape, size, pose, physics)."""
    if rng.random() < CYLINDER_SHARE:
        shape = "cylinder"
        size = [_round(rng.uniform(*CYLINDER_RADIUS_M)), _round(rng.uniform(*CYLINDER_HEIGHT_M))]
        yaw = 0.0
    else:
        shape = "box"
        size = [_round(rng.uniform(*BOX_XY_M)), _round(rng.uniform(*BOX_XY_M)),
                _round(rng.uniform(*BOX_Z_M))]
        yaw = _round(rng.uniform(-np.pi / 2, np.pi / 2))
    volume = primitive_from_size(shape, size).volume_m3
    density = DENSITY_MEDIAN_KG_M3 * float(np.exp(rng.normal(0.0, DENSITY_LOG_SIGMA)))
    entry = {
        "name": f"{colour}_{shape}", "shape": shape, "size": size,
        "pos": [_round(rng.uniform(*workspace.centre_x_m)),
                _round(rng.uniform(*workspace.centre_y_m))],
    }
    if shape == "box":
        entry["yaw"] = yaw
    entry |= {"mass": _round(np.clip(density * volume, *MASS_KG)),
              "friction": _round(rng.uniform(*FRICTION), 2),
              "color": [_round(c, 2) for c in COLOURS[colour]]}
    return entry


def _placed(rng: np.random.Generator, colours: list[str], workspace: Workspace
            ) -> tuple[dict, ...] | None:
    """Objects of `colours` placed apart (`MIN_GAP_M`), or None when one found no spot."""
    entries: list[dict] = []
    footprints = []
    for colour in colours:
        for _ in range(PLACEMENT_TRIES):
            entry = _object_entry(rng, colour, workspace)
            footprint = _scene_object(entry).footprint()
            if all(footprint.distance(other) >= MIN_GAP_M for other in footprints):
                entries.append(entry)
                footprints.append(footprint)
                break
        else:
            return None
    return tuple(entries)


def goal_choices(scene: Scene, workspace: Workspace) -> list[tuple[str, str, str]]:
    """Every (target, reference, side) whose region(reference, side) lies on the table with
    its centre in the workspace's reach, whose target's centre is at least
    `MIN_GOAL_DISTANCE_M` outside it, and whose target, centred in it, the head camera
    would see whole (a goal the robot could not see hold is no task for it)."""
    from planner.refinement.refinement_context import RefinementConfig
    from robot.depth_camera import head_camera_over

    camera = head_camera_over(scene.table)
    top = scene.table.top_polygon()
    choices = []
    for reference in scene.objects:
        for side in SIDES:
            region = side_region(reference, side)
            centre = region.centroid
            if not (top.contains(region)
                    and workspace.reach_x_m[0] <= centre.x <= workspace.reach_x_m[1]
                    and workspace.reach_y_m[0] <= centre.y <= workspace.reach_y_m[1]):
                continue
            for target in scene.objects:
                where = Point(*target.pose.position_m[:2])
                if target is reference or region.distance(where) < MIN_GOAL_DISTANCE_M:
                    continue
                there = target.with_pose(Pose(np.array([centre.x, centre.y,
                                                        target.pose.position_m[2]]),
                                              target.pose.quat_wxyz))
                if camera.sees_whole(there, RefinementConfig.view_margin):
                    choices.append((target.name, reference.name, side))
    return choices


def check_object_range(objects: tuple[int, int]) -> None:
    """Refuses object counts a task cannot have: a goal needs two objects, and each object
    its own colour."""
    low, high = objects
    if not 1 <= low <= high <= len(COLOURS) or high < 2:
        raise InputError(f"--objects: found {low}-{high}, expected MIN-MAX with 1 <= MIN <= "
                         f"MAX, 2 <= MAX <= {len(COLOURS)} (a goal names two objects; each "
                         "object has its own colour)")


def draw_task(rng: np.random.Generator, objects: tuple[int, int] = (3, 5)) -> TaskDraft | None:
    """A random task with between `objects[0]` and `objects[1]` objects, or None when the
    draw found no layout or no goal (draw again)."""
    check_object_range(objects)
    low, high = objects
    robot = sorted(ROBOTS)[int(rng.integers(len(ROBOTS)))]
    workspace = ROBOTS[robot]
    count = int(rng.integers(max(low, 2), high + 1))
    colours = [str(c) for c in rng.choice(list(COLOURS), size=count, replace=False)]
    entries = _placed(rng, colours, workspace)
    if entries is None:
        return None
    draft = TaskDraft(robot, entries, "")
    choices = goal_choices(draft.scene(), workspace)
    if not choices:
        return None
    target, reference, side = choices[int(rng.integers(len(choices)))]
    return TaskDraft(robot, entries, f"(on-side {target} {reference} {side})")
