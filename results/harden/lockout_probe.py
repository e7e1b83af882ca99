"""Can a stranger on the classroom network lock the class out? Measured on a real server.

Starts ``babbler serve --host 0.0.0.0`` (tokens required) on a free port, then from this machine's
LAN address (not loopback, so per-address limits apply) opens ``--sockets`` WebSockets that never say
hello and keeps them open; meanwhile a student's page (the robot's token) and the host page (the
host token) connect and must be welcomed. Prints how many attacker sockets were let in to wait and
how the real pages fared. Run: ``PYTHONPATH=backend python results/harden/lockout_probe.py``.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import secrets
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import websockets


def _lan_address() -> str:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.connect(("192.0.2.1", 9))  # no packet is sent: this only picks the outgoing interface
        return probe.getsockname()[0]


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


async def _silent(url: str, held: list, refused: list) -> None:
    try:
        ws = await websockets.connect(url, open_timeout=10)
    except Exception as error:
        refused.append(type(error).__name__)
        return
    held.append(ws)


async def _welcomed(url: str, hello: dict) -> str:
    async with websockets.connect(url, open_timeout=10) as ws:
        await ws.send(json.dumps(hello))
        answer = json.loads(await asyncio.wait_for(ws.recv(), 10))
        return answer.get("type", "?")


async def _probe(lan: str, port: int, host_token: str, robot: dict, sockets: int) -> dict:
    held: list = []
    refused: list = []
    await asyncio.gather(*(_silent(f"ws://{lan}:{port}/ws/host", held, refused) for _ in range(sockets)))
    await asyncio.sleep(0.5)
    closed_by_server = sum(1 for ws in held if ws.close_code is not None)
    start = time.perf_counter()
    student = await _welcomed(f"ws://127.0.0.1:{port}/ws/robots/{robot['id']}",
                              {"type": "hello", "protocol": 1, "token": robot["token"]})
    host = await _welcomed(f"ws://127.0.0.1:{port}/ws/host", {"type": "hello", "protocol": 1, "token": host_token})
    took = time.perf_counter() - start
    await asyncio.sleep(4)  # past the hello deadline
    still_open = sum(1 for ws in held if ws.close_code is None)
    for ws in held:
        await ws.close()
    return {"attacker_sockets": sockets, "accepted_then_waiting": len(held) - closed_by_server,
            "refused_at_once": len(refused) + closed_by_server, "open_after_deadline": still_open,
            "student": student, "host": host, "real_pages_s": round(took, 3)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sockets", type=int, default=300)
    args = parser.parse_args()
    lan, port, host_token = _lan_address(), _free_port(), secrets.token_urlsafe(32)
    with tempfile.TemporaryDirectory() as folder:
        env = {**os.environ, "BABBLER_HOST_TOKEN": host_token, "BABBLER_FRONTEND_DIST": str(Path(folder) / "none")}
        server = subprocess.Popen([sys.executable, "-m", "babbler", "serve", "--host", "0.0.0.0", "--port", str(port),
                                   "--db", str(Path(folder) / "db.sqlite3")], env=env, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL)
        try:
            for _ in range(200):
                try:
                    urllib.request.urlopen(f"http://127.0.0.1:{port}/api/health", timeout=1)
                    break
                except OSError:
                    time.sleep(0.1)
            request = urllib.request.Request(f"http://127.0.0.1:{port}/api/robots", method="POST",
                                             data=json.dumps({"name": "Ada"}).encode(),
                                             headers={"Content-Type": "application/json",
                                                      "Authorization": f"Bearer {host_token}"})
            robot = json.loads(urllib.request.urlopen(request, timeout=10).read())
            print(json.dumps(asyncio.run(_probe(lan, port, host_token, robot, args.sockets))))
        finally:
            server.terminate()
            server.wait(10)


if __name__ == "__main__":
    main()
