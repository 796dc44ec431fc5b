"""Looking at the world during a run: one look of the robot's RGB-D camera, segments named
by colour and size (`perception.identity`), physics estimated from priors
(`perception.physics_priors`), looking again after implausible fits, object permanence, and
P(SUPP). With the `oracle` ablation (`planner.execution.oracle`), the renderer's ids and the true
physics instead.
"""

import time
import warnings
from collections.abc import Mapping, Sequence

import numpy as np

from perception.errors import InputError, StacktampError
from perception.identity import ObjectDescription, identify
from perception.parameters import SUPPORT
from perception.physics_priors import PHYSICS_PRIORS
from perception.pose import Pose
from perception.rotations import quat_from_yaw
from perception.scene import Scene, SceneObject, Table
from perception.support import (
    SINGLE_VIEW_NOISE,
    ExtractionStrategy,
    GaussianGeometry,
    probabilistic_support,
    unsupported_notes,
)
from planner.execution.oracle import OracleSensor
from planner.execution.robot_body import RobotBody
from planner.execution.run_records import GROUND_TRUTH_MODE, PerceptionRecord, RunStatus, RunStopped
from planner.scenario.loading import Scenario

__all__ = ["SUPPORT_STRATEGY", "perceive_world", "robot_camera"]

SUPPORT_STRATEGY = "a10n+spa"


INTERPENETRATION_SHARE = 0.3
"""Two perceived objects whose footprints share more than this part of the smaller one's,
over more than this part of its height, cannot both be right: solid objects do not pass
into each other. The smaller is the suspect (a hidden object given a neighbour's points
by colour voting, a fragment fitted as an object of its own)."""


def _pass_into(a, b) -> bool:
    """Whether perceived objects `a` and `b` pass into each other (`INTERPENETRATION_SHARE`
    of the smaller's footprint and height)."""
    small, large = sorted((a, b), key=lambda o: o.primitive.volume_m3)
    shared = small.footprint().intersection(large.footprint()).area
    if shared <= INTERPENETRATION_SHARE * small.footprint().area:
        return False
    overlap_m = min(small.top_z_m, large.top_z_m) - max(small.bottom_z_m, large.bottom_z_m)
    return overlap_m > INTERPENETRATION_SHARE * (small.top_z_m - small.bottom_z_m)


def _interpenetrating(scene: Scene) -> list[str]:
    """The smaller of every pair of perceived objects that pass into each other."""
    suspects: list[str] = []
    objects = list(scene.objects)
    for i, a in enumerate(objects):
        for b in objects[i + 1:]:
            if a.name not in suspects and b.name not in suspects and _pass_into(a, b):
                suspects.append(min((a, b), key=lambda o: o.primitive.volume_m3).name)
    return suspects


def _implausible(scene: Scene, previous: Scene | None) -> list[str]:
    """Perceived objects that cannot be right: reaching 2 cm into the table, tilted over
    20°, of another shape than the last time they were seen, or passing into another
    (`_interpenetrating`)."""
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
    return names + [name for name in _interpenetrating(scene) if name not in names]


def _moved_to(previous, seen):
    """`previous` (a trusted earlier fit) at the horizontal position and yaw of `seen` (an
    implausible fit of the same object now)."""
    position = np.array([*seen.pose.position_m[:2], previous.pose.position_m[2]])
    if previous.primitive.shape == "box" and seen.primitive.shape == "box":
        yaw = float(np.arctan2(seen.pose.rotation[1, 0], seen.pose.rotation[0, 0]))
        return previous.with_pose(Pose(position, quat_from_yaw(yaw)))
    return previous.with_pose(Pose(position, previous.pose.quat_wxyz))


def _kept(previous, seen, scene: Scene):
    """What to believe of an object fitted implausibly in every look: its last perception
    where the visible points put it now (`_moved_to`), or, when that would pass into
    another perceived object (its points were a neighbour's), where it was last seen."""
    moved = _moved_to(previous, seen)
    others = [obj for obj in scene.objects if obj.name != seen.name]
    return previous if any(_pass_into(moved, other) for other in others) else moved


def _estimated(name: str, fitted, shape: str | None, rgba) -> SceneObject:
    """A perceived object: its mean fit (of the described shape where it was fitted), and
    the physics a camera cannot see from the priors."""
    primitive, pose = fitted.mean_primitive(shape if shape in fitted.gaussians else None)
    return SceneObject(name, primitive, pose, PHYSICS_PRIORS.mass_kg(primitive),
                       PHYSICS_PRIORS.friction_mean, (0.0, 0.0, 0.0), rgba)


def robot_camera(scenario: Scenario):
    """The camera the robot looks with: the scenario's free camera, else its head's (as
    `robot.depth_camera.head_camera` places it over this table)."""
    from robot.depth_camera import FreeCamera, head_camera_over

    camera = scenario.perception.camera
    if camera is not None:
        return FreeCamera(camera.eye_m, camera.target_m, camera.fovy_deg)
    return head_camera_over(scenario.scene.table)


