"""Can a stranger on the classroom network lock the class out? Measured on a real server.

Runs the "hello" group of ``babbler bench attack`` (:func:`babbler.bench.attack_sockets.silent`)
with ``--sockets`` WebSockets that never say hello, opened at once from this machine's LAN address
(not loopback, so per-address limits apply) on ``babbler serve --host 0.0.0.0`` (tokens required);
meanwhile a student's page and the host page connect over loopback and must be welcomed.
Run: ``PYTHONPATH=backend python results/harden/lockout_probe.py``.
"""

from __future__ import annotations

import argparse
from functools import partial

from babbler.bench.attack import run_attacks, table
from babbler.bench.attack_sockets import silent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sockets", type=int, default=300)
    args = parser.parse_args()
    print(table(run_attacks(("hello",), attacks={"hello": partial(silent, sockets=args.sockets)})))


if __name__ == "__main__":
    main()
