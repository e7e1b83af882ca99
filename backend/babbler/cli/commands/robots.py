"""``babbler robots list|delete``: the robots in a database."""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path
from typing import TYPE_CHECKING

from babbler.paths import DEFAULT_DB

if TYPE_CHECKING:
    from babbler.store import Store


def register(commands: argparse._SubParsersAction) -> None:
    parser = commands.add_parser("robots", help="list or delete the robots in the database")
    actions = parser.add_subparsers(dest="robots_command", metavar="ACTION", required=True)

    listing = actions.add_parser("list", help="one line per robot (id, name, learner, voice, ticks, contexts)")
    listing.add_argument("--json", action="store_true", help="print a JSON list instead of a table")
    add_db_argument(listing)
    listing.set_defaults(func=run_list)

    delete = actions.add_parser("delete", help="delete a robot with all its sessions, utterances and checkpoints")
    delete.add_argument("robot", type=int, metavar="ID", help="the robot's id (see `babbler robots list`)")
    add_db_argument(delete)
    delete.set_defaults(func=run_delete)


def add_db_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--db", default=str(DEFAULT_DB), help="SQLite database (default data/babbler.sqlite3) "
                        "or a postgresql://… URL")


def open_database(where: str | Path, *, create: bool = False) -> Store:
    """Open the database at ``where`` (a path or a URL); a missing SQLite file (unless ``create``) is a
    UsageError, an unusable database a :class:`~babbler.store.StoreError` (the command line prints both)."""
    from babbler.cli import UsageError
    from babbler.store import open_store

    is_url = "://" in str(where)
    if not create and not is_url and not Path(where).exists():
        raise UsageError(f"no database at {where}")
    return open_store(str(where) if is_url else Path(where))


def run_list(args: argparse.Namespace) -> int:
    with open_database(args.db) as store:
        robots = store.list_robots()
    if args.json:
        print(json.dumps([dataclasses.asdict(robot) for robot in robots], indent=2))
        return 0
    if not robots:
        print(f"no robots in {args.db}")
        return 0
    rows = [("ID", "NAME", "LEARNER", "VOICE", "TICKS", "CONTEXTS", "CREATED")]
    for robot in robots:
        created = time.strftime("%Y-%m-%d %H:%M", time.localtime(robot.created_at))
        counts = (str(robot.ticks), str(robot.contexts))
        rows.append((str(robot.id), robot.name, robot.learner, robot.voice, *counts, created))
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    for row in rows:
        print("  ".join(cell.ljust(width) for cell, width in zip(row, widths)).rstrip())
    return 0


def run_delete(args: argparse.Namespace) -> int:
    with open_database(args.db) as store:
        name = store.get_robot(args.robot).name
        store.delete_robot(args.robot)
    print(f"deleted robot {args.robot} ({name})")
    return 0
