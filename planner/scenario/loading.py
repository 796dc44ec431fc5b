"""Loading and validating scenario files (docs/DESIGN.md §3) into a `Scenario`."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydantic import ValidationError

from perception.errors import InputError
from perception.pose import Pose
from perception.primitives import primitive_from_size
from perception.rotations import quat_from_yaw, rotation_from_quat
from perception.scene import DEFAULT_FRICTION, TABLE, Scene, SceneObject, Table
from planner.scenario.place_regions import PlaceRegion, default_place_regions, in_place_region
from planner.scenario.scenario_bounds import (
    check_com_offset,
    check_height,
    check_size,
    check_table,
    unit_quat,
)
from planner.scenario.scenario_schema import ObjectFile, ScenarioFile
from planner.scenario.schema_errors import describe_validation_error
from planner.scenario.yaml_source import YamlSource, read_yaml

REPOSITORY = Path(__file__).resolve().parents[2]
DOMAINS_DIR = REPOSITORY / "domains"
SCENARIOS_DIR = REPOSITORY / "scenarios"
DEFAULT_SCENARIO = SCENARIOS_DIR / "default.yaml"

SIDES = ("front", "behind", "left", "right")
HANDS = ("left", "right")
OVERLAP_TOLERANCE_M = 0.002
"""Penetration at the start that is accepted (hand-computed stack heights round)."""

PALETTE = (
    (0.55, 0.35, 0.20, 1.0), (0.80, 0.15, 0.12, 1.0), (0.95, 0.80, 0.15, 1.0),
    (0.15, 0.40, 0.75, 1.0), (0.25, 0.60, 0.30, 1.0), (0.55, 0.30, 0.60, 1.0),
    (0.95, 0.55, 0.15, 1.0), (0.45, 0.45, 0.45, 1.0),
)

@dataclass(frozen=True)
class CameraPose:
    eye_m: tuple[float, float, float]
    target_m: tuple[float, float, float]
    fovy_deg: float


@dataclass(frozen=True)
class PerceptionConfig:
    mode: str
    noise: str
    support_samples: int
    camera: CameraPose | None = None
    """The scenario's free depth-camera pose, if it gives one."""


DEFAULT_DOMAIN = "push-planning"
CLEAR_TABLE_DOMAIN = "robot-actions"


@dataclass(frozen=True)
class TaskConfig:
    domain_path: Path
    goal: str | None
    """PDDL goal formula over scene objects, or None when `problem_path` is given or the
    task is to clear the table."""
    problem_path: Path | None
    clear_table: bool = False
    """Take every object off the table, in the safe order (thesis §5.1.1)."""
    place_regions: tuple[PlaceRegion, ...] = ()
    """clear_table: where the robot puts down what it lifts (`planner.scenario.place_regions`)."""


@dataclass(frozen=True)
class PlannerConfig:
    samples_per_action: int
    max_replans: int


@dataclass(frozen=True)
class Scenario:
    name: str
    robot: str
    seed: int
    scene: Scene
    perception: PerceptionConfig
    task: TaskConfig | None
    planner: PlannerConfig
    source_path: Path
    default_coloured: tuple[str, ...] = ()
    """Objects the file gave no colour; each got a distinct one from `PALETTE`."""


def available_domains() -> list[str]:
    return sorted(path.stem for path in DOMAINS_DIR.glob("*.pddl"))


def _object_pose(index: int, item: ObjectFile, table: Table, source: YamlSource) -> Pose:
    here = ("objects", index)
    if item.yaw is not None and item.quat is not None:
        raise source.error((*here, "yaw"), "found both yaw and quat, expected one of them")
    if item.quat is not None:
        quat = unit_quat(index, item, source)
    else:
        quat = quat_from_yaw(item.yaw or 0.0)
    if len(item.pos) == 3:
        check_height(index, item.pos[2], table.top_z_m, source)
        position = np.asarray(item.pos)
    else:
        primitive = primitive_from_size(item.shape, item.size)
        lift = primitive.half_height_m(rotation_from_quat(quat))
        position = np.array([item.pos[0], item.pos[1], table.top_z_m + lift])
    if not np.isfinite(position).all():
        raise source.error((*here, "pos"), f"found {item.pos}, expected finite numbers")
    return Pose(position, quat)


def _scene_object(index: int, item: ObjectFile, table: Table, source: YamlSource) -> SceneObject:
    check_size(index, item, source)
    primitive = primitive_from_size(item.shape, item.size)
    check_com_offset(index, item, np.asarray(primitive.bounding_size_m) / 2, source)
    return SceneObject(
        name=item.name,
        primitive=primitive,
        pose=_object_pose(index, item, table, source),
        mass_kg=item.mass,
        friction=item.friction if item.friction is not None else DEFAULT_FRICTION,
        com_offset_m=tuple(item.com_offset),
        rgba=tuple(item.color) + (1.0,) * (4 - len(item.color)) if item.color
        else PALETTE[index % len(PALETTE)],  # replaced by a distinct one: _default_colours
    )


