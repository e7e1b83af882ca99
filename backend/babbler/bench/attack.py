"""``babbler bench attack``: the attacks of the security review, run against a real server.

Starts ``python -m babbler serve --host 0.0.0.0`` with tokens required (a classroom server) on
a temporary database and a free port, creates a student's robot with the class token, then runs
every attack of :data:`GROUPS` in turn — from the machine's LAN address where a limit is per
address (loopback is exempt from those), else over loopback — and prints one row per attack:
what was expected, what was observed, and whether the server held. After the attacks, the
student's robot must still tick and the host must still get in. Exits 1 when anything did not
hold. The attacks and their bounds: ``docs/security.md``.
"""

from __future__ import annotations

import argparse
import json
import secrets
import sys
import tempfile
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path

from babbler.bench._common import free_port
from babbler.bench.attack_kit import Outcome, Target, lan_address
from babbler.bench.server_process import request_json, start_server, stop_server

__all__ = ["GROUPS", "register", "run_attacks", "table"]


def _groups() -> dict[str, Callable[[Target], list[Outcome]]]:
    from babbler.bench import attack_requests, attack_sockets

    return {**attack_requests.GROUPS, **attack_sockets.GROUPS}


GROUPS = tuple(_groups())  # the attack groups, in the order they run


def run_attacks(groups: tuple[str, ...] = GROUPS, folder: Path | None = None,
                attacks: dict[str, Callable[[Target], list[Outcome]]] | None = None) -> list[Outcome]:
    """Start a server, run the attacks of ``groups`` on it, check it still serves, stop it.

    Args:
        groups: names of :data:`GROUPS`, run in this order.
        folder: where the server's database and log go (default: a temporary folder).
        attacks: groups to run instead of the registered ones of the same name (a variant's parameters).
    """
    with tempfile.TemporaryDirectory() as scratch:
        where = folder or Path(scratch)
        port, host_token = free_port(), secrets.token_urlsafe(32)
        process, log = start_server(where, port, host_token, str(where / "attack.sqlite3"), "attack",
                                    host="0.0.0.0")
        try:
            base = f"http://127.0.0.1:{port}"
            class_token = request_json(f"{base}/api/host/class-link", token=host_token)["token"]
            student = request_json(f"{base}/api/robots", "POST", {"name": "Student", "seed": 1}, class_token)
            target = Target(port, lan_address(), host_token, class_token, student, process.pid)
            outcomes: list[Outcome] = []
            chosen = {**_groups(), **(attacks or {})}
            for name in groups:
                outcomes.extend(chosen[name](target))
            from babbler.bench.attack_sockets import still_serving

            outcomes.extend(still_serving(target))
            if process.poll() is not None:
                outcomes.append(Outcome("the server process", "alive", f"exited with {process.returncode}", False))
            return outcomes
        finally:
            stop_server(process)


def table(outcomes: list[Outcome]) -> str:
    """The outcomes as a fixed-width table: attack, expected, observed, held."""
    head = ("attack", "expected", "observed", "held")
    rows = [head] + [(o.attack, o.expected, o.observed, "yes" if o.held else "NO") for o in outcomes]
    widths = [min(60, max(len(row[i]) for row in rows)) for i in range(3)]
    return "\n".join("  ".join(cell.ljust(width) for cell, width in zip(row[:3], widths)) + "  " + row[3]
                     for row in rows)


def register(benchmarks: argparse._SubParsersAction) -> None:
    parser = benchmarks.add_parser("attack", help="run the security review's attacks on a real server and print "
                                   "what held (exit 1 if anything did not)")
    parser.add_argument("--only", nargs="+", choices=GROUPS, default=list(GROUPS), metavar="GROUP",
                        help=f"attack groups to run (default all: {', '.join(GROUPS)})")
    parser.add_argument("--json", action="store_true", help="print one JSON list")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    outcomes = run_attacks(tuple(args.only))
    print(json.dumps([asdict(o) for o in outcomes]) if args.json else table(outcomes))
    failed = [o.attack for o in outcomes if not o.held]
    if not args.json:
        print(f"\n{len(outcomes) - len(failed)} of {len(outcomes)} held" + (f"; not: {', '.join(failed)}" if failed else ""),
              file=sys.stderr if failed else sys.stdout)
    return 1 if failed else 0
