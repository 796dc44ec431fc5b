"""`stacktamp perceive`: the probabilistic objects the depth camera makes of a scenario
(thesis §3.2), as JSON, a picture of the cloud with the fitted primitives, or a PCD file."""

import argparse
import itertools
import json
import sys
import warnings
from pathlib import Path

import numpy as np

from perception.depth_noise import NOISE_MODES
from perception.errors import InputError
from perception.fitting import ProbabilisticObject
from perception.pcd import write_pcd
from perception.pose import Pose
from perception.primitives import Box, Cylinder, Primitive, Sphere
from planner.commands.common import add_scenario_argument, console, load, output_file
from planner.execution.perception_pipeline import (
    SEGMENTATION_MODES,
    Perception,
    perceive,
    scenario_view,
    scene_cloud,
)
from robot.depth_camera import BACKGROUND, NamedCamera
from robot.settle import build_and_settle
from robot.world import OVERVIEW_CAMERA

PLOT_POINTS = 20000
"""Points drawn at most (a random subset) in the picture."""


def _numbers(values: np.ndarray) -> list[float]:
    return [round(float(v), 6) for v in np.ravel(values)]


def _mean_json(fitted: ProbabilisticObject, shape: str) -> dict | None:
    if shape not in fitted.gaussians:
        return None
    primitive, pose = fitted.mean_primitive(shape)
    position = _numbers(pose.position_m)
    if isinstance(primitive, Box):
        return {"pos": position, "quat": _numbers(pose.quat_wxyz), "size": _numbers(
            primitive.size_m)}
    if isinstance(primitive, Cylinder):
        return {"pos": position, "axis": _numbers(pose.rotation[:, 2]),
                "radius": round(primitive.radius_m, 6), "height": round(primitive.height_m, 6)}
    return {"pos": position, "radius": round(primitive.radius_m, 6)}


def perception_json(perception: Perception) -> dict:
    """The issue-4 JSON: one entry per fitted object (or auto segment)."""
    counts = {name: len(points) for name, points in perception.segment_points().items()}
    objects = []
    for name, fitted in perception.objects.items():
        entry = {
            "id": name,
            "points": counts.get(name, 0),
            "p_type": {s: round(p, 6) for s, p in fitted.type_probabilities.items()},
            "mean": {s: _mean_json(fitted, s) for s in ("box", "cylinder", "sphere")},
            "cov": {s: {"state": list(g.state_names), "matrix": [_numbers(row) for row in
                                                                 g.covariance]}
                    for s, g in fitted.gaussians.items()},
        }
        if perception.segmentation == "auto":
            entry["match"] = perception.matches.get(name)
        objects.append(entry)
    return {"segmentation": perception.segmentation, "objects": objects,
            "skipped": list(perception.skipped)}


def wireframe(primitive: Primitive, pose: Pose, resolution: int = 32) -> list[np.ndarray]:
    """Polylines (K, 3) in the world tracing the primitive's edges (box), rims and side
    lines (cylinder) or three great circles (sphere)."""
    angle = np.linspace(0.0, 2.0 * np.pi, resolution + 1)
    circle = np.column_stack([np.cos(angle), np.sin(angle), np.zeros_like(angle)])
    if isinstance(primitive, Box):
        half = 0.5 * np.asarray(primitive.size_m)
        corners = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
        lines = [np.stack([a, b]) * half for a, b in itertools.combinations(corners, 2)
                 if np.sum(a != b) == 1]
    elif isinstance(primitive, Cylinder):
        r, h = primitive.radius_m, primitive.height_m
        lines = [circle * r + [0.0, 0.0, z] for z in (-h / 2, h / 2)]
        lines += [np.array([[r * c, r * s, -h / 2], [r * c, r * s, h / 2]])
                  for c, s in ((1, 0), (0, 1), (-1, 0), (0, -1))]
    elif isinstance(primitive, Sphere):
        lines = [circle[:, order] * primitive.radius_m for order in ([0, 1, 2], [0, 2, 1],
                                                                       [2, 0, 1])]
    else:
        raise InputError(f"cannot draw {type(primitive).__name__}")
    return [pose.transform_points(line) for line in lines]


