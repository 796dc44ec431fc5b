"""`stacktamp show`: a picture of the settled scene."""

import argparse

from planner.commands.common import add_scenario_argument, console, load, output_file, settle_line


def run(args: argparse.Namespace) -> int:
    from robot.render import render_world, save_picture
    from robot.settle import build_and_settle, settle
    from robot.world import OVERVIEW_CAMERA, SIDE_CAMERA

    scenario = load(args)
    if args.robot:
        from robot.scene_world import build_robot_world, new_robot_data

        world = build_robot_world(scenario.scene, scenario.robot)
        data = new_robot_data(world)
        result = settle(world, data)
    else:
        world, data, result = build_and_settle(scenario.scene)
    cameras = [world.model.camera(i).name for i in range(world.model.ncam)]
    camera = args.camera or (SIDE_CAMERA if args.robot else OVERVIEW_CAMERA)
    if camera not in cameras:
        from perception.errors import InputError

        raise InputError(f"--camera: found {camera!r}, expected one of: {', '.join(cameras)}")
    picture = render_world(world, data, camera=camera, width=args.width, height=args.height)
    save_picture(picture, args.output, title=scenario.name)
    out = console()
    out.print(settle_line(result))
    out.print(f"wrote {args.output}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "show", help="render the settled scene to a PNG",
        description="Builds the scenario's world, lets it settle in MuJoCo and renders it "
        "offscreen (without a display, with MUJOCO_GL=egl unless it is set). Object names "
        "are drawn at their centres.",
    )
    add_scenario_argument(parser)
    parser.add_argument("-o", "--output", type=output_file, default="scene.png",
                        help="PNG file to write (default: scene.png)")
    parser.add_argument("--robot", action="store_true",
                        help="put the scenario's robot (armar6 or armar3) in front of the table")
    parser.add_argument("--camera", default=None,
                        help="camera to render from: 'overview' (default without a robot), "
                        "'side' (default with --robot) or, with --robot, the head camera "
                        "'head_depth'")
    parser.add_argument("--width", type=int, default=960)
    parser.add_argument("--height", type=int, default=720)
    parser.set_defaults(func=run)
