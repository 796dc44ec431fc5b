"""The `stacktamp` command line: one subcommand per module in `planner.commands`."""

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from perception.errors import InputError, StacktampError

# Each module defines `register(subparsers)`, which adds its subparser and sets
# `func` to a callable taking the parsed arguments and returning an exit status.
COMMAND_MODULES = (
    "planner.commands.demo",
    "planner.commands.show",
    "planner.commands.support_truth",
    "planner.commands.support",
    "planner.commands.plan",
    "planner.commands.robot",
    "planner.commands.bench",
    "planner.commands.simulate",
    "planner.commands.datagen",
    "planner.commands.eval",
    "planner.commands.perceive",
    "planner.commands.train",
    "planner.commands.predict",
    "planner.commands.run",
)

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_BAD_INPUT = 2


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="stacktamp",
        description=(
            "Support-aware task and motion planning for humanoid table-top manipulation. "
            "Describe a scene and a PDDL goal in a YAML file (see scenarios/), then run a "
            "subcommand on it."
        ),
    )
    subparsers = parser.add_subparsers(title="commands", metavar="COMMAND", required=True)
    for module_name in COMMAND_MODULES:
        importlib.import_module(module_name).register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        status = int(args.func(args))
        sys.stdout.flush()  # a reader that stopped early fails here, not at interpreter exit
        return status
    except InputError as error:
        print(f"stacktamp: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except StacktampError as error:
        print(f"stacktamp: {error}", file=sys.stderr)
        return EXIT_FAILURE
    except KeyboardInterrupt:
        print("stacktamp: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader stopped early (`stacktamp ... --json | head`): no traceback, and stdout
        # goes to /dev/null so that flushing it at exit does not fail again.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_FAILURE


if __name__ == "__main__":
    sys.exit(main())
