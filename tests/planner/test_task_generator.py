"""Random push-planning tasks (`stacktamp datagen tasks`): valid, stable, not yet done, and
the same for the same seed."""

from pathlib import Path

import numpy as np
import pytest
from shapely.geometry import Point

from perception.errors import InputError
from planner.abstraction.grounding import ground_scene, side_region
from planner.cli import main
from planner.pddl.atoms import formula_atoms
from planner.pddl.domain import Domain
from planner.pddl.progression import goal_holds
from planner.scenario.loading import SCENARIOS_DIR, load_scenario
from planner.scenario.task_drafts import COLOURS, MIN_GAP_M, MIN_GOAL_DISTANCE_M, ROBOTS, draw_task
from planner.scenario.task_generator import MAX_MOVE_M, TaskSetSpec, generate, task_rng
from robot.settle import build_and_settle

FIXED_SET = SCENARIOS_DIR / "random-tasks"
FIXED_SEED = 2024
"""`stacktamp datagen tasks --n 50 --seed 2024 --out scenarios/random-tasks`."""


def _drafts(count: int = 40):
    drafts = [draw_task(task_rng(7, k)) for k in range(count)]
    return [d for d in drafts if d is not None]


def test_drafts_have_distinct_colours_and_names_and_objects_apart() -> None:
    drafts = _drafts()
    assert len(drafts) > 30
    for draft in drafts:
        assert 3 <= len(draft.objects) <= 5
        colours = [tuple(entry["color"]) for entry in draft.objects]
        assert len(set(colours)) == len(colours)
        assert len({entry["name"] for entry in draft.objects}) == len(draft.objects)
        footprints = [obj.footprint() for obj in draft.scene().objects]
        for i, a in enumerate(footprints):
            assert all(a.distance(b) >= MIN_GAP_M - 1e-9 for b in footprints[i + 1:])


def test_drafts_set_the_goal_in_the_robots_reach_and_away_from_its_target() -> None:
    drafts = _drafts()
    assert {d.robot for d in drafts} == set(ROBOTS)
    assert {e["shape"] for d in drafts for e in d.objects} == {"box", "cylinder"}
    for draft in drafts:
        workspace = ROBOTS[draft.robot]
        scene = draft.scene()
        for obj in scene.objects:
            x, y = obj.pose.position_m[:2]
            assert workspace.centre_x_m[0] <= x <= workspace.centre_x_m[1]
            assert workspace.centre_y_m[0] <= y <= workspace.centre_y_m[1]
        ((predicate, target, reference, side),) = formula_atoms(draft.goal)
        assert predicate == "on-side" and target != reference
        region = side_region(scene.object(reference), side)
        assert workspace.reach_x_m[0] <= region.centroid.x <= workspace.reach_x_m[1]
        where = Point(*scene.object(target).pose.position_m[:2])
        assert region.distance(where) >= MIN_GOAL_DISTANCE_M


def test_the_same_seed_gives_the_same_tasks_whatever_n(tmp_path: Path) -> None:
    """The first tasks of the shipped set, made again with n = 2: byte for byte the same."""
    records = generate(tmp_path, TaskSetSpec(seed=FIXED_SEED, n=2))
    assert [r.path.name for r in records] == ["task-000.yaml", "task-001.yaml"]
    for record in records:
        assert record.path.read_bytes() == (FIXED_SET / record.path.name).read_bytes()
    assert not list(tmp_path.glob("*.tmp-*"))


def test_a_generated_task_is_stable_and_its_goal_is_false_at_the_start(tmp_path: Path) -> None:
    (record,) = generate(tmp_path, TaskSetSpec(seed=11, n=1))
    scenario = load_scenario(record.path)
    assert scenario.robot == record.robot and scenario.task.goal == record.goal
    world, data, result = build_and_settle(scenario.scene)
    assert result.at_rest
    moved = world.object_qpos(data)[:, :3] - scenario.scene.positions_m()
    assert np.max(np.linalg.norm(moved, axis=1)) <= MAX_MOVE_M
    domain = Domain.from_file(scenario.task.domain_path)
    state = ground_scene(world.current_scene(data), domain)
    assert not goal_holds(domain, state.objects, state.facts, scenario.task.goal)


def test_the_fixed_set_is_fifty_tasks_of_both_robots_with_false_goals() -> None:
    paths = sorted(FIXED_SET.glob("*.yaml"))
    assert len(paths) == 50
    domain = Domain.from_file(SCENARIOS_DIR.parent / "domains" / "push-planning.pddl")
    robots = set()
    for path in paths:
        scenario = load_scenario(path)
        robots.add(scenario.robot)
        assert 3 <= len(scenario.scene.objects) <= 5
        assert {tuple(o.rgba[:3]) for o in scenario.scene.objects} <= set(
            tuple(c[:3]) for c in COLOURS.values())
        state = ground_scene(scenario.scene, domain)
        assert not goal_holds(domain, state.objects, state.facts, scenario.task.goal)
    assert robots == set(ROBOTS)


@pytest.mark.parametrize("spec", [dict(n=0), dict(seed=-1), dict(seed=2**32),
                                  dict(objects=(3, 8)), dict(objects=(1, 1))])
def test_a_bad_task_set_is_refused(spec: dict) -> None:
    with pytest.raises(InputError):
        TaskSetSpec(**spec)


@pytest.mark.parametrize("argv", [["--n", "0"], ["--n", "x"], ["--n", "2", "--seed", "-3"],
                                  ["--n", "2", "--objects", "5-3"]])
def test_bad_arguments_exit_2_before_writing(argv: list[str], tmp_path: Path,
                                             capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "tasks"
    try:
        status = main(["datagen", "tasks", "--out", str(out), *argv])
    except SystemExit as stopped:
        status = stopped.code
    assert status == 2
    assert "error" in capsys.readouterr().err
    assert not out.exists()


def test_a_task_whose_goal_already_holds_is_refused(tmp_path: Path) -> None:
    from planner.scenario.task_drafts import TaskDraft
    from planner.scenario.task_generator import refusal

    entries = tuple({"name": name, "shape": "box", "size": [0.06, 0.06, 0.06], "pos": [0.6, y],
                     "mass": 0.2, "friction": 0.6, "color": list(COLOURS[name][:3])}
                    for name, y in (("red", 0.0), ("blue", -0.12)))
    path = tmp_path / "done.yaml"
    path.write_text(TaskDraft("armar6", entries, "(on-side blue red right)").yaml_text("d", "-"))
    assert refusal(load_scenario(path)) == "the goal holds at the start"


def test_no_goal_asks_for_a_place_the_head_camera_does_not_see() -> None:
    """In front of a box at x = 0.42 m (toward the robot) the region lies where the head
    camera sees no table (nearer than about 0.36 m): no goal there; behind it, there is."""
    from perception.pose import Pose
    from perception.primitives import Box
    from perception.rotations import quat_from_yaw
    from perception.scene import Scene, SceneObject
    from planner.scenario.task_drafts import TABLE, goal_choices

    def box(name: str, x: float, y: float) -> SceneObject:
        return SceneObject(name, Box((0.08, 0.08, 0.06)),
                           Pose([x, y, TABLE.top_z_m + 0.03], quat_from_yaw(0.0)), 0.2)

    scene = Scene(TABLE, (box("near", 0.45, 0.0), box("far", 0.70, 0.25)))
    wide = ROBOTS["armar6"].__class__((0.3, 0.9), (-0.4, 0.4), (0.2, 0.9), (-0.4, 0.4))
    choices = goal_choices(scene, wide)
    assert ("far", "near", "behind") in choices
    assert ("far", "near", "front") not in choices
