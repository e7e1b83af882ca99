"""Small helpers the benchmarks share: a free loopback port, a real server as a subprocess, JSON over HTTP,
millisecond percentiles, a process pool."""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Callable, Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits


def free_port() -> int:
    """A TCP port on 127.0.0.1 that is free now (the OS picks it)."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def request_json(url: str, method: str = "GET", body: Any = None, token: str | None = None) -> Any:
    """The JSON answer of ``method url`` with ``body`` sent as JSON (and a bearer ``token``); raises OSError."""
    headers = {"Content-Type": "application/json"}
    if token:
        headers["Authorization"] = f"Bearer {token}"
    data = None if body is None else json.dumps(body).encode()
    request = urllib.request.Request(url, method=method, headers=headers, data=data)
    with urllib.request.urlopen(request, timeout=30) as response:
        return json.loads(response.read())


def start_server(folder: Path, port: int, db: str, env: dict[str, str], name: str = "server"
                 ) -> tuple[subprocess.Popen, Path]:
    """``python -m babbler serve`` on 127.0.0.1:``port`` with database ``db`` and the ``BABBLER_*`` variables of
    ``env``, its output in ``folder/<name>.log``; returns once ``/api/health`` answers (RuntimeError after 60 s)."""
    log = folder / f"{name}.log"
    with log.open("wb") as out:
        process = subprocess.Popen([sys.executable, "-m", "babbler", "serve", "--host", "127.0.0.1", "--port",
                                    str(port), "--db", db],
                                   stdout=out, stderr=subprocess.STDOUT,
                                   env={**os.environ, "PYTHONUNBUFFERED": "1", **env})
    deadline = time.monotonic() + 60
    while True:
        if process.poll() is not None:
            raise RuntimeError(f"the server exited with code {process.returncode}:\n{log.read_text()[-2000:]}")
        try:
            request_json(f"http://127.0.0.1:{port}/api/health")
            return process, log
        except OSError:
            if time.monotonic() > deadline:
                process.kill()
                raise RuntimeError("the server did not answer within 60 s") from None
            time.sleep(0.1)


def stop_server(process: subprocess.Popen) -> None:
    """SIGTERM (the server checkpoints its robots), then SIGKILL if it has not exited within 30 s."""
    if process.poll() is None:
        process.send_signal(signal.SIGTERM)
        try:
            process.wait(30)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(10)


def percentiles_ms(seconds: Sequence[float]) -> tuple[float | None, float | None, float | None]:
    """(p50, p99, max) of durations given in seconds, in milliseconds rounded to 0.01; Nones if empty."""
    if len(seconds) == 0:
        return None, None, None
    ms = np.asarray(seconds, dtype=np.float64) * 1000.0
    return (round(float(np.percentile(ms, 50)), 2), round(float(np.percentile(ms, 99)), 2),
            round(float(ms.max()), 2))


def _one_blas_thread() -> None:
    threadpool_limits(1)


def map_unordered(function: Callable[[Any], Any], tasks: Iterable[Any], jobs: int) -> Iterator[Any]:
    """``function(task)`` for every task, as they finish: in-process if ``jobs == 1``, else on ``jobs`` processes
    (forked where the platform can, so the workers start without re-importing).

    Each worker keeps BLAS to one thread: the episodes are the parallelism, and BLAS threads competing
    with the other workers for the same cores made small matrix products ten times slower.
    """
    if jobs == 1:
        with threadpool_limits(1):
            for task in tasks:
                yield function(task)
        return
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    with multiprocessing.get_context(method).Pool(jobs, initializer=_one_blas_thread) as pool:
        yield from pool.imap_unordered(function, tasks)
