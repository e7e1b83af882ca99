"""``babbler brain export|import``: a robot's brain as one safe file (JSON + arrays, never pickle)."""

from __future__ import annotations

import argparse
from pathlib import Path

from babbler.cli.commands.robots import add_db_argument, open_database


def register(commands: argparse._SubParsersAction) -> None:
    parser = commands.add_parser("brain", help="export a robot's brain to a file, or import one as a new robot")
    actions = parser.add_subparsers(dest="brain_command", metavar="ACTION", required=True)

    export = actions.add_parser("export", help="write a robot's newest checkpoint and metadata to FILE")
    export.add_argument("--robot", type=int, required=True, metavar="ID", help="the robot's id")
    export.add_argument("-o", "--output", type=Path, required=True, metavar="FILE", help="the brain file to write")
    add_db_argument(export)
    export.set_defaults(func=run_export)

    load = actions.add_parser("import", help="create a new robot from a brain file; prints its id")
    load.add_argument("file", type=Path, metavar="FILE", help="a file written by `babbler brain export`")
    load.add_argument("--name", default=None, help="the new robot's name (default: the name in the file)")
    add_db_argument(load)
    load.set_defaults(func=run_import)


def run_export(args: argparse.Namespace) -> int:
    from babbler.cli import UsageError

    with open_database(args.db) as store:
        try:
            store.export_brain(args.robot, args.output)
        except OSError as error:
            raise UsageError(f"cannot write {args.output}: {error.strerror or error}") from None
    print(f"exported robot {args.robot} to {args.output}")
    return 0


def run_import(args: argparse.Namespace) -> int:
    from babbler.cli import UsageError

    # The brain's deep check, when the brain package provides one.
    try:
        from babbler.brain import validate_brain_tree
    except ImportError:
        validate_brain_tree = None

    with open_database(args.db, create=True) as store:
        try:
            robot_id = store.import_brain(args.file, name=args.name, validate=validate_brain_tree)
        except ValueError as error:  # a BrainFileError, or a bad --name
            raise UsageError(f"{args.file}: {error}") from None
    print(robot_id)
    return 0
