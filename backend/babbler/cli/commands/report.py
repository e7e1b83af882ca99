"""``babbler report``: a self-contained HTML page of what a robot learned (thesis chapter 6 figures)."""

from __future__ import annotations

import argparse
from pathlib import Path

from babbler.cli.commands.robots import add_db_argument, open_database


def register(commands: argparse._SubParsersAction) -> None:
    parser = commands.add_parser(
        "report", help="write an HTML report of a robot (learning per vowel, action trajectory, vowel chart)",
        description="Write one self-contained HTML page (plotly inline, opens offline) with the robot's "
                    "learning per vowel (how each answer sounds: Bark to the vowel, and what it is heard as), "
                    "the PCA trajectory of its actions and its final answers on the F1-F2 chart over Peterson & Barney's speakers.",
    )
    parser.add_argument("--robot", type=int, required=True, metavar="ID", help="the robot's id (babbler robots list)")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="FILE", help="the HTML file to write")
    add_db_argument(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from babbler.cli import UsageError
    from babbler.report import write_report

    if args.output.is_dir():
        raise UsageError(f"{args.output} is a directory; give a file name such as report.html")
    with open_database(args.db) as store:
        try:
            path = write_report(store, args.robot, args.output)
        except OSError as error:
            raise UsageError(f"cannot write {args.output}: {error.strerror or error}") from None
    print(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB) for robot {args.robot}")
    return 0
