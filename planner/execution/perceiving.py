"""Looking at the world during a run: one look of the robot's RGB-D camera, segments named
by colour and size (`perception.identity`), physics estimated from priors
(`perception.physics_priors`), looking again after implausible fits, object permanence, and
P(SUPP). With the `oracle` ablation (`planner.execution.oracle`), the renderer's ids and the true
physics instead.
"""

import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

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

__all__ = ["SUPPORT_STRATEGY", "perceive_world", "robot_camera", "view_kept"]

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


@dataclass(frozen=True)
class _RobotView:
    """One RGB-D image of a look, its segments named by colour identity."""

    image: object
    points: dict[str, np.ndarray]
    """Name (a description's, or `unknown_K`) → world points (K, 3)."""
    unknown_rgb: dict[str, tuple[float, float, float]]
    notes: tuple[str, ...]


def _robot_view(body: RobotBody, view, noise: str, table: Table,
                descriptions: Sequence[ObjectDescription], last_seen: Mapping[str, np.ndarray],
                rng: np.random.Generator) -> _RobotView:
    """One RGB-D image from `view` (None: the head camera): auto segmentation and colour
    identity (`last_seen`: where each object was last believed to be, for permanence)."""
    from perception.segmentation import segment_cloud
    from planner.execution.perception_pipeline import scene_cloud

    image = body.look(view, noise, rng)
    cloud = scene_cloud(image)  # its renderer labels are never read here
    colours = image.colour[np.isfinite(image.depth_m)]
    segmentation = segment_cloud(cloud.points_m, cloud.viewpoint_m, rng)
    named = identify(cloud.points_m, colours, segmentation.labels, descriptions,
                     table.top_z_m, last_seen)
    points = {name: cloud.points_m[idx] for name, idx in
              (*named.objects.items(), *named.unknown.items())}
    return _RobotView(image, points, dict(named.unknown_rgb), tuple(named.notes))


def _robot_objects(views: Sequence[_RobotView], table: Table,
                   descriptions: Sequence[ObjectDescription], rng: np.random.Generator):
    """(scene, distributions, skipped, unrested fits, completions) from the named points of
    one view, or of several fused per name (an unknown segment only from the first view:
    its name is not an identity across views)."""
    from perception.fusion import ViewPoints, fuse_views
    from planner.execution.perception_pipeline import completions_m, fit_segment_results, rest_fits

    first = views[0]
    viewpoints = None
    points = dict(first.points)
    if len(views) > 1:
        viewpoints = {}
        names = [*(d.name for d in descriptions if any(d.name in v.points for v in views)),
                 *first.unknown_rgb]
        for name in names:
            seen = [ViewPoints(v.points[name], v.image.position_m) for v in views
                    if name in v.points and (v is first or name not in first.unknown_rgb)]
            points[name], viewpoints[name] = fuse_views(seen)
    results, skipped = fit_segment_results(points, first.image.position_m, rng,
                                           viewpoints=viewpoints)
    raw = {name: r.object for name, r in results.items()}
    fits = rest_fits(raw, table, [v.image for v in views])
    described = {d.name: d for d in descriptions}
    objects = []
    for name in [*(d.name for d in descriptions), *first.unknown_rgb]:
        if name not in fits:
            continue
        description = described.get(name)
        rgba = ((*description.rgb, 1.0) if description is not None
                else (*first.unknown_rgb[name], 1.0))
        objects.append(_estimated(name, fits[name], description and description.shape, rgba))
    distributions = {obj.name: fits[obj.name] for obj in objects}
    return (Scene(table, tuple(objects)), distributions, skipped, raw,
            completions_m(raw, fits))


