"""The ``babbler`` command line.

Every module in :mod:`babbler.cli.commands` that defines ``register(subparsers)``
adds one top-level command; every module in :mod:`babbler.bench` that defines
``register(subparsers)`` adds one ``babbler bench …`` command. A command sets
``func`` (a callable taking the parsed namespace and returning an exit code) with
``parser.set_defaults(func=...)``. Discovery keeps each command in its own small
module, owned by the room it measures or drives.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from collections.abc import Sequence

from babbler import __version__
from babbler.errors import BabblerError, InvalidInput


class UsageError(InvalidInput):
    """A user mistake on the command line (a :class:`~babbler.errors.BabblerError`: one clear line, exit code 2)."""


def _register_all(package_name: str, subparsers: argparse._SubParsersAction) -> None:
    package = importlib.import_module(package_name)
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{package_name}.{info.name}")
        register = getattr(module, "register", None)
        if callable(register):
            register(subparsers)


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser (every command has ``--help``)."""
    parser = argparse.ArgumentParser(
        prog="babbler",
        description="A developmental robot that learns to pronounce vowels from Good / None / Bad rewards.",
    )
    parser.add_argument("--version", action="version", version=f"babbler {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    bench = commands.add_parser("bench", help="measure speed and quality (prints JSON with --json)")
    bench_commands = bench.add_subparsers(dest="bench_command", metavar="BENCHMARK", required=True)
    _register_all("babbler.bench", bench_commands)

    _register_all("babbler.cli.commands", commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``babbler`` script; returns the process exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except BabblerError as error:  # a refusal in plain words: the message, never a traceback
        print(f"babbler {args.command}: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