def draw_perception(perception: Perception, path: Path, title: str) -> None:
    """Top-down and side view (from the robot) of the segments' points, coloured by
    segment, with each object's most probable mean primitive drawn over them."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    segments = perception.segment_points()
    figure, axes = plt.subplots(1, 2, figsize=(12, 5.5))
    views = (("top-down", 2, 0, "x (m), away from the robot"), ("side, from the robot", 0, 2,
                                                                 "z (m)"))
    rng = np.random.default_rng(0)
    total = sum(len(p) for p in segments.values())
    colours = plt.get_cmap("tab10")
    for k, (name, points) in enumerate(segments.items()):
        shown = points
        if total > PLOT_POINTS and len(points):
            shown = points[rng.random(len(points)) < PLOT_POINTS / total]
        colour = colours(k % 10)
        fitted = perception.objects.get(name)
        label = name
        if fitted is not None:
            shape = fitted.most_probable_shape
            label = f"{name}: {shape} {fitted.type_probabilities[shape]:.2f}"
        for ax, (_, _, vertical, _) in zip(axes, views, strict=True):
            ax.scatter(-shown[:, 1], shown[:, vertical], s=0.3, color=colour, alpha=0.5,
                       label=label if ax is axes[0] else None)
            if fitted is not None:
                for line in wireframe(*fitted.mean_primitive()):
                    ax.plot(-line[:, 1], line[:, vertical], color=colour, linewidth=1.2)
    for ax, (name, _, _, ylabel) in zip(axes, views, strict=True):
        ax.set_title(name)
        ax.set_xlabel("−y (m), to the robot's right")
        ax.set_ylabel(ylabel)
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=7, markerscale=12)
    figure.suptitle(title)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def save_cloud(perception: Perception, path: Path) -> None:
    """Every measured point with its segment (auto: segment k → label k + 1) or oracle
    object (label index + 1; the table is 1); 0 for points in no segment."""
    cloud = scene_cloud(perception.image)
    if perception.segmentation == "auto" and perception.segments is not None:
        labels = perception.segments.labels + 1
        names = perception.segments.names
    else:
        labels = np.where(cloud.labels == BACKGROUND, 0, cloud.labels + 1)
        names = perception.image.label_names
    legend = " ".join(f"{k + 1}={name}" for k, name in enumerate(names))
    quat = Pose(np.zeros(3), [1.0, 0.0, 0.0, 0.0]).quat_wxyz
    write_pcd(path, cloud.points_m, labels=labels,
              viewpoint=(*_numbers(cloud.viewpoint_m), *_numbers(quat)),
              comments=(f"stacktamp perceive ({perception.segmentation} segmentation), world "
                        "frame [m]", f"labels: 0=none {legend}"))


def _check_writable(path: Path | None, flag: str) -> None:
    if path is not None and not path.parent.is_dir():
        raise InputError(f"{flag}: directory {path.parent} does not exist")


def run(args: argparse.Namespace) -> int:
    _check_writable(args.output, "-o/--output")
    _check_writable(args.save_pcd, "--save-pcd")
    scenario = load(args)
    noise = args.noise or scenario.perception.noise
    seed = scenario.seed if args.seed is None else args.seed
    world, data, _ = build_and_settle(scenario.scene)
    view = (NamedCamera(OVERVIEW_CAMERA) if args.camera == "overview"
            else scenario_view(world, scenario.perception.camera))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        perception = perceive(world, data, np.random.default_rng(seed), noise, view,
                              segmentation=args.segmentation)
    out = console()
    for warning in caught:
        if issubclass(warning.category, RuntimeWarning):
            print(f"stacktamp: warning: {warning.message}", file=sys.stderr)
    if args.save_pcd is not None:
        save_cloud(perception, args.save_pcd)
    if args.output is not None:
        draw_perception(perception, args.output, f"{scenario.name}: {args.segmentation} "
                        f"segmentation, {noise} noise, {args.camera} camera")
    document = perception_json(perception)
    if args.json:
        print(json.dumps(document))
        return 0
    table = _objects_table(document, f"perceived objects: {scenario.name}")
    out.print(table)
    for path in (args.save_pcd, args.output):
        if path is not None:
            out.print(f"wrote {path}")
    return 0


def _objects_table(document: dict, title: str):
    from rich.table import Table as RichTable

    table = RichTable(title=title, title_justify="left")
    for column in ("id", "points", "P(box)", "P(cyl)", "P(sph)", "most probable mean", "match"):
        table.add_column(column)
    for entry in document["objects"]:
        p = entry["p_type"]
        shape = max(p, key=p.__getitem__)
        mean = entry["mean"][shape]
        size = mean.get("size") or [mean["radius"], *([mean["height"]] if "height" in mean
                                                      else [])]
        table.add_row(entry["id"], str(entry["points"]), *(f"{p[s]:.2f}" for s in
                                                           ("box", "cylinder", "sphere")),
                      f"{shape} at {' '.join(f'{v:.3f}' for v in mean['pos'])}, size "
                      f"{' '.join(f'{v:.3f}' for v in size)}", str(entry.get("match", "")))
    return table


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "perceive", help="probabilistic objects from the simulated depth camera",
        description=(
            "Settles the scenario, renders the depth camera, segments the cloud (oracle: the "
            "renderer's object ids; auto: table plane, Euclidean clusters and LCCP convexity, "
            "segments named segment_0, ... and matched to objects only for reference) and "
            "fits box, cylinder and sphere by probabilistic RANSAC (thesis §3.2). Prints, per "
            "object, P(type), each type's mean primitive and state covariance."
        ),
    )
    add_scenario_argument(parser)
    parser.add_argument("--segmentation", choices=SEGMENTATION_MODES, default="oracle",
                        help="oracle (default) or auto")
    parser.add_argument("--noise", choices=NOISE_MODES, default=None,
                        help="depth noise (default: the scenario's perception.noise)")
    parser.add_argument("--camera", choices=("head", "overview"), default="head",
                        help="a head pose above the robot base looking at the table centre "
                        "(default) or the overview camera")
    parser.add_argument("--seed", type=int, default=None,
                        help="noise and RANSAC seed (default: the scenario's seed)")
    parser.add_argument("--json", action="store_true", help="print the JSON document")
    parser.add_argument("-o", "--output", type=output_file, default=None,
                        help="also draw the cloud and fitted primitives to this PNG")
    parser.add_argument("--save-pcd", type=output_file, default=None, metavar="FILE",
                        help="also write the measured cloud with segment labels (binary PCD)")
    parser.set_defaults(func=run)