def _robot_look(body: RobotBody, scenario: Scenario, table: Table,
                descriptions: Sequence[ObjectDescription], last_seen: Mapping[str, np.ndarray],
                rng: np.random.Generator, cameras=None):
    """(scene, distributions, skipped, identity notes, (views, unrested fits, completions))
    from one RGB-D image of each of `cameras` (where the head turned; None: the scenario's
    camera), fused: auto segmentation, colour identity, fits, estimated physics."""
    views = [_robot_view(body, camera, scenario.perception.noise, table, descriptions,
                         last_seen, rng)
             for camera in (cameras or (_scenario_camera(scenario),))]
    scene, distributions, skipped, raw, completed = _robot_objects(views, table, descriptions,
                                                                   rng)
    notes = views[0].notes + tuple(note for view in views[1:] for note in view.notes
                                   if note not in views[0].notes)
    return scene, distributions, skipped, notes, (tuple(views), raw, completed)


def view_kept(scenario: Scenario):
    """Where a run's looks aim, the gaze its refinement keeps objects in view of
    (`RefinementConfig.view`): the head camera, turned as the robot's neck turns, or the
    scenario's fixed camera; None where the scenario gives the true geometry (no camera
    looks)."""
    from robot.gaze import FollowingGaze

    if scenario.perception.mode == GROUND_TRUTH_MODE:
        return None
    if scenario.perception.camera is None:
        return FollowingGaze.of_head(scenario.robot, robot_camera(scenario))
    return FollowingGaze(robot_camera(scenario))


def _scenario_camera(scenario: Scenario):
    """The scenario's free camera, or None for the head camera."""
    from robot.depth_camera import FreeCamera

    camera = scenario.perception.camera
    return None if camera is None else FreeCamera(camera.eye_m, camera.target_m,
                                                  camera.fovy_deg)


def _oracle_look(oracle: OracleSensor, scenario: Scenario, rng: np.random.Generator):
    """The ablation: renderer ids and true physics (true geometry with ground_truth)."""
    truth = oracle.true_scene()
    if scenario.perception.mode == GROUND_TRUTH_MODE:
        distributions = {obj.name: GaussianGeometry.from_object(obj, SINGLE_VIEW_NOISE)
                         for obj in truth.objects}
        return truth, distributions, (), (), None
    from planner.execution.perception_pipeline import perceive, scenario_view

    world, data = oracle.camera()
    perception = perceive(world, data, rng, scenario.perception.noise,
                          view=scenario_view(world, scenario.perception.camera))
    return perception.mean_scene(truth), dict(perception.objects), perception.skipped, (), None


@dataclass(frozen=True)
class _SecondLook:
    record: Mapping
    """For the report: the doubts, the view and the edges that changed."""
    scene: Scene | None = None
    distributions: Mapping | None = None
    estimate: object | None = None
    """None: the robot did not look again."""
    note: str = ""
    views: tuple = ()
    """The colour image of each view (the first look's, the second's)."""


def _look_again(body: RobotBody, scenario: Scenario, table: Table,
                descriptions: Sequence[ObjectDescription], seen, scene: Scene,
                distributions: Mapping, graph, rng: np.random.Generator,
                cameras=None) -> _SecondLook:
    """A second look (`planner.execution.second_look`) where the first look's support is in
    doubt: the reachable view that sees the doubtful space best, its named points fused per
    object with the first look's views and fitted again."""
    from perception.support.doubt import in_doubt
    from planner.execution.second_look import changed_edges, plan_second_view

    t0 = time.perf_counter()
    views, raw, completed = seen
    plan = plan_second_view(graph, distributions, completed, raw, table, scenario.robot,
                            cameras[0] if cameras else robot_camera(scenario))
    if not plan.looked:
        return _SecondLook(plan.to_json(time.perf_counter() - t0))
    choice = plan.choice
    last_seen = {obj.name: obj.pose.position_m for obj in scene.objects}
    second = _robot_view(body, choice.candidate.camera, scenario.perception.noise, table,
                         descriptions, last_seen, rng)
    scene2, distributions, _, _, _ = _robot_objects([*views, second], table, descriptions,
                                                    rng)
    estimate = probabilistic_support(
        table, distributions, rng, scenario.perception.support_samples,
        ExtractionStrategy.from_name(SUPPORT_STRATEGY), SUPPORT)
    changes = changed_edges(graph, estimate.graph())
    worth = [d.name for d in in_doubt(plan.doubts)]
    note = (f"looked again ({choice.candidate.label}; camera placed at the pose the robot's "
            f"kinematics give, the motion itself not simulated) for {', '.join(worth)}: "
            f"doubtful space seen {choice.first_share:.0%} -> {choice.best_share:.0%}; "
            f"{len(changes)} support edges changed")
    return _SecondLook(plan.to_json(time.perf_counter() - t0, changes), scene2, distributions,
                       estimate, note, (views[0].image.colour, second.image.colour))


