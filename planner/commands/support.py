"""`stacktamp support`: the support graph of a scene (thesis §3.3), as JSON or a picture."""

import argparse
import json
import sys
import warnings

import numpy as np

from perception.errors import InputError
from perception.parameters import SUPPORT
from perception.support import (
    SINGLE_VIEW_NOISE,
    ExtractionStrategy,
    GaussianGeometry,
    extract_support,
    probabilistic_support,
    unsupported_notes,
)
from planner.commands.common import (
    add_deterministic_fits_argument,
    add_scenario_argument,
    add_views_argument,
    console,
    integer_at_least,
    load,
    output_file,
    support_table,
)
from planner.evaluation.support_benchmark.evaluate import SECOND_LOOK_SEED, STRATEGIES
from planner.execution.perception_pipeline import PerceptionWarning, perceive, scenario_view
from planner.execution.second_look import changed_edges, look_again_if_in_doubt
from planner.reporting.support_plot import draw_support_graph
from robot.depth_camera import FreeCamera, NamedCamera
from robot.settle import build_and_settle
from robot.world import OVERVIEW_CAMERA

GROUND_TRUTH_NOISE = SINGLE_VIEW_NOISE
"""Without --perceive, `prob` samples the true geometry with single-view fitting noise."""


def run(args: argparse.Namespace) -> int:
    scenario = load(args)
    world, data, _ = build_and_settle(scenario.scene)
    scene = world.current_scene(data)
    perception = None
    max_inlier = args.deterministic_fits == "max-inlier"
    notes: list[str] = []
    if args.perceive:
        view = (NamedCamera(OVERVIEW_CAMERA) if args.camera == "overview"
            else scenario_view(world, scenario.perception.camera))
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", PerceptionWarning)
            perception = perceive(world, data, np.random.default_rng(scenario.seed),
                                  scenario.perception.noise, view,
                                  max_inlier_fits=max_inlier)
        for warning in caught:  # the pipeline's as notes; any other warning as it was
            if issubclass(warning.category, PerceptionWarning):
                notes.append(str(warning.message))
            else:
                warnings.warn_explicit(warning.message, warning.category, warning.filename,
                                       warning.lineno)
    if args.views > 1:
        if perception is None or not isinstance(view, FreeCamera):
            raise InputError("--views 2 needs --perceive from the head camera (or the "
                             "scenario's free camera): the second view moves that camera")
        perception, look_notes = _second_look(args, scenario, world, data, scene, perception,
                                              view, max_inlier)
        notes += look_notes
    if args.strategy == "prob":
        if perception is not None:
            distributions = dict(perception.objects)
        else:
            distributions = {obj.name: GaussianGeometry.from_object(obj, GROUND_TRUTH_NOISE)
                             for obj in scene.objects}
        samples = args.samples or scenario.perception.support_samples
        estimate = probabilistic_support(
            scene.table, distributions, np.random.default_rng(scenario.seed), samples,
            ExtractionStrategy.from_name("a10n+spa"), SUPPORT,
        )
        graph = estimate.graph()
    else:
        geometry = scene if perception is None else perception.mean_scene(scene, max_inlier)
        graph = extract_support(geometry, args.strategy)
    if perception is not None:
        notes += unsupported_notes(graph)
    if args.output is not None:
        draw_support_graph(graph, scene, args.output,
                           f"{scenario.name}: support ({args.strategy})")
    for note in notes:  # on stderr, so that --json stays one document on stdout
        print(f"stacktamp: note: {note}", file=sys.stderr)
    if args.json:
        print(json.dumps(graph.to_json()))
        return 0
    out = console()
    out.print(support_table(graph, f"support ({args.strategy}): {scenario.name}"))
    one_hand, two_hands = graph.safe_order(), graph.safe_order(second_hand=True)
    out.print(f"safe manipulation order: {' -> '.join(one_hand)}")
    if two_hands != one_hand:
        out.print(f"with a second hand securing what is held from above (thesis §5.1.2): "
                  f"{' -> '.join(two_hands)}")
    for cycle in graph.cycles():
        out.print(f"support cycle (P >= 0.5): {' -> '.join((*cycle, cycle[0]))}")
    if args.output is not None:
        out.print(f"wrote {args.output}")
    return 0


def _second_look(args, scenario, world, data, scene, first, view, max_inlier):
    """The fused perception of a second look where the first leaves support in doubt, and
    what it did, as notes."""
    samples = args.samples or scenario.perception.support_samples

    def graph_of(perception):
        return probabilistic_support(
            scene.table, dict(perception.objects), np.random.default_rng(scenario.seed),
            samples, ExtractionStrategy.from_name("a10n+spa"), SUPPORT).graph()

    before = graph_of(first)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PerceptionWarning)
        look = look_again_if_in_doubt(
            world, data, np.random.default_rng([scenario.seed, SECOND_LOOK_SEED]), first,
            before, scenario.robot, view, scenario.perception.noise,
            max_inlier)
    notes = [f"in doubt: {d.name} ({'; '.join(d.reasons)})" for d in look.doubts]
    if not look.looked:
        reason = ("nothing in doubt" if look.choice is None else
                  f"no reachable view sees enough more of the doubtful space "
                  f"({look.choice.first_share:.0%} seen, best {look.choice.best_share:.0%})")
        return first, [*notes, f"no second look: {reason}"]
    choice = look.choice
    notes.append(f"second look ({choice.candidate.label}) in {look.seconds:.2f} s: doubtful "
                 f"space seen {choice.first_share:.0%} -> {choice.best_share:.0%}")
    notes += [f"edge {a} -> {b}: P {p0:.2f} -> {p1:.2f}"
              for a, b, p0, p1 in changed_edges(before, graph_of(look.perception))]
    return look.perception, notes


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "support", help="support graph from geometry (ACT, support polygons, Monte-Carlo)",
        description=(
            "Extracts support relations from the settled scene's geometry (thesis §3.3). "
            "Strategies: a0 / a10n / a10s treat near-vertical separating planes as a hard "
            "decision / no support / support; '+spa' adds top-down support by support polygon "
            "analysis; 'prob' estimates P(SUPP) by Monte-Carlo over noisy geometry with "
            "a10n+spa (the thesis's best)."
        ),
    )
    add_scenario_argument(parser)
    parser.add_argument("--strategy", choices=STRATEGIES, default="prob",
                        help="extraction strategy (default: prob)")
    parser.add_argument("--samples", type=integer_at_least(1), default=None,
                        help="Monte-Carlo samples for 'prob' (default: the scenario's "
                        "perception.support_samples)")
    parser.add_argument("--perceive", action="store_true",
                        help="perceive the settled scene with the simulated depth camera "
                        "(the scenario's perception.noise) and probabilistic primitive "
                        "fitting")
    add_deterministic_fits_argument(parser)
    add_views_argument(parser)
    parser.add_argument("--camera", choices=("head", "overview"), default="head",
                        help="viewpoint for --perceive: a head pose above the robot base "
                        "looking at the table centre (default), or the overview camera")
    parser.add_argument("--json", action="store_true",
                        help="print the support JSON of docs/DESIGN.md §4")
    parser.add_argument("-o", "--output", type=output_file, default=None,
                        help="also draw the graph to this PNG")
    parser.set_defaults(func=run)
