"""A real ``python -m babbler serve`` in a child process, for the benchmarks that measure one over sockets."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path
from typing import Any

__all__ = ["request_json", "start_server", "stop_server"]

START_SECONDS = 60.0


def request_json(url: str, method: str = "GET", body: Any = None, token: str | None = None) -> Any:
    """The JSON answer of one request (``body`` sent as JSON, ``token`` as a bearer); raises on HTTP errors."""
    headers = {"Content-Type": "application/json"}
    if token:
        headers["Authorization"] = f"Bearer {token}"
    data = None if body is None else json.dumps(body).encode()
    request = urllib.request.Request(url, method=method, headers=headers, data=data)
    with urllib.request.urlopen(request, timeout=30) as response:
        return json.loads(response.read())


def start_server(folder: Path, port: int, host_token: str | None, db: str, name: str = "server",
                 profile_to: Path | None = None, host: str = "127.0.0.1",
                 env: dict[str, str] | None = None) -> tuple[subprocess.Popen, Path]:
    """Start a server on ``host:port`` and wait until it answers on loopback.

    Args:
        folder: where its log (``{name}.log``) goes.
        port: its TCP port.
        host_token: its ``BABBLER_HOST_TOKEN``, with tokens required; None: an open server (the page's
            default on loopback).
        db: its ``--db`` (a SQLite path or a database URL).
        name: the log's name.
        profile_to: where it writes its CPU profile (``BABBLER_PROFILE_TO``), if anywhere.
        host: the address it binds (``0.0.0.0`` to be reached on the machine's LAN address too).
        env: more ``BABBLER_*`` settings.

    Returns:
        The process and its log's path.
    """
    log = folder / f"{name}.log"
    tokens = {} if host_token is None else {"BABBLER_HOST_TOKEN": host_token, "BABBLER_REQUIRE_TOKENS": "true"}
    child_env = {**os.environ, **tokens, "BABBLER_FRONTEND_DIST": str(folder / "no-page"), "PYTHONUNBUFFERED": "1",
                 **(env or {})}
    if profile_to is not None:
        child_env["BABBLER_PROFILE_TO"] = str(profile_to)
    with log.open("wb") as out:
        process = subprocess.Popen([sys.executable, "-m", "babbler", "serve", "--host", host, "--port",
                                    str(port), "--db", db],
                                   stdout=out, stderr=subprocess.STDOUT, env=child_env)
    base = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + START_SECONDS
    while True:
        if process.poll() is not None:
            raise RuntimeError(f"the server exited with code {process.returncode}:\n{log.read_text()[-2000:]}")
        try:
            request_json(f"{base}/api/health")
            return process, log
        except OSError:
            if time.monotonic() > deadline:
                process.kill()
                raise RuntimeError(f"the server did not answer within {START_SECONDS:.0f} s") from None
            time.sleep(0.1)


def stop_server(process: subprocess.Popen) -> None:
    """SIGTERM (a clean shutdown: sessions end, checkpoints are written), then SIGKILL after 30 s."""
    if process.poll() is None:
        process.send_signal(signal.SIGTERM)
        try:
            process.wait(30)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(10)
