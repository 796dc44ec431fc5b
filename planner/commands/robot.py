"""`stacktamp robot export {armar6,armar3} -o FILE.xml`: write a standalone MJCF."""

from __future__ import annotations

import argparse

from perception.errors import InputError
from planner.commands.common import output_file
from robot.models.robot_data import ROBOT_NAMES


def register(subparsers) -> None:
    parser = subparsers.add_parser("robot", help="robot models (export MJCF)")
    actions = parser.add_subparsers(title="robot commands", metavar="ACTION", required=True)
    export = actions.add_parser("export", help="write the robot's standalone MJCF file")
    export.add_argument("robot", help=f"one of {', '.join(ROBOT_NAMES)}")
    export.add_argument("-o", "--output", required=True, type=output_file,
                        help="MJCF file to write")
    export.set_defaults(func=run_export)


def run_export(args: argparse.Namespace) -> int:
    import mujoco

    from robot.models.mjcf_builder import export_robot_xml

    if args.robot not in ROBOT_NAMES:
        raise InputError(f"unknown robot {args.robot!r}; expected one of {list(ROBOT_NAMES)}")
    if not args.output.parent.exists():
        raise InputError(f"{args.output}: folder {args.output.parent} does not exist")
    path = export_robot_xml(args.robot, args.output)
    model = mujoco.MjModel.from_xml_path(str(path))  # the file must compile on its own
    print(f"wrote {path} ({model.njnt} joints, {model.nu} actuators)")
    return 0
