"""The `stacktamp` command line: one subcommand per module in `planner.commands`."""

import argparse
import importlib
import os
import shlex
import sys
import traceback
from collections.abc import Iterable, Mapping, MutableMapping, Sequence

from perception.errors import InputError, StacktampError

# Each module defines `register(subparsers)`, which adds its subparser and sets `func` to a
# callable taking the parsed arguments and returning an exit status. A module is imported
# only when its command runs, so that `stacktamp --help` does not import torch or MuJoCo:
# the help line listed here is what `stacktamp --help` shows (keep it the module's `help`).
COMMANDS: dict[str, tuple[str, str]] = {
    "demo": ("planner.commands.demo",
             "build and settle a scenario, print its objects and support, draw it"),
    "show": ("planner.commands.show", "render the settled scene to a PNG"),
    "support-truth": ("planner.commands.support_truth",
                      "ground-truth support relations by removal in simulation"),
    "support": ("planner.commands.support",
                "support graph from geometry (ACT, support polygons, Monte-Carlo)"),
    "plan": ("planner.commands.plan", "solve a PDDL problem and print the plan"),
    "robot": ("planner.commands.robot", "robot models (export MJCF)"),
    "bench": ("planner.commands.bench", "benchmarks (IK, support, ...)"),
    "simulate": ("planner.commands.simulate",
                 "execute pushes (JSONL) in MuJoCo and print the resulting poses"),
    "datagen": ("planner.commands.datagen", "generate data sets (training data, random tasks)"),
    "eval": ("planner.commands.eval", "evaluation tables (support, perception, push, ...)"),
    "perceive": ("planner.commands.perceive",
                 "probabilistic objects from the simulated depth camera"),
    "train": ("planner.commands.train", "train prediction models"),
    "predict": ("planner.commands.predict",
                "predict pushes (JSONL) with the push graph network"),
    "run": ("planner.commands.run",
            "perceive, plan, refine and execute a scenario's task in simulation"),
}

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_BAD_INPUT = 2


def build_parser(commands: Iterable[str] | None = None) -> argparse.ArgumentParser:
    """The parser with the `commands` (default: all) built in full; the others are only
    listed, which imports nothing."""
    built = set(COMMANDS if commands is None else commands)
    parser = argparse.ArgumentParser(
        prog="stacktamp",
        description=(
            "Support-aware task and motion planning for humanoid table-top manipulation. "
            "Describe a scene and a PDDL goal in a YAML file (see scenarios/), then run a "
            "subcommand on it."
        ),
    )
    parser.add_argument("--debug", action="store_true",
                        help="print the traceback of an error instead of one line")
    subparsers = parser.add_subparsers(title="commands", metavar="COMMAND", required=True)
    for name, (module_name, help_line) in COMMANDS.items():
        if name in built:
            importlib.import_module(module_name).register(subparsers)
        else:
            subparsers.add_parser(name, help=help_line)
    return parser


def command_named(argv: Sequence[str]) -> str | None:
    """The command `argv` runs: its first word that is not an option (`stacktamp` has no
    option that takes a value), or None."""
    return next((word for word in argv if not word.startswith("-")), None)


def default_gl_backend(environ: Mapping[str, str], platform: str = sys.platform) -> str | None:
    """The MuJoCo rendering backend to use when MUJOCO_GL is not set: EGL on a Linux
    machine without a display (MuJoCo's default, GLFW, needs one), else MuJoCo's choice."""
    if "MUJOCO_GL" in environ or not platform.startswith("linux"):
        return None
    if environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY"):
        return None
    return "egl"


def set_gl_backend(environ: MutableMapping[str, str]) -> None:
    """Set MUJOCO_GL to `default_gl_backend`'s choice; MuJoCo reads it when imported."""
    backend = default_gl_backend(environ)
    if backend is not None:
        environ["MUJOCO_GL"] = backend


def main(argv: Sequence[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    set_gl_backend(os.environ)  # before any command imports MuJoCo
    args = build_parser([command_named(argv)]).parse_args(argv)
    try:
        status = int(args.func(args))
        sys.stdout.flush()  # a reader that stopped early fails here, not at interpreter exit
        return status
    except InputError as error:
        _traceback_if(args.debug)
        print(f"stacktamp: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except StacktampError as error:
        _traceback_if(args.debug)
        print(f"stacktamp: {error}", file=sys.stderr)
        return EXIT_FAILURE
    except KeyboardInterrupt:
        _traceback_if(args.debug)
        print("stacktamp: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader stopped early (`stacktamp ... --json | head`): no traceback, and stdout
        # goes to /dev/null so that flushing it at exit does not fail again.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_FAILURE
    except Exception as error:  # a bug: one line, the traceback with --debug
        _traceback_if(args.debug)
        rerun = "" if args.debug else f" with `stacktamp --debug {shlex.join(argv)}`'s traceback"
        print(f"stacktamp: internal error: {type(error).__name__}: {error}; please report it"
              f"{rerun}", file=sys.stderr)
        return EXIT_FAILURE


def _traceback_if(debug: bool) -> None:
    if debug:
        traceback.print_exc()


if __name__ == "__main__":
    sys.exit(main())
