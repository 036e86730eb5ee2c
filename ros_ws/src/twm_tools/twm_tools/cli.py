"""The ``twm`` command line.

Each subcommand lives in its own module ``twm_tools/commands/<name>.py`` exposing
``register(subparsers)``, which adds one sub-parser and sets its ``func`` default to a callable
``func(args) -> int`` (the exit status). Modules are discovered automatically: adding a subcommand
means adding one module, nothing here. When the command line names a subcommand, only its module is imported
(some import the whole steady-state model): ``twm run`` starts without them.
"""

import argparse
import importlib
import pkgutil
import sys

from twm_tools import commands


def command_modules(only=None):
    """The subcommand modules, sorted by name (modules whose name starts with ``_`` are helpers); just the one
    named ``only`` if there is one."""
    names = sorted(m.name for m in pkgutil.iter_modules(commands.__path__) if not m.name.startswith("_"))
    names = [only] if only in names else names
    return [importlib.import_module(f"{commands.__name__}.{name}") for name in names]


def build_parser(command=None):
    """The ``twm`` parser: every subcommand, or only ``command`` when it names one."""
    parser = argparse.ArgumentParser(
        prog="twm",
        description="twm-emu: emulated Shinsei USR60 traveling-wave ultrasonic motor and its drive electronics.",
    )
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", title="commands")
    subparsers.required = True
    for module in command_modules(command):
        module.register(subparsers)
    return parser


def main(argv=None):
    """Entry point of the ``twm`` console script; returns the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv[0] if argv else None)
    args = parser.parse_args(argv)  # exits with status 2 and a message on bad input
    func = getattr(args, "func", None)
    if func is None:  # a command whose action was not given
        parser.parse_args([args.command, "--help"])
    return func(args)


if __name__ == "__main__":
    sys.exit(main())