def _default_colours(objects: tuple[SceneObject, ...], parsed: ScenarioFile
                     ) -> tuple[tuple[SceneObject, ...], tuple[str, ...]]:
    """Objects without a colour get the first palette colour no other object has (the
    robot tells objects apart by colour), cycling when the palette runs out; and their
    names."""
    import dataclasses

    from perception.identity import chromaticity

    used = [obj.rgba for obj, item in zip(objects, parsed.objects, strict=True) if item.color]
    named, result = [], []
    for obj, item in zip(objects, parsed.objects, strict=True):
        if not item.color:
            free = [c for c in PALETTE if all(
                np.linalg.norm(chromaticity(c[:3]) - chromaticity(u[:3])) > 0.06 for u in used)]
            colour = free[0] if free else PALETTE[len(named) % len(PALETTE)]
            obj = dataclasses.replace(obj, rgba=colour)
            used.append(colour)
            named.append(obj.name)
        result.append(obj)
    return tuple(result), tuple(named)


def _check_names(parsed: ScenarioFile, source: YamlSource) -> None:
    seen: dict[str, int] = {}
    for index, item in enumerate(parsed.objects):
        if item.name.lower() == TABLE:
            raise source.error(("objects", index, "name"),
                               "found 'table', a reserved name; expected another name")
        if item.name.lower() in seen:
            raise source.error(
                ("objects", index, "name"),
                f"found {item.name!r}, which objects[{seen[item.name.lower()]}] already uses; "
                "expected unique object names",
            )
        seen[item.name.lower()] = index


def _check_on_table(scene: Scene, source: YamlSource) -> None:
    table = scene.table
    (cx, cy), (sx, sy, _) = table.center_xy_m, table.size_m
    for index, obj in enumerate(scene.objects):
        x, y = obj.pose.position_m[:2]
        if abs(x - cx) > sx / 2 or abs(y - cy) > sy / 2:
            raise source.error(
                ("objects", index, "pos"),
                f"found {obj.name!r} centred at x={x:.3f}, y={y:.3f}, off the table; expected "
                f"x in [{cx - sx / 2:.3f}, {cx + sx / 2:.3f}] and y in "
                f"[{cy - sy / 2:.3f}, {cy + sy / 2:.3f}] (table.pos, table.size)",
            )
        if obj.bottom_z_m < table.top_z_m - OVERLAP_TOLERANCE_M:
            raise source.error(
                ("objects", index, "pos"),
                f"found {obj.name!r} reaching {1000 * (table.top_z_m - obj.bottom_z_m):.0f} mm "
                f"below the table top (z = {table.top_z_m}); expected it on or above the table",
            )


def _check_overlaps(scene: Scene, source: YamlSource) -> None:
    """Objects must not interpenetrate as placed; MuJoCo's collision detection decides."""
    from robot.world import build_world  # the world builder is the one collision model we trust

    world = build_world(scene)
    data = world.new_data()
    index_of = {name: i for i, name in enumerate(scene.names)}
    for contact in data.contact[: data.ncon]:
        if contact.dist >= -OVERLAP_TOLERANCE_M:
            continue
        bodies = [world.model.body(world.model.geom_bodyid[g]).name for g in contact.geom]
        if all(body in index_of for body in bodies):
            first, second = sorted(bodies, key=index_of.__getitem__)
            raise source.error(
                ("objects", index_of[second], "pos"),
                f"found {second!r} overlapping {first!r} (objects[{index_of[first]}]) by "
                f"{-1000 * contact.dist:.0f} mm at the start; expected objects placed apart "
                "(give pos as [x, y, z] to stack them)",
            )


def _is_file(path: Path) -> bool:
    """Whether `path` is a file; a name the OS cannot look up (too long) is none."""
    try:
        return path.is_file()
    except OSError:
        return False


def _domain_path(domain: str, source: YamlSource) -> Path:
    candidates = [DOMAINS_DIR / f"{domain}.pddl", DOMAINS_DIR / domain,
                  source.path.parent / domain, Path(domain)]
    for candidate in candidates:
        if _is_file(candidate):
            return candidate
    raise source.error(
        ("task", "domain"),
        f"found {domain!r}, expected a domain in domains/ ({', '.join(available_domains())}) "
        "or a path to a PDDL domain file",
    )


