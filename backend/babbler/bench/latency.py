"""``babbler bench latency``: from a reward click to the next utterance, on a real server.

Starts the app with uvicorn on a free loopback port (in a thread of this process, with a
fresh database in a temporary folder), creates a robot, and connects to it with the
``websockets`` client library like a page: hello, human teacher, turn-taking pacing. Then,
``--rewards`` times: wait for an utterance frame (kind 0), send a reward for it, and wait
for the next utterance frame.

Two numbers per reward:

- **server**: inside the server, from receiving the RewardMessage to the next utterance's
  binary frame handed to the socket (the live session's own probe);
- **round trip**: at the client, from sending the reward to receiving that frame (adds
  the loopback network and the client's own work).

The robot hears silence (no microphone), so every utterance comes from one context.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import struct
import tempfile
import threading
import time
import urllib.request
from pathlib import Path
from typing import Any

from babbler.bench._common import free_port, percentiles_ms

_HEADER = struct.Struct("<4sIII")


def register(benchmarks: argparse._SubParsersAction) -> None:
    parser = benchmarks.add_parser("latency", help="reward -> next utterance latency on a real server (p50/p99)")
    parser.add_argument("--rewards", type=int, default=50, help="rewards sent (default 50)")
    parser.add_argument("--learner", default="default")
    parser.add_argument("--timeout", type=float, default=30.0, help="seconds to wait for any one frame")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)


def _percentiles(values: list[float]) -> dict[str, float | None]:
    return dict(zip(("p50_ms", "p99_ms", "max_ms"), percentiles_ms(values), strict=True))


async def _drive(url: str, rewards: int, timeout: float, probe: Any) -> tuple[list[float], list[float]]:
    import websockets

    async def next_utterance(ws: Any) -> int:
        while True:
            message = await asyncio.wait_for(ws.recv(), timeout)
            if isinstance(message, bytes):
                _, kind, utterance_id, _ = _HEADER.unpack_from(message)
                if kind == 0:
                    return int(utterance_id)

    round_trips = []
    async with websockets.connect(url, max_size=None) as ws:
        await ws.send(json.dumps({"type": "hello", "protocol": 1}))
        await ws.send(json.dumps({"type": "teacher", "mode": "human"}))
        await ws.send(json.dumps({"type": "pacing", "mode": "turn-taking", "tick_seconds": 0.1}))
        utterance = await next_utterance(ws)
        labels = ("good", "none", "bad")
        for i in range(rewards):
            sent = time.perf_counter()
            await ws.send(json.dumps({"type": "reward", "utterance_id": utterance, "label": labels[i % 3]}))
            utterance = await next_utterance(ws)
            round_trips.append(time.perf_counter() - sent)
        await asyncio.sleep(0.2)  # let the server's probe see the last frame sent
        server_side = probe()
    return round_trips, server_side


def measure(rewards: int = 50, learner: str = "default", timeout: float = 30.0) -> dict[str, Any]:
    """Run the measurement; returns the summary that ``--json`` prints."""
    import uvicorn

    from babbler.server.app import create_app
    from babbler.server.settings import Settings

    with tempfile.TemporaryDirectory() as folder:
        port = free_port()
        settings = Settings(port=port, db_path=Path(folder) / "bench.sqlite3", frontend_dist=Path(folder) / "none",
                            pacing="turn-taking", tick_seconds=0.1, max_messages_per_second=1000)
        app = create_app(settings)
        server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning",
                                               lifespan="on"))
        thread = threading.Thread(target=server.run, name="bench-server", daemon=True)
        thread.start()
        try:
            deadline = time.monotonic() + 30.0
            while not server.started:
                if time.monotonic() > deadline or not thread.is_alive():
                    raise RuntimeError("the server did not start")
                time.sleep(0.02)
            request = urllib.request.Request(
                f"http://127.0.0.1:{port}/api/robots", method="POST", headers={"Content-Type": "application/json"},
                data=json.dumps({"name": "bench", "learner": learner, "seed": 0}).encode())
            with urllib.request.urlopen(request, timeout=30) as response:
                robot_id = json.loads(response.read())["id"]

            def probe() -> list[float]:
                session = app.state.hub.get(robot_id)
                return [] if session is None else list(session.latencies)

            round_trips, server_side = asyncio.run(
                _drive(f"ws://127.0.0.1:{port}/ws/robots/{robot_id}", rewards, timeout, probe))
        finally:
            server.should_exit = True
            thread.join(timeout=30)
    return {
        "rewards": rewards,
        "learner": learner,
        "server": {"count": len(server_side), **_percentiles(server_side[-rewards:])},
        "round_trip": {"count": len(round_trips), **_percentiles(round_trips)},
    }


def run(args: argparse.Namespace) -> int:
    if args.rewards < 1:
        from babbler.cli import UsageError

        raise UsageError("--rewards must be >= 1")
    summary = measure(args.rewards, args.learner, args.timeout)
    if args.json:
        print(json.dumps(summary))
    else:
        s, r = summary["server"], summary["round_trip"]
        print(f"reward -> next utterance over {summary['rewards']} rewards: server p50 {s['p50_ms']} ms, "
              f"p99 {s['p99_ms']} ms; round trip p50 {r['p50_ms']} ms, p99 {r['p99_ms']} ms")
    return 0
