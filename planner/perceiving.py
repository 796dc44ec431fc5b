"""Looking at the world during a run: one look of the depth camera (or the true
geometry), looking again after implausible fits, object permanence, and P(SUPP)."""

import time
import warnings

import numpy as np

from perception.errors import InputError, StacktampError
from perception.parameters import SUPPORT
from perception.pose import Pose, quat_from_yaw
from perception.scene import Scene
from perception.support import (
    SINGLE_VIEW_NOISE,
    ExtractionStrategy,
    GaussianGeometry,
    probabilistic_support,
    unsupported_notes,
)
from planner.run_records import GROUND_TRUTH_MODE, PerceptionRecord, RunStatus, RunStopped
from planner.scenario import Scenario
from planner.sim_world import SimWorld

__all__ = ["SUPPORT_STRATEGY", "perceive_world"]

SUPPORT_STRATEGY = "a10n+spa"


def _implausible(scene: Scene, previous: Scene | None) -> list[str]:
    """Perceived objects that cannot be right: reaching 2 cm into the table, tilted over
    20°, or of another shape than the last time they were seen."""
    names = []
    for obj in scene.objects:
        tilt = np.arccos(np.clip(abs(obj.pose.rotation[2, 2]), 0.0, 1.0))
        bad = obj.bottom_z_m < scene.table.top_z_m - 0.02 or \
            (obj.primitive.shape == "box" and tilt > 0.35)
        if previous is not None and not bad:
            seen = {o.name: o.primitive.shape for o in previous.objects}
            bad = obj.name in seen and seen[obj.name] != obj.primitive.shape
        if bad:
            names.append(obj.name)
    return names


def _moved_to(previous, seen):
    """`previous` (a trusted earlier fit) at the horizontal position and yaw of `seen` (an
    implausible fit of the same object now)."""
    position = np.array([*seen.pose.position_m[:2], previous.pose.position_m[2]])
    if previous.primitive.shape == "box" and seen.primitive.shape == "box":
        yaw = float(np.arctan2(seen.pose.rotation[1, 0], seen.pose.rotation[0, 0]))
        return previous.with_pose(Pose(position, quat_from_yaw(yaw)))
    return previous.with_pose(Pose(position, previous.pose.quat_wxyz))


def _perceive_once(world: SimWorld, scenario: Scenario, rng: np.random.Generator):
    """(perceived scene, geometry distributions, skipped) from one look."""
    truth = world.visible_scene()
    if scenario.perception.mode == GROUND_TRUTH_MODE:
        distributions = {obj.name: GaussianGeometry.from_object(obj, SINGLE_VIEW_NOISE)
                         for obj in truth.objects}
        return truth, distributions, ()
    from planner.perception_pipeline import perceive, scenario_view

    world.sync_camera()
    try:
        perception = perceive(world.camera_world, world.camera_data, rng,
                              scenario.perception.noise,
                              view=scenario_view(world.camera_world, scenario.perception.camera))
    except (InputError, StacktampError):
        raise
    except Exception as error:  # rendering backends fail in many ways
        raise RunStopped(RunStatus.PERCEPTION_FAILED,
                    f"the depth camera could not render ({type(error).__name__}: {error}); "
                    "on a machine without a display set MUJOCO_GL=egl") from None
    return perception.mean_scene(truth), dict(perception.objects), perception.skipped


def perceive_world(world: SimWorld, scenario: Scenario, rng: np.random.Generator, step: int,
              previous: Scene | None, looks: int = 3) -> PerceptionRecord:
    """Perceives the world; looks again (up to `looks` times in all) while a fitted object
    is implausible (`_implausible`), keeping the look with the fewest such objects; an
    object still implausible keeps its previous perception (it is probably occluded)."""
    t0 = time.perf_counter()
    notes: list[str] = []
    with warnings.catch_warnings(record=True) as recorded:
        warnings.simplefilter("always")
        best = None
        for look in range(looks):
            scene, distributions, skipped = _perceive_once(world, scenario, rng)
            bad = _implausible(scene, previous)
            if best is None or len(bad) < len(best[3]):
                best = (scene, distributions, skipped, bad)
            if not bad:
                break
            notes.append(f"look {look + 1}: implausible fit of {', '.join(bad)}"
                         + ("; looking again" if look + 1 < looks else ""))
        scene, distributions, skipped, bad = best
        if bad and previous is not None:
            # object permanence: an object fitted wrongly in every look is most likely
            # partly hidden; keep its last shape, size and height, but where the visible
            # points put it now (it may be the object just pushed)
            now = {obj.name: obj for obj in scene.objects}
            kept = {obj.name: _moved_to(obj, now[obj.name]) for obj in previous.objects
                    if obj.name in bad and obj.name in now}
            scene = Scene(scene.table, tuple(kept.get(obj.name, obj) for obj in scene.objects))
            distributions = dict(distributions) | {
                name: GaussianGeometry.from_object(obj, SINGLE_VIEW_NOISE)
                for name, obj in kept.items()}
            notes += [f"kept the last perception of {name} (implausible fits: probably "
                      "occluded)" for name in kept]
        estimate = probabilistic_support(
            scene.table, distributions, rng, scenario.perception.support_samples,
            ExtractionStrategy.from_name(SUPPORT_STRATEGY), SUPPORT,
        )
    notes += [str(w.message) for w in recorded]
    graph = estimate.graph()
    if scenario.perception.mode != GROUND_TRUTH_MODE:
        notes += unsupported_notes(graph)
    return PerceptionRecord(step, scenario.perception.mode, scene, graph,
                            tuple(skipped), tuple(notes), time.perf_counter() - t0,
                            distributions)