def _robot_look(body: RobotBody, scenario: Scenario, table: Table,
                descriptions: Sequence[ObjectDescription], last_seen: Mapping[str, np.ndarray],
                rng: np.random.Generator):
    """(scene, distributions, skipped, identity notes) from one RGB-D image: auto
    segmentation, colour identity, fits, estimated physics."""
    from perception.segmentation import segment_cloud
    from planner.execution.perception_pipeline import fit_segment_results, rest_fits, scene_cloud
    from robot.depth_camera import FreeCamera

    camera = scenario.perception.camera
    view = None if camera is None else FreeCamera(camera.eye_m, camera.target_m,
                                                  camera.fovy_deg)
    image = body.look(view, scenario.perception.noise, rng)
    cloud = scene_cloud(image)  # its renderer labels are never read here
    colours = image.colour[np.isfinite(image.depth_m)]
    segmentation = segment_cloud(cloud.points_m, cloud.viewpoint_m, rng)
    named = identify(cloud.points_m, colours, segmentation.labels, descriptions,
                     table.top_z_m, last_seen)
    points = {name: cloud.points_m[idx] for name, idx in
              (*named.objects.items(), *named.unknown.items())}
    results, skipped = fit_segment_results(points, cloud.viewpoint_m, rng)
    fits = rest_fits({name: r.object for name, r in results.items()}, table, image)
    described = {d.name: d for d in descriptions}
    objects = []
    for name in [*(d.name for d in descriptions), *named.unknown]:
        if name not in fits:
            continue
        description = described.get(name)
        rgba = ((*description.rgb, 1.0) if description is not None
                else (*named.unknown_rgb[name], 1.0))
        objects.append(_estimated(name, fits[name], description and description.shape, rgba))
    distributions = {obj.name: fits[obj.name] for obj in objects}
    return Scene(table, tuple(objects)), distributions, skipped, named.notes


def _oracle_look(oracle: OracleSensor, scenario: Scenario, rng: np.random.Generator):
    """The ablation: renderer ids and true physics (true geometry with ground_truth)."""
    truth = oracle.true_scene()
    if scenario.perception.mode == GROUND_TRUTH_MODE:
        distributions = {obj.name: GaussianGeometry.from_object(obj, SINGLE_VIEW_NOISE)
                         for obj in truth.objects}
        return truth, distributions, (), ()
    from planner.execution.perception_pipeline import perceive, scenario_view

    world, data = oracle.camera()
    perception = perceive(world, data, rng, scenario.perception.noise,
                          view=scenario_view(world, scenario.perception.camera))
    return perception.mean_scene(truth), dict(perception.objects), perception.skipped, ()


def _look(body, oracle, scenario, table, descriptions, last_seen, rng):
    try:
        if oracle is not None:
            return _oracle_look(oracle, scenario, rng)
        return _robot_look(body, scenario, table, descriptions, last_seen, rng)
    except (InputError, StacktampError, RunStopped):
        raise
    except Exception as error:  # rendering backends fail in many ways
        raise RunStopped(RunStatus.PERCEPTION_FAILED,
                         f"the depth camera could not render ({type(error).__name__}: "
                         f"{error}); on a machine without a display set MUJOCO_GL=egl") from None


def perceive_world(body: RobotBody, oracle: OracleSensor | None, scenario: Scenario,
                   table: Table, descriptions: Sequence[ObjectDescription],
                   rng: np.random.Generator, step: int, previous: Scene | None,
                   looks: int = 3) -> PerceptionRecord:
    """Perceives the world; looks again (up to `looks` times in all) while a fitted object
    is implausible (`_implausible`), keeping the look with the fewest such objects; an
    object still implausible keeps its previous perception (it is probably occluded).
    `previous` is where the robot last believed the objects to be (identity permanence)."""
    t0 = time.perf_counter()
    notes: list[str] = []
    last_seen = {} if previous is None else {o.name: o.pose.position_m for o in previous.objects}
    with warnings.catch_warnings(record=True) as recorded:
        warnings.simplefilter("always")
        best = None
        for look in range(looks):
            scene, distributions, skipped, identity = _look(body, oracle, scenario, table,
                                                            descriptions, last_seen, rng)
            bad = _implausible(scene, previous)
            if best is None or len(bad) < len(best[3]):
                best = (scene, distributions, skipped, bad, identity)
            if not bad:
                break
            notes.append(f"look {look + 1}: implausible fit of {', '.join(bad)}"
                         + ("; looking again" if look + 1 < looks else ""))
        scene, distributions, skipped, bad, identity = best
        if bad and previous is not None:
            # object permanence: an object fitted wrongly in every look is most likely
            # partly hidden; keep its last shape, size and height, but where the visible
            # points put it now (it may be the object just pushed)
            now = {obj.name: obj for obj in scene.objects}
            kept = {obj.name: _kept(obj, now[obj.name], scene) for obj in previous.objects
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
    mode = "oracle" if oracle is not None else "robot"
    if scenario.perception.mode == GROUND_TRUTH_MODE:
        mode = "oracle (true geometry)"
    else:
        notes += unsupported_notes(graph)
    return PerceptionRecord(step, mode, scene, graph, tuple(skipped), tuple(notes),
                            time.perf_counter() - t0, distributions, tuple(identity))
