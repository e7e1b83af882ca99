"""What the attacks of ``babbler bench attack`` share: the target server, an outcome row, and the
HTTP and WebSocket clients they attack with (raw where a browser's rules must be broken)."""

from __future__ import annotations

import asyncio
import json
import socket
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import httpx
import websockets

__all__ = ["Outcome", "Target", "close_code", "handshake_status", "hello", "http", "lan_address", "next_message",
           "row"]

TIMEOUT = 10.0


@dataclass(frozen=True)
class Outcome:
    """One attack's row: what it is, what the server should do, what it did, and whether that is it."""

    attack: str
    expected: str
    observed: str
    held: bool


@dataclass(frozen=True)
class Target:
    """The server under attack.

    Attributes:
        port: its port (it is bound to every interface).
        lan: this machine's non-loopback address (None when it has none: per-address attacks are skipped).
        host_token: the teacher's token.
        class_token: the class join link's token (it creates robots, nothing else).
        student: the student's robot, as the create route answered it (``id``, ``token``, ...).
        pid: the server's process id (for its memory).
    """

    port: int
    lan: str | None
    host_token: str
    class_token: str
    student: dict
    pid: int

    def url(self, path: str, scheme: str = "http", address: str = "127.0.0.1") -> str:
        return f"{scheme}://{address}:{self.port}{path}"

    def peak_rss_mb(self) -> float:
        """The server's peak resident memory so far (``VmHWM``), MiB."""
        for line in Path(f"/proc/{self.pid}/status").read_text().splitlines():
            if line.startswith("VmHWM"):
                return int(line.split()[1]) / 1024
        return float("nan")



def lan_address() -> str | None:
    """This machine's address on its default route (no packet is sent), None if it has only loopback."""
    try:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
            probe.connect(("192.0.2.1", 9))
            address = probe.getsockname()[0]
    except OSError:
        return None
    return None if address.startswith("127.") else address



def row(attack: str, expected: str, observed: Any, held: bool) -> Outcome:
    return Outcome(attack, expected, str(observed), bool(held))


def http(target: Target, method: str, path: str, *, token: str | None = None, address: str = "127.0.0.1",
         headers: dict[str, str] | None = None, **request: Any) -> httpx.Response:
    """One request to the target (``request``: httpx's ``json``, ``content``, ``params``)."""
    sent = dict(headers or {})
    if token is not None:
        sent["Authorization"] = f"Bearer {token}"
    with httpx.Client(timeout=60.0) as client:
        return client.request(method, target.url(path, address=address), headers=sent, **request)


def handshake_status(target: Target, path: str, headers: dict[str, str]) -> int:
    """The HTTP status a raw WebSocket upgrade of ``path`` gets with ``headers`` (``Host`` among them):
    101 when the socket is accepted, 403 when the server closes it before accepting."""
    lines = [f"GET {path} HTTP/1.1", "Upgrade: websocket", "Connection: Upgrade", "Sec-WebSocket-Version: 13",
             "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ=="] + [f"{name}: {value}" for name, value in headers.items()]
    with socket.create_connection(("127.0.0.1", target.port), timeout=TIMEOUT) as raw:
        raw.sendall(("\r\n".join(lines) + "\r\n\r\n").encode())
        status_line = raw.recv(4096).split(b"\r\n", 1)[0]
    return int(status_line.split()[1])


def close_code(error: BaseException) -> int | None:
    """The close code a server sent, from a websockets exception (None if it is not a close)."""
    received = getattr(error, "rcvd", None)
    return None if received is None else received.code


async def next_message(ws: Any, wanted: Callable[[dict], bool], timeout: float = TIMEOUT) -> dict | None:
    """The next JSON message ``wanted`` accepts (frames and other messages skipped); None on a timeout."""
    async def read() -> dict:
        while True:
            message = await ws.recv()
            if isinstance(message, str) and wanted(data := json.loads(message)):
                return data
    try:
        return await asyncio.wait_for(read(), timeout)
    except TimeoutError:
        return None


async def hello(url: str, token: str | None, **connect: Any) -> tuple[Any, str]:
    """Open a socket and say hello: (the open socket or None, its first answer's type or ``closed CODE``)."""
    try:
        ws = await websockets.connect(url, open_timeout=TIMEOUT, max_size=None, **connect)
    except websockets.InvalidStatus as refused:
        return None, f"HTTP {refused.response.status_code}"
    try:
        await ws.send(json.dumps({"type": "hello", "protocol": 1, **({"token": token} if token else {})}))
        answer = json.loads(await asyncio.wait_for(ws.recv(), TIMEOUT))
    except websockets.ConnectionClosed as closed:
        return None, f"closed {close_code(closed)}"
    if answer.get("type") == "error":  # a refusal is told, then the socket closes
        try:
            await asyncio.wait_for(ws.recv(), TIMEOUT)
        except websockets.ConnectionClosed as closed:
            return None, f"closed {close_code(closed)}"
    return ws, answer.get("type", "?")