def _task(parsed: ScenarioFile, scene: Scene, source: YamlSource) -> TaskConfig | None:
    if parsed.task is None:
        return None
    task = parsed.task
    if task.clear_table:
        if task.goal is not None or task.problem is not None:
            raise source.error(("task",), "clear_table: true takes no goal or problem (the "
                               "goal is the table cleared)")
        domain_path = _domain_path(task.domain or CLEAR_TABLE_DOMAIN, source)
        from planner.pddl.domain import Domain

        try:
            predicates = Domain.from_file(domain_path).predicates
        except InputError as error:
            raise source.error(("task", "domain"), f"cannot read PDDL domain {domain_path}: "
                               f"{error}") from None
        if "lifted" not in predicates:
            raise source.error(("task", "domain"), f"clear_table needs a domain with the "
                               f"predicate lifted (as {CLEAR_TABLE_DOMAIN}); "
                               f"{domain_path.name} has none")
        return TaskConfig(domain_path=domain_path, goal=None, problem_path=None,
                          clear_table=True, place_regions=_place_regions(task, scene, source))
    if task.place_regions is not None:
        raise source.error(("task", "place_regions"), "found place regions for a task that "
                           "is not clear_table; expected them only with clear_table: true")
    if (task.goal is None) == (task.problem is None):
        raise source.error(("task",), "expected exactly one of goal (a PDDL formula), "
                           "problem (a path to a PDDL problem file) and clear_table: true")
    domain_path = _domain_path(task.domain or DEFAULT_DOMAIN, source)
    problem_path = None
    if task.problem is not None:
        problem_path = (source.path.parent / task.problem)
        if not _is_file(problem_path):
            raise source.error(("task", "problem"), f"found {task.problem!r}: file not found "
                               f"(looked at {problem_path})")
    if task.goal is not None:
        from planner.scenario.goal_check import check_goal  # unified-planning: 1 s to import

        check_goal(task.goal, domain_path, scene, source, SIDES, HANDS)
    return TaskConfig(domain_path=domain_path, goal=task.goal, problem_path=problem_path)


def _place_regions(task, scene: Scene, source: YamlSource) -> tuple[PlaceRegion, ...]:
    """The task's place regions (default: `default_place_regions`), each on the table and
    free of objects at the start."""
    given = task.place_regions is not None
    regions = (tuple(PlaceRegion(tuple(r.center), tuple(r.size)) for r in task.place_regions)
               if given else default_place_regions(scene.table))
    where = ("task", "place_regions")
    if not regions:
        raise source.error(("table", "size"), "found a table too small for the default "
                           "place regions of clear_table; expected task.place_regions")
    top = scene.table.top_polygon()
    for index, region in enumerate(regions):
        key = (*where, index) if given else where
        name = f"place region {index}" + ("" if given else " (the default)")
        if not top.contains(region.polygon()):
            raise source.error(key, f"found {name} at {region.to_json()} reaching off the "
                               "table; expected it on the table top")
        for k, obj in enumerate(scene.objects):
            if in_place_region(obj, (region,)):
                raise source.error(("objects", k, "pos"), f"found {obj.name!r} in {name} "
                                   f"{region.to_json()}; expected the place regions free at "
                                   "the start (move the object or give task.place_regions)")
    return regions


def _perception(parsed: ScenarioFile, source: YamlSource) -> PerceptionConfig:
    p = parsed.perception
    camera = None
    if p.camera is not None:
        eye, target = np.asarray(p.camera.eye), np.asarray(p.camera.target)
        if np.linalg.norm(target - eye) < 1e-3:
            raise source.error(("perception", "camera", "target"),
                               f"found {p.camera.target}, the same point as eye; expected a "
                               "point the camera looks at")
        camera = CameraPose(tuple(p.camera.eye), tuple(p.camera.target), p.camera.fovy)
    return PerceptionConfig(mode=p.mode, noise=p.noise, support_samples=p.support_samples,
                            camera=camera)


def load_scenario(path: str | Path) -> Scenario:
    """Reads, validates and builds a scenario; every problem is an InputError naming the key."""
    path = Path(path)
    if not path.exists():
        shipped = [candidate for candidate in (SCENARIOS_DIR / path.name,
                                               SCENARIOS_DIR / f"{path.name}.yaml")
                   if candidate.is_file()]
        if shipped:
            raise InputError(f"{path}: file not found; the shipped scenario is "
                             f"{shipped[0].relative_to(REPOSITORY)}")
    source = read_yaml(path)
    if not isinstance(source.data, dict):
        raise source.error((), f"found {type(source.data).__name__}, expected a mapping with "
                           "keys name, objects, ... (see scenarios/default.yaml)")
    try:
        parsed = ScenarioFile.model_validate(source.data)
    except ValidationError as error:
        raise describe_validation_error(error, source, ScenarioFile) from None
    _check_names(parsed, source)
    t = parsed.table
    check_table(t, source)
    table = Table(size_m=tuple(t.size), top_z_m=t.top_z, center_xy_m=tuple(t.pos))
    objects = tuple(_scene_object(i, item, table, source) for i, item in enumerate(parsed.objects))
    objects, default_coloured = _default_colours(objects, parsed)
    scene = Scene(table=table, objects=objects)
    _check_on_table(scene, source)
    _check_overlaps(scene, source)
    return Scenario(
        name=parsed.name, robot=parsed.robot, seed=parsed.seed, scene=scene,
        perception=_perception(parsed, source),
        task=_task(parsed, scene, source),
        planner=PlannerConfig(**parsed.planner.model_dump()),
        source_path=source.path,
        default_coloured=default_coloured,
    )


def task_text(scenario: Scenario) -> str:
    """The scenario's task in a few words: its goal, problem file or "clear the table"."""
    task = scenario.task
    if task is None:
        return "-"
    if task.clear_table:
        return "clear the table"
    return task.goal or str(task.problem_path)
