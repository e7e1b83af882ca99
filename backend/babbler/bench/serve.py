"""``babbler bench serve``: a classroom on one server — many robots, each taught over its own socket.

Bounded in clients and in time (it stops by itself): it starts ``python -m babbler serve`` (or
``--instances`` of them on one database) on free loopback ports with tokens required, creates
``--clients`` robots with the host token, connects one simulated browser per robot over a real
WebSocket (microphone frames of a looping vowel, a random reward for every utterance), and after
``--seconds`` reads the servers' metrics and stops them. It prints JSON: tick and state times as
the server measures them, reward acknowledgement times at the client, errors, the server's
memory over time (``memory_flat``: a slope of at most :data:`FLAT_MB_PER_MIN` after the memory
warm-up) and CPU. Every field, the several-instance mode and ``--profile``:
``docs/reference/bench-serve.md``.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import secrets
import struct
import subprocess
import sys
import tempfile
import time
from contextlib import ExitStack
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from babbler.bench._common import free_port, percentiles_ms, request_json as _request, start_server, stop_server
from babbler.server.metrics import rss_mb

_HEADER = struct.Struct("<4sIII")
MIC_RATE = 48000
CHUNK_SECONDS = 0.1
VOWELS = ("a", "i", "u", "ae", "e")
MAX_CLIENTS = 200
MAX_SECONDS = 3600
MAX_INSTANCES = 8
FLAT_MB_PER_MIN = 1.0  # memory_flat: RSS growth after the memory warm-up at most this (MiB a minute)


def register(benchmarks: argparse._SubParsersAction) -> None:
    parser = benchmarks.add_parser("serve", help="a classroom on one real server: N robots taught at once "
                                   "(tick and ack p50/p99, errors, memory)")
    parser.add_argument("--clients", type=int, default=30, help="robots, one simulated page each (default 30)")
    parser.add_argument("--seconds", type=float, default=60.0, help="length of the run (default 60)")
    parser.add_argument("--warmup", type=float, default=None,
                        help="seconds left out of the timings at the start (default: min(10, seconds / 4))")
    parser.add_argument("--memory-warmup", type=float, default=None,
                        help="seconds before the memory growth is measured (rss_warm_mb; default: "
                             "min(60, seconds / 4))")
    parser.add_argument("--learner", default="default")
    parser.add_argument("--instances", type=int, default=1, help="servers sharing one database (default 1)")
    parser.add_argument("--db", default=None, help="database URL, or 'postgresql' for a throwaway PostgreSQL server "
                        "(default: a new SQLite file for one instance, a throwaway PostgreSQL server for several)")
    parser.add_argument("--profile", type=Path, default=None, help="write each instance's CPU profile here")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)


def _children(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (from /proc)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            if int(stat.read_text().rsplit(")", 1)[1].split()[1]) == pid:
                found.append(int(stat.parent.name))
        except (OSError, ValueError, IndexError):
            continue
    return found


def _tree_cpu_seconds(pid: int) -> float | None:
    """CPU seconds of ``pid`` and of its children now alive (PostgreSQL's backends)."""
    total = _cpu_seconds(pid)
    if total is None:
        return None
    return total + sum(_cpu_seconds(child) or 0.0 for child in _children(pid))


def _cpu_seconds(pid: int) -> float | None:
    """User + system CPU seconds of process ``pid`` so far (/proc/PID/stat), None if unknown."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return None


def _vowel_chunks(vowel: str, seed: int) -> list[bytes]:
    """One second of ``vowel`` (a man's voice) at 48 kHz, as ten 0.1 s microphone frames."""
    from scipy.signal import resample_poly

    from babbler.body import Body
    from babbler.server.protocol import KIND_MICROPHONE, encode_audio

    body = Body("man")
    audio = body.render_prompt(vowel, "man", np.random.default_rng(seed), 0.0).astype(np.float64)
    at_48k = resample_poly(audio, 640, 147)[:MIC_RATE]
    at_48k *= 0.3 / max(1e-9, float(np.max(np.abs(at_48k))))
    step = int(MIC_RATE * CHUNK_SECONDS)
    return [encode_audio(KIND_MICROPHONE, 0, MIC_RATE, at_48k[i : i + step]) for i in range(0, MIC_RATE, step)]


@dataclass
class _Client:
    """One simulated page and what it saw."""

    robot_id: int
    token: str
    chunks: list[bytes]
    rng: np.random.Generator
    measure_from: float
    acks: list[float] = field(default_factory=list)  # seconds, rewards sent after the warm-up
    sent: dict[int, tuple[float, bool]] = field(default_factory=dict)  # request id -> (sent at, measured)
    utterances: int = 0
    rewards: int = 0
    frames_sent: int = 0
    error_messages: int = 0
    failed: int = 0
    unexpected_closes: int = 0
    errors_seen: list[str] = field(default_factory=list)
    stopping: bool = False


async def _client(url: str, client: _Client, stop_at: float, drain_until: float) -> None:
    import websockets

    try:
        ws = await websockets.connect(url, max_size=None, open_timeout=30, compression=None)
    except Exception as error:  # refused, timed out
        client.failed += 1
        client.errors_seen.append(f"connect: {error}")
        return
    try:
        await ws.send(json.dumps({"type": "hello", "protocol": 1, "token": client.token}))
        welcome = json.loads(await asyncio.wait_for(ws.recv(), 30))
        if welcome.get("type") != "welcome":
            client.failed += 1
            client.errors_seen.append(f"hello answered with {welcome}")
            return

        async def speak() -> None:
            start = time.monotonic()
            index = 0
            while time.monotonic() < stop_at:
                await ws.send(client.chunks[index % len(client.chunks)])
                client.frames_sent += 1
                index += 1
                await asyncio.sleep(max(0.0, start + index * CHUNK_SECONDS - time.monotonic()))

        async def listen() -> None:
            request = 0
            while True:
                message = await ws.recv()
                now = time.perf_counter()
                if isinstance(message, bytes):
                    _, kind, utterance_id, _ = _HEADER.unpack_from(message)
                    if kind != 0:
                        continue
                    client.utterances += 1
                    if time.monotonic() >= stop_at:
                        continue
                    request += 1
                    label = ("good", "none", "bad")[int(client.rng.integers(3))]
                    client.sent[request] = (time.perf_counter(), time.monotonic() >= client.measure_from)
                    client.rewards += 1
                    await ws.send(json.dumps({"type": "reward", "utterance_id": utterance_id, "label": label,
                                              "request_id": request}))
                    continue
                data = json.loads(message)
                if data.get("type") == "ack":
                    sent = client.sent.pop(data.get("request_id"), None)
                    if sent is not None and sent[1]:
                        client.acks.append(now - sent[0])
                elif data.get("type") == "error":
                    client.error_messages += 1
                    client.errors_seen.append(f"{data.get('code')}: {data.get('message')}")

        speaker = asyncio.create_task(speak())
        listener = asyncio.create_task(listen())
        await asyncio.wait([listener], timeout=max(0.0, stop_at - time.monotonic()))
        if not listener.done():
            while client.sent and time.monotonic() < drain_until:  # the last acks
                await asyncio.wait([listener], timeout=0.05)
                if listener.done():
                    break
        client.stopping = True
        for task in (speaker, listener):
            task.cancel()
        results = await asyncio.gather(speaker, listener, return_exceptions=True)
        for result in results:
            if isinstance(result, Exception) and not isinstance(result, asyncio.CancelledError):
                client.unexpected_closes += 1
                client.errors_seen.append(f"socket: {type(result).__name__}: {result}")
    except Exception as error:
        client.unexpected_closes += 1
        client.errors_seen.append(f"socket: {type(error).__name__}: {error}")
    finally:
        await ws.close()


def _start_server(folder: Path, port: int, host_token: str, db: str, name: str = "server",
                  profile_to: Path | None = None) -> tuple[subprocess.Popen, Path]:
    env = {"BABBLER_HOST_TOKEN": host_token, "BABBLER_REQUIRE_TOKENS": "true",
           "BABBLER_FRONTEND_DIST": str(folder / "no-page")}
    if profile_to is not None:
        env["BABBLER_PROFILE_TO"] = str(profile_to)
    return start_server(folder, port, db, env, name)


def _memory(samples: list[tuple[float, float]], memory_warmup: float) -> dict[str, Any]:
    """rss_warm_mb, rss_max_mb, rss_growth_mb_per_min and memory_flat from (seconds, MiB) samples."""
    after = [(t, mb) for t, mb in samples if t >= memory_warmup]
    growth = None
    if len(after) >= 3 and after[-1][0] - after[0][0] >= 5.0:
        t, mb = np.array(after).T
        growth = round(float(np.polyfit(t / 60.0, mb, 1)[0]), 2)
    return {"rss_warm_mb": after[0][1] if after else None,
            "rss_max_mb": max((mb for _, mb in samples), default=None),
            "rss_growth_mb_per_min": growth,
            "memory_flat": None if growth is None else bool(growth <= FLAT_MB_PER_MIN)}


async def _classroom(servers: list[tuple[str, int]], clients: list[_Client], seconds: float, warmup: float,
                     host_token: str, progress: bool, memory_warmup: float = 0.0,
                     db_pid: int | None = None) -> dict[str, Any]:
    """Teach ``clients`` (client *i* on server *i* mod N) for ``seconds``; each server is (base URL, pid).

    Returns the first server's metrics (memory figures of the first server), with ``instances``:
    every server's own metrics, and ``db_cpu_percent`` when ``db_pid`` is given.
    """
    start = time.monotonic()
    stop_at = start + seconds
    for client in clients:
        client.measure_from = start + warmup
    tasks = [asyncio.create_task(_client(
        f"{servers[i % len(servers)][0].replace('http://', 'ws://')}/ws/robots/{c.robot_id}", c, stop_at,
        stop_at + 3.0)) for i, c in enumerate(clients)]
    pid = servers[0][1]
    rss_start = cpu_start = None
    window = seconds - warmup
    instances: list[dict[str, Any]] = []
    samples: list[tuple[float, float]] = []  # (seconds since start, RSS MiB), one a second until the end
    next_report = start + 5.0
    while not all(task.done() for task in tasks):
        await asyncio.sleep(0.2)
        now = time.monotonic()
        if now < stop_at and (not samples or now - start >= samples[-1][0] + 1.0):
            rss = rss_mb(pid)
            if rss is not None:
                samples.append((now - start, rss))
        if rss_start is None and now >= start + warmup:
            rss_start = rss_mb(pid)
            cpu_start = (now, [_cpu_seconds(p) for _, p in servers],
                         None if db_pid is None else _tree_cpu_seconds(db_pid))
        if not instances and now >= stop_at:
            cpu_end = [_cpu_seconds(p) for _, p in servers]
            db_end = None if db_pid is None else _tree_cpu_seconds(db_pid)
            for k, (base, server_pid) in enumerate(servers):
                metrics = await asyncio.to_thread(_request, f"{base}/api/host/metrics?window={window:g}",
                                                  token=host_token)
                metrics["rss_end_mb"] = rss_mb(server_pid)
                if cpu_start is not None and cpu_start[1][k] is not None and cpu_end[k] is not None:
                    metrics["server_cpu_percent"] = round(100 * (cpu_end[k] - cpu_start[1][k]) / (now - cpu_start[0]),
                                                          1)
                instances.append(metrics)
            if cpu_start is not None and cpu_start[2] is not None and db_end is not None:
                instances[0]["db_cpu_percent"] = round(100 * (db_end - cpu_start[2]) / (now - cpu_start[0]), 1)
            if instances[0]["rss_end_mb"] is not None:
                samples.append((now - start, instances[0]["rss_end_mb"]))
        if progress and now >= next_report:
            next_report += 5.0
            print(f"bench serve: {now - start:5.1f} s, {len(clients)} clients on {len(servers)} instance(s): "
                  f"{sum(c.utterances for c in clients)} utterances, {sum(c.rewards for c in clients)} rewards, "
                  f"{sum(len(c.acks) for c in clients)} acks measured, "
                  f"{sum(c.error_messages + c.failed + c.unexpected_closes for c in clients)} errors, "
                  f"server RSS {rss_mb(pid)} MiB", file=sys.stderr, flush=True)
        if now > stop_at + 60:
            for task in tasks:
                task.cancel()
    await asyncio.gather(*tasks, return_exceptions=True)
    if not instances:
        for base, server_pid in servers:
            metrics = await asyncio.to_thread(_request, f"{base}/api/host/metrics?window={window:g}",
                                              token=host_token)
            metrics["rss_end_mb"] = rss_mb(server_pid)
            instances.append(metrics)
    summary = dict(instances[0])
    summary["instances"] = instances
    summary["rss_start_mb"] = rss_start
    summary.update(_memory(samples, memory_warmup))
    return summary


def _timings(instances: list[dict[str, Any]], kind: str) -> dict[str, Any]:
    """``kind``'s p50 (median over the instances), p99 and max (the worst instance's) and count (all)."""
    figures = [m.get(kind, {}) for m in instances]
    p50s = [f["p50_ms"] for f in figures if f.get("p50_ms") is not None]
    p99s = [f["p99_ms"] for f in figures if f.get("p99_ms") is not None]
    maxima = [f["max_ms"] for f in figures if f.get("max_ms") is not None]
    return {"p50_ms": float(np.median(p50s)) if p50s else None, "p99_ms": max(p99s, default=None),
            "max_ms": max(maxima, default=None), "count": sum(f.get("count") or 0 for f in figures)}


def measure(clients: int = 30, seconds: float = 60.0, warmup: float | None = None, learner: str = "default",
            progress: bool = False, memory_warmup: float | None = None, instances: int = 1,
            db: str | None = None, profile: Path | None = None) -> dict[str, Any]:
    """Run the classroom on ``instances`` servers sharing ``db``; returns the summary that ``--json`` prints."""
    if not 1 <= clients <= MAX_CLIENTS:
        raise ValueError(f"clients must be between 1 and {MAX_CLIENTS}, got {clients}")
    if not 2 <= seconds <= MAX_SECONDS:
        raise ValueError(f"seconds must be between 2 and {MAX_SECONDS}, got {seconds}")
    if not 1 <= instances <= MAX_INSTANCES:
        raise ValueError(f"instances must be between 1 and {MAX_INSTANCES}, got {instances}")
    if instances > 1 and db is not None and not db.startswith("postgres"):
        raise ValueError("several instances share a PostgreSQL database: pass --db postgresql://… or no --db")
    warmup = min(10.0, seconds / 4) if warmup is None else float(warmup)
    if not 0 <= warmup < seconds:
        raise ValueError(f"warmup must be in [0, seconds), got {warmup}")
    memory_warmup = min(60.0, seconds / 4) if memory_warmup is None else float(memory_warmup)
    if not 0 <= memory_warmup < seconds:
        raise ValueError(f"memory_warmup must be in [0, seconds), got {memory_warmup}")
    host_token = secrets.token_urlsafe(32)
    load = round(os.getloadavg()[0], 2)
    chunks = {vowel: _vowel_chunks(vowel, seed=i) for i, vowel in enumerate(VOWELS)}
    with tempfile.TemporaryDirectory(prefix="babbler-bench-serve-") as folder, ExitStack() as cleanup:
        postgres = None
        if (db is None and instances > 1) or db == "postgresql":
            from babbler.store.scratch_postgres import PostgresServer

            postgres = PostgresServer(durable=True).start()
            cleanup.callback(postgres.stop)
            db = postgres.new_database()
        db = db or str(Path(folder) / "bench.sqlite3")
        servers, logs = [], []
        for k in range(instances):
            port = free_port()
            process, log = _start_server(Path(folder), port, host_token, db, f"server{k}",
                                         None if profile is None else Path(f"{profile}.{k}"))
            cleanup.callback(stop_server, process)
            servers.append((f"http://127.0.0.1:{port}", process.pid))
            logs.append(log)
        base = servers[0][0]
        pages = []
        for i in range(clients):
            robot = _request(f"{base}/api/robots", "POST",  # creating needs the host (or class) token here
                             {"name": f"robot {i + 1}", "learner": learner, "seed": i}, token=host_token)
            pages.append(_Client(robot["id"], robot["token"], chunks[VOWELS[i % len(VOWELS)]],
                                 np.random.default_rng(i), 0.0))
        if progress:
            print(f"bench serve: {instances} server(s) (pids {[pid for _, pid in servers]}), {clients} robots "
                  f"created; {seconds:g} s of teaching ({warmup:g} s warm-up, {memory_warmup:g} s for memory)",
                  file=sys.stderr, flush=True)
        metrics = asyncio.run(_classroom(servers, pages, seconds, warmup, host_token, progress, memory_warmup,
                                         None if postgres is None else postgres.postmaster_pid()))
        cleanup.close()
        server_log = "".join(log.read_text(errors="replace") for log in logs)
    ack_p50, ack_p99, ack_max = percentiles_ms([a for c in pages for a in c.acks])
    detail = {
        "error_messages": sum(c.error_messages for c in pages),
        "failed_connections": sum(c.failed for c in pages),
        "unexpected_closes": sum(c.unexpected_closes for c in pages),
        "unacknowledged_rewards": sum(len(c.sent) for c in pages),
        "server_tracebacks": server_log.count("Traceback"),
    }
    seen = [text for c in pages for text in c.errors_seen][:10]
    tick, state = _timings(metrics["instances"], "tick"), _timings(metrics["instances"], "state")
    cpu = [m.get("server_cpu_percent") for m in metrics["instances"]]
    return {
        "clients": clients, "seconds": seconds, "warmup_s": warmup, "memory_warmup_s": memory_warmup,
        "learner": learner, "instances": instances, "database": "postgresql" if db.startswith("postgres") else "sqlite",
        "tick_p50_ms": tick["p50_ms"], "tick_p99_ms": tick["p99_ms"], "tick_max_ms": tick["max_ms"],
        "ticks": tick["count"],
        "state_p50_ms": state["p50_ms"], "state_p99_ms": state["p99_ms"],
        "ack_p50_ms": ack_p50, "ack_p99_ms": ack_p99, "ack_max_ms": ack_max,
        "acks": sum(len(c.acks) for c in pages),
        "rewards_sent": sum(c.rewards for c in pages), "utterances": sum(c.utterances for c in pages),
        "mic_frames_sent": sum(c.frames_sent for c in pages),
        "errors": sum(detail.values()), "error_detail": detail, "errors_seen": seen,
        "limits_hit": metrics.get("limits", {}),
        "rss_start_mb": metrics.get("rss_start_mb"), "rss_warm_mb": metrics.get("rss_warm_mb"),
        "rss_end_mb": metrics.get("rss_end_mb"), "rss_max_mb": metrics.get("rss_max_mb"),
        "rss_growth_mb_per_min": metrics.get("rss_growth_mb_per_min"), "memory_flat": metrics.get("memory_flat"),
        "server_cpu_percent": None if None in cpu else round(sum(cpu), 1),
        "db_cpu_percent": metrics.get("db_cpu_percent"), "loadavg_1m": load,
        "per_instance": [{"tick_p50_ms": m.get("tick", {}).get("p50_ms"), "tick_p99_ms": m.get("tick", {}).get("p99_ms"),
                          "ticks": m.get("tick", {}).get("count"), "server_cpu_percent": m.get("server_cpu_percent")}
                         for m in metrics["instances"]],
    }


def run(args: argparse.Namespace) -> int:
    from babbler.cli import UsageError

    try:
        summary = measure(args.clients, args.seconds, args.warmup, args.learner, progress=True,
                          memory_warmup=args.memory_warmup, instances=args.instances, db=args.db,
                          profile=args.profile)
    except ValueError as error:
        raise UsageError(str(error)) from None
    flat = {True: "flat", False: "NOT flat", None: "flatness unknown"}[summary["memory_flat"]]
    memory = (f"server RSS {summary['rss_start_mb']} -> {summary['rss_warm_mb']} (after "
              f"{summary['memory_warmup_s']:g} s) -> {summary['rss_end_mb']} MiB, "
              f"{summary['rss_growth_mb_per_min']} MiB/min after the warm-up: {flat} "
              f"(at most {FLAT_MB_PER_MIN:g} MiB/min)")
    print(f"bench serve: {memory}", file=sys.stderr, flush=True)
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"{summary['clients']} clients for {summary['seconds']:g} s: tick p50 {summary['tick_p50_ms']} ms, "
              f"p99 {summary['tick_p99_ms']} ms; ack p50 {summary['ack_p50_ms']} ms, p99 {summary['ack_p99_ms']} ms; "
              f"{summary['errors']} errors; {memory}")
    return 0
