"""``babbler bench store``: the cost of one store call the live server makes per tick and per reward.

Each measured call is one committed transaction on a fresh database, as the server makes
them (durability ``"rewards"``: a tick's commit does not wait for the disk; a reward's is
followed by :meth:`~babbler.store.Store.make_durable`). Times are wall-clock per call.
The module runs as a script too (``python backend/babbler/bench/store.py URL``), so the same
measurement can be taken with an older checkout of the store on ``PYTHONPATH``.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

_HL = ("f0", "oq", "tl", "ap", "f1", "f2", "f3", "b1", "b2", "b3")


def register(benchmarks: argparse._SubParsersAction) -> None:
    parser = benchmarks.add_parser("store", help="time record_tick and record_reward per call")
    _arguments(parser)
    parser.set_defaults(func=run)


def _arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--db", default=None, help="database URL (default: a new SQLite file in a temporary dir)")
    parser.add_argument("--calls", type=int, default=2000, help="ticks (and as many rewards) measured")
    parser.add_argument("--growth", action="store_true", help="instead: bytes per robot-hour of a robot taught at "
                        "1 s ticks (babbler.bench.store_growth)")
    parser.add_argument("--minutes", type=float, default=30.0, help="--growth: simulated minutes (default 30)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _open(url: str):
    """The store at ``url`` as the server opens it, with this checkout's API or the one before the seam."""
    import babbler.store as store_module

    if hasattr(store_module, "open_store"):
        store = store_module.open_store(url, durability="rewards")
        return store, store.make_durable
    from babbler.server.durability import WalSync  # the store before the seam: SQLite only

    path = url.removeprefix("sqlite:///")
    wal = WalSync(path)
    return store_module.Store(path, synchronous="NORMAL"), wal.sync


def measure(url: str, calls: int) -> dict[str, float]:
    """Median and p99 milliseconds of ``record_tick`` and of ``record_reward`` + durability."""
    from babbler import learners
    from babbler.store import TickRecord

    store, durable = _open(url)
    rng = np.random.default_rng(0)
    robot = store.create_robot("bench", learners.DEFAULT, "man", {})
    session = store.start_session(robot, "st1", {})
    ticks, rewards = [], []
    for tick in range(calls):
        record = TickRecord(session, robot, tick, tick % 50, tick % 50 == 0,
                            rng.standard_normal(725).astype(np.float32), rng.random(10),
                            {name: float(value) for name, value in zip(_HL, rng.random(10))}, "st1", "a", 0.5,
                            float(tick))
        start = time.perf_counter()
        utterance = store.record_tick(record)
        middle = time.perf_counter()
        store.record_reward(utterance, "good", "bench", float(tick), True)
        durable()
        ticks.append(middle - start)
        rewards.append(time.perf_counter() - middle)
    store.close()
    ms = {name: np.asarray(values) * 1000.0 for name, values in (("tick", ticks), ("reward", rewards))}
    return {f"{name}_{q}_ms": round(float(np.percentile(values, p)), 3)
            for name, values in ms.items() for q, p in (("p50", 50), ("p99", 99))}


def run(args: argparse.Namespace) -> int:
    with tempfile.TemporaryDirectory() as scratch:
        url = args.db or f"sqlite:///{Path(scratch) / 'bench.sqlite3'}"
        if getattr(args, "growth", False):
            from babbler.bench.store_growth import measure_growth

            figures = measure_growth(url, args.minutes)
        else:
            figures = {"db": url.split("@")[-1], "calls": args.calls, **measure(url, args.calls)}
    print(json.dumps(figures) if args.json else "\n".join(f"{k}: {v}" for k, v in figures.items()))
    return 0


if __name__ == "__main__":
    main = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    _arguments(main)
    sys.exit(run(main.parse_args()))
