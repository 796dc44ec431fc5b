"""Random, valid, stable push-planning tasks on disk (`stacktamp datagen tasks`).

Task k of a set is drawn (`planner.scenario.task_drafts`) from SeedSequence(seed, (k,)), so the same
seed gives the same files whatever `n` is, and checked as written: its YAML text is loaded by
the scenario loader (`planner.scenario.loading.load_scenario`, validated like any user's file), then
kept only if

- it is stable: settled in MuJoCo, everything comes to rest and nothing moves more than
  `MAX_MOVE_M`, on the table alone and with the task's robot standing at the origin (the
  world `stacktamp run` starts in);
- its goal does not hold at the start (the grounded true scene after settling);
- the robot's head camera sees at least `MIN_VISIBLE_SHARE` of every object.

Otherwise it is drawn again. Each file is written to a temporary name next to its place
and renamed there once every check passed.
"""

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from perception.errors import InputError, StacktampError
from perception.scene import Scene
from planner.scenario.loading import Scenario, load_scenario
from planner.scenario.scenario_schema import MAX_SEED
from planner.scenario.task_drafts import check_object_range, draw_task

__all__ = ["MAX_MOVE_M", "MIN_VISIBLE_SHARE", "TaskRecord", "TaskSetSpec", "generate",
           "generate_task", "task_path"]

MAX_MOVE_M = 0.01
MIN_VISIBLE_SHARE = 0.5
"""Of each object's image without the others in view, the share the scene must show: a
task names objects the robot can perceive."""
MAX_ATTEMPTS = 200
MAX_TASKS = 10_000


@dataclass(frozen=True)
class TaskSetSpec:
    """How many tasks, from which seed, with how many objects each."""

    seed: int = 0
    n: int = 50
    objects: tuple[int, int] = (3, 5)

    def __post_init__(self) -> None:
        if not 0 <= self.seed <= MAX_SEED:
            raise InputError(f"--seed: found {self.seed}, expected 0 to {MAX_SEED}")
        if not 1 <= self.n <= MAX_TASKS:
            raise InputError(f"--n: found {self.n}, expected 1 to {MAX_TASKS}")
        check_object_range(self.objects)


@dataclass(frozen=True)
class TaskRecord:
    """A task written: where, what, and how many drafts it took."""

    path: Path
    robot: str
    objects: int
    goal: str
    attempts: int


def task_path(out_dir: Path, index: int) -> Path:
    return out_dir / f"task-{index:03d}.yaml"


def task_rng(seed: int, index: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(entropy=seed, spawn_key=(index,)))


def _largest_move_m(world, data, scene: Scene) -> float:
    return float(np.max(np.linalg.norm(world.object_qpos(data)[:, :3] - scene.positions_m(),
                                       axis=1)))


def refusal(scenario: Scenario) -> str | None:
    """Why a loaded task is not kept (see the module docstring), or None."""
    from planner.abstraction.grounding import ground_scene
    from planner.pddl.domain import Domain
    from planner.pddl.progression import goal_holds
    from robot.depth_camera import head_camera, visible_shares
    from robot.scene_world import build_robot_world, new_robot_data
    from robot.settle import build_and_settle, settle

    scene = scenario.scene
    world, data, result = build_and_settle(scene)
    if not result.at_rest or _largest_move_m(world, data, scene) > MAX_MOVE_M:
        return "not stable on the table"
    domain = Domain.from_file(scenario.task.domain_path)
    state = ground_scene(world.current_scene(data), domain)
    if goal_holds(domain, state.objects, state.facts, scenario.task.goal):
        return "the goal holds at the start"
    shares = visible_shares(world, data, head_camera(world))
    if min(shares.values()) < MIN_VISIBLE_SHARE:
        return "an object is hidden from the head camera"
    robot_world = build_robot_world(scene, scenario.robot)
    robot_data = new_robot_data(robot_world)
    result = settle(robot_world, robot_data)
    if not result.at_rest or _largest_move_m(robot_world, robot_data, scene) > MAX_MOVE_M:
        return f"not stable with {scenario.robot} at the table"
    return None


def generate_task(out_dir: Path, spec: TaskSetSpec, index: int) -> TaskRecord:
    """Draws task `index` until a draft passes every check, then writes it atomically.
    Raises `StacktampError` after `MAX_ATTEMPTS` drafts."""
    rng = task_rng(spec.seed, index)
    path = task_path(out_dir, index)
    draft_path = path.with_name(f"{path.name}.tmp-{os.getpid()}")
    try:
        for attempt in range(1, MAX_ATTEMPTS + 1):
            draft = draw_task(rng, spec.objects)
            if draft is None:
                continue
            header = (f"stacktamp datagen tasks --seed {spec.seed}: task {index} (draft "
                      f"{attempt}), a random push-planning task.\nChecked as written: it "
                      "loads, it is stable when settled (alone and with the robot),\nits "
                      "goal is false at the start, the head camera sees every object.")
            text = draft.yaml_text(f"random-task-{index:03d}", header)
            draft_path.write_text(text, encoding="utf-8")
            scenario = load_scenario(draft_path)  # a refusal here is a bug in the drafts
            if refusal(scenario) is not None:
                continue
            os.replace(draft_path, path)
            return TaskRecord(path, draft.robot, len(draft.objects), draft.goal, attempt)
    finally:
        draft_path.unlink(missing_ok=True)
    raise StacktampError(f"task {index}: no valid, stable task in {MAX_ATTEMPTS} drafts")


def generate(out_dir: Path, spec: TaskSetSpec,
             on_task: Callable[[TaskRecord], None] | None = None) -> list[TaskRecord]:
    """Writes tasks 0 .. n-1 of the set into `out_dir` (replacing files of the same name);
    `on_task(record)` is called as each lands (for a progress bar)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    for stray in out_dir.glob("task-*.yaml.tmp-*"):  # an interrupted run's drafts
        stray.unlink()
    records = []
    for index in range(spec.n):
        record = generate_task(out_dir, spec, index)
        records.append(record)
        if on_task is not None:
            on_task(record)
    return records

