"""`stacktamp demo`: build, settle, summarise and picture a scenario."""

import argparse

from planner.commands.common import (
    add_scenario_argument,
    console,
    load,
    objects_table,
    output_folder,
    settle_line,
    support_table,
)
from planner.scenario.loading import task_text


def run(args: argparse.Namespace) -> int:
    from robot.render import render_world, save_picture
    from robot.settle import build_and_settle
    from robot.support_truth import support_by_removal

    scenario = load(args)
    out = console()
    out.print(f"[bold]{scenario.name}[/bold]  ({scenario.source_path}, robot {scenario.robot}, "
              f"seed {scenario.seed})")
    if scenario.task is not None:
        out.print(f"task: {task_text(scenario)} (domain {scenario.task.domain_path.name})")
    world, data, result = build_and_settle(scenario.scene)
    out.print(settle_line(result))
    settled = world.current_scene(data)
    out.print(objects_table(settled, "objects after settling"))
    graph = support_by_removal(world, data.qpos.copy())
    out.print(support_table(graph, "support relations (ground truth by removal)"))
    out.print(f"safe manipulation order: {' -> '.join(graph.safe_order())}")
    picture_path = args.out / "scene.png"
    save_picture(render_world(world, data), picture_path, title=scenario.name)
    out.print(f"wrote {picture_path}")
    return 0 if result.at_rest else 1


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "demo", help="build and settle a scenario, print its objects and support, draw it",
        description="Builds the scenario's MuJoCo world, lets it settle, prints the objects "
        "and their support relations (ground truth by removal) and writes OUT/scene.png.",
    )
    add_scenario_argument(parser, optional=True)
    parser.add_argument("--out", type=output_folder, default="out/demo",
                        help="folder for the picture (default: out/demo)")
    parser.set_defaults(func=run)