def _look(body, oracle, scenario, table, descriptions, last_seen, rng, cameras):
    try:
        if oracle is not None:
            return _oracle_look(oracle, scenario, rng)
        return _robot_look(body, scenario, table, descriptions, last_seen, rng, cameras)
    except (InputError, StacktampError, RunStopped):
        raise
    except Exception as error:  # rendering backends fail in many ways
        raise RunStopped(RunStatus.PERCEPTION_FAILED,
                         f"the depth camera could not render ({type(error).__name__}: "
                         f"{error}); on a machine without a display set MUJOCO_GL=egl") from None


def _turned_note(cameras) -> str:
    """The report's note on where the head turned for a look."""
    if len(cameras) == 1:
        return ("the head turned toward ({:.2f}, {:.2f}) m: from its first aim it would not see "
                "all of the objects where it believed them to be".format(*cameras[0].target_m[:2]))
    toward = ", ".join("({:.2f}, {:.2f})".format(*c.target_m[:2]) for c in cameras)
    return (f"the head turned toward {toward} m, one view each, fused: no single aim of its "
            "neck sees all of the objects where it believed them to be")


def perceive_world(body: RobotBody, oracle: OracleSensor | None, scenario: Scenario,
                   table: Table, descriptions: Sequence[ObjectDescription],
                   rng: np.random.Generator, step: int, previous: Scene | None,
                   looks: int = 3, views: int = 2, cameras=None) -> PerceptionRecord:
    """Perceives the world; looks again (up to `looks` times in all) while a fitted object
    is implausible (`_implausible`), keeping the look with the fewest such objects; an
    object still implausible keeps its previous perception (it is probably occluded).
    `previous` is where the robot last believed the objects to be (identity permanence).
    With `views` 2, the robot looks again from a second viewpoint where the look leaves
    support in doubt (`_look_again`). `cameras`: where the head turned to look, one view
    each, fused (None: the scenario's camera)."""
    t0 = time.perf_counter()
    notes = [] if cameras is None or oracle is not None else [_turned_note(cameras)]
    last_seen = {} if previous is None else {o.name: o.pose.position_m for o in previous.objects}
    with warnings.catch_warnings(record=True) as recorded:
        warnings.simplefilter("always")
        best = None
        for look in range(looks):
            scene, distributions, skipped, identity, seen = _look(
                body, oracle, scenario, table, descriptions, last_seen, rng, cameras)
            bad = _implausible(scene, previous)
            if best is None or len(bad) < len(best[3]):
                best = (scene, distributions, skipped, bad, identity, seen)
            if not bad:
                break
            notes.append(f"look {look + 1}: implausible fit of {', '.join(bad)}"
                         + ("; looking again" if look + 1 < looks else ""))
        scene, distributions, skipped, bad, identity, seen = best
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
        second = None
        if views > 1 and seen is not None and not bad:
            second = _look_again(body, scenario, table, descriptions, seen, scene,
                                 distributions, estimate.graph(), rng, cameras)
            if second.estimate is not None:
                scene, distributions, estimate = second.scene, second.distributions, \
                    second.estimate
                notes.append(second.note)
    notes += [str(w.message) for w in recorded]
    graph = estimate.graph()
    mode = "oracle" if oracle is not None else "robot"
    if scenario.perception.mode == GROUND_TRUTH_MODE:
        mode = "oracle (true geometry)"
    else:
        notes += unsupported_notes(graph)
    return PerceptionRecord(step, mode, scene, graph, tuple(skipped), tuple(notes),
                            time.perf_counter() - t0, distributions, tuple(identity),
                            None if second is None else second.record,
                            () if second is None else second.views)
