"""The attacks of ``babbler bench attack`` made over WebSockets: sockets that never say hello,
connection floods per address and per robot token (while a student and the host must still get
in), message floods, bad messages and hostile audio frames; and the last check, that the server
still serves the student and the host."""

from __future__ import annotations

import asyncio
import json
import struct
from collections.abc import Awaitable, Callable
from typing import Any

import numpy as np
import websockets

from babbler.bench.attack_kit import Outcome, Target, close_code, hello, http, next_message, row
from babbler.server.protocol import AUDIO_HEADER, AUDIO_MAGIC, KIND_MICROPHONE, KIND_UTTERANCE, encode_audio
from babbler.server.settings import Settings

__all__ = ["GROUPS", "still_serving"]

SILENT_SOCKETS = 100
CLOSE_FULL = 1013


def _settings() -> Settings:
    return Settings.from_env()  # what the server under attack reads too


def _robot_url(target: Target, robot_id: int, address: str = "127.0.0.1") -> str:
    return target.url(f"/ws/robots/{robot_id}", "ws", address)


async def _real_pages(target: Target) -> tuple[str, str]:
    """(the student's page's first answer, the host page's): "welcome" and "host" when they get in."""
    student, said = await hello(_robot_url(target, target.student["id"]), target.student["token"])
    host, host_said = await hello(target.url("/ws/host", "ws"), target.host_token)
    for ws in (student, host):
        if ws is not None:
            await ws.close()
    return said, host_said


def _real_pages_rows(target: Target, pages: tuple[str, str], during: str) -> list[Outcome]:
    return [row(f"  the student's page, {during}", "welcome", pages[0], pages[0] == "welcome"),
            row(f"  the host page, {during}", "host", pages[1], pages[1] == "host")]


def silent(target: Target, sockets: int = SILENT_SOCKETS) -> list[Outcome]:
    """``sockets`` sockets from one address that never say hello."""
    if target.lan is None:
        return [row("sockets that never say hello", "per-address bound", "skipped: no LAN address", True)]
    return asyncio.run(_silent(target, _settings(), sockets))


async def _silent(target: Target, settings: Settings, sockets: int) -> list[Outcome]:
    url = target.url("/ws/host", "ws", target.lan)  # type: ignore[arg-type]
    opened = await asyncio.gather(*(websockets.connect(url, open_timeout=10) for _ in range(sockets)),
                                  return_exceptions=True)
    held = [ws for ws in opened if not isinstance(ws, BaseException)]
    await asyncio.sleep(0.5)
    waiting = sum(1 for ws in held if ws.close_code is None)
    pages = await _real_pages(target)
    await asyncio.sleep(settings.hello_timeout + 1.0)
    still_open = sum(1 for ws in held if ws.close_code is None)
    codes = sorted({ws.close_code for ws in held if ws.close_code is not None})
    for ws in held:
        await ws.close()
    cap = settings.max_waiting_per_address
    return [row(f"{sockets} sockets from {target.lan} that never say hello",
                f"at most {cap} wait, the rest closed {CLOSE_FULL}", f"{waiting} waited, codes {codes}",
                waiting <= cap and CLOSE_FULL in codes),
            row(f"  open {settings.hello_timeout + 1:g} s later", "0 (closed 1008 at the hello deadline)", still_open,
                still_open == 0),
            *_real_pages_rows(target, pages, "during the silent sockets")]


def floods(target: Target) -> list[Outcome]:
    """Many welcomed sockets: on one robot's token, then from one address over many robots; then messages."""
    if target.lan is None:
        return [row("connection floods", "per-address bound", "skipped: no LAN address", True), *_message_flood(target)]
    return asyncio.run(_floods(target, _settings())) + _message_flood(target)


async def _open_all(urls_tokens: list[tuple[str, str]]) -> tuple[list[Any], list[str]]:
    """Open and greet each socket in turn (at once, most would be refused by the doorway's per-address
    bound on sockets waiting for their hello): (the open ones, how the others were refused)."""
    answers = [await hello(url, token) for url, token in urls_tokens]
    return [ws for ws, _ in answers if ws is not None], [said for ws, said in answers if ws is None]


async def _floods(target: Target, settings: Settings) -> list[Outcome]:
    per_robot, per_address = settings.max_connections_per_robot, settings.max_connections_per_address
    robots = [await asyncio.to_thread(lambda i=i: http(target, "POST", "/api/robots", token=target.class_token,
                                                       json={"name": f"Flood {i}"}).json())
              for i in range(per_address // per_robot + 2)]
    if any("id" not in robot for robot in robots):
        return [row("connection floods", "robots to flood", f"creating them failed: {robots[:1]}", False)]
    first = robots[0]
    one_token, refused = await _open_all([(_robot_url(target, first["id"], target.lan), first["token"])] *
                                         (per_robot + 4))
    outcomes = [row(f"{per_robot + 4} sockets on one robot token from {target.lan}",
                    f"{per_robot} welcomed, the rest closed {CLOSE_FULL}",
                    f"{len(one_token)} welcomed, {sorted(set(refused))}",
                    len(one_token) == per_robot and set(refused) == {f"closed {CLOSE_FULL}"})]
    rest = [(_robot_url(target, robot["id"], target.lan), robot["token"]) for robot in robots[1:]
            for _ in range(per_robot)]
    more, refused = await _open_all(rest)
    total = len(one_token) + len(more)
    outcomes.append(row(f"{len(rest) + per_robot} sockets over {len(robots)} robots from {target.lan}",
                        f"{per_address} open, the rest closed {CLOSE_FULL}", f"{total} open, {sorted(set(refused))}",
                        total == per_address and set(refused) == {f"closed {CLOSE_FULL}"}))
    outcomes.extend(_real_pages_rows(target, await _real_pages(target), "during the floods"))
    for ws in one_token + more:
        await ws.close()
    return outcomes


def _on_student_page(target: Target, attack: str, expected: str,
                     body: Callable[[Any, Settings], Awaitable[list[Outcome]]]) -> list[Outcome]:
    """``body(socket, settings)`` on a page of the student's robot, past its hello (a failed row if it cannot)."""
    async def attack_page() -> list[Outcome]:
        ws, said = await hello(_robot_url(target, target.student["id"]), target.student["token"])
        if ws is None:
            return [row(attack, expected, f"the student's page did not get in: {said}", False)]
        async with ws:
            return await body(ws, _settings())
    return asyncio.run(attack_page())


def _message_flood(target: Target) -> list[Outcome]:
    return _on_student_page(target, "a message flood", "rate_limited", _flood_messages)


async def _flood_messages(ws: Any, settings: Settings) -> list[Outcome]:
    count = settings.max_messages_per_second * 10
    for i in range(count):
        await ws.send(json.dumps({"type": "undo", "request_id": i % 1000}))
    error = await next_message(ws, lambda m: m.get("code") == "rate_limited")
    alive = await _still_ticks(ws)
    return [row(f"{count} messages at once on the student's socket", "rate_limited, the socket still ticks",
                f"{'rate_limited' if error else 'no rate_limited'}, {'ticks' if alive else 'no tick'}",
                error is not None and alive)]


async def _still_ticks(ws: Any) -> bool:
    """Whether the robot behind ``ws`` sends two states with growing ticks (it is not stuck)."""
    first = await next_message(ws, lambda m: m.get("type") == "state")
    if first is None:
        return False
    return await next_message(ws, lambda m: m.get("type") == "state" and m["tick"] > first["tick"]) is not None


BAD_TEXTS = (("not JSON", "not json", "bad_json"),
             ("JSON nested 100,000 deep", "[" * 100_000 + "]" * 100_000, "bad_json"),
             ("a JSON array", "[1, 2, 3]", "bad_message"),
             ("an unknown type", '{"type": "nope"}', "bad_message"),
             ("a reward id as a string", '{"type": "reward", "utterance_id": "1", "label": "good"}', "bad_message"),
             ("a reward id of 2**64", '{"type": "reward", "utterance_id": 18446744073709551616, "label": "good"}',
              "bad_message"),
             ("a tick period of NaN", '{"type": "pacing", "mode": "continuous", "tick_seconds": NaN}', "bad_message"),
             ("a second hello", '{"type": "hello", "protocol": 1}', "protocol"))


def _bad_frames(settings: Settings) -> tuple[tuple[str, bytes, str], ...]:
    tone = np.sin(np.linspace(0, 200 * np.pi, 4410)) * 0.3
    largest = (settings.max_message_bytes - AUDIO_HEADER.size) // 2
    return (("a raw Float32Array, no header", np.zeros(2000, dtype=np.float32).tobytes(), "bad_audio"),
            ("a frame of 4 bytes", AUDIO_MAGIC, "bad_audio"),
            ("an odd number of sample bytes", encode_audio(KIND_MICROPHONE, 0, 48000, tone) + b"\0", "bad_audio"),
            ("kind 7", struct.pack("<4sIII", AUDIO_MAGIC, 7, 0, 48000) + b"\0\0" * 100, "bad_audio"),
            ("a sample rate of 4e9 Hz", struct.pack("<4sIII", AUDIO_MAGIC, KIND_MICROPHONE, 0, 4_000_000_000)
             + b"\0\0" * 100, "bad_audio"),
            ("a sample rate of 999 Hz", encode_audio(KIND_MICROPHONE, 0, 999, tone), "bad_audio"),
            ("the robot's own kind (utterance)", encode_audio(KIND_UTTERANCE, 1, 11025, tone), "bad_audio"),
            (f"a frame of {settings.max_message_bytes + 16384} bytes",
             AUDIO_HEADER.pack(AUDIO_MAGIC, KIND_MICROPHONE, 0, 48000) + b"\0\0" * (settings.max_message_bytes // 2
                                                                                    + 8192), "too_large"),
            (f"the largest legal frame at 4 kHz ({largest / 4000:.1f} s of audio)",
             encode_audio(KIND_MICROPHONE, 0, 4000, np.zeros(largest, dtype=np.float32)), "rate_limited"))


def messages(target: Target) -> list[Outcome]:
    """Bad JSON messages and hostile audio frames on the student's own socket: each answered, nothing broken."""
    return _on_student_page(target, "bad messages", "answered", _messages)


async def _messages(ws: Any, settings: Settings) -> list[Outcome]:
    outcomes = []
    for label, payload, code in BAD_TEXTS + _bad_frames(settings):
        try:
            await ws.send(payload)
            error = await next_message(ws, lambda m: m.get("type") == "error")
            observed = "no error" if error is None else f"{error['code']}: {error['message'][:60]}"
        except websockets.ConnectionClosed as closed:
            error, observed = None, f"closed {close_code(closed)}"
        outcomes.append(row(f"{'frame' if isinstance(payload, bytes) else 'text'}: {label}", code, observed,
                            error is not None and error["code"] == code))
        if error is None:
            break
        await asyncio.sleep(0.05)  # keep under the message rate: each case is answered on its own
    alive = ws.close_code is None and await _still_ticks(ws)
    outcomes.append(row("  the student's robot after them", "still ticks", "ticks" if alive else "no tick", alive))
    return outcomes


def still_serving(target: Target) -> list[Outcome]:
    """After every attack: the server answers, and the student and the host get in."""
    health = http(target, "GET", "/api/health").status_code
    pages = asyncio.run(_real_pages(target))
    return [row("after every attack: GET /api/health", "200", health, health == 200),
            *_real_pages_rows(target, pages, "after the attacks")]


GROUPS: dict[str, Callable[[Target], list[Outcome]]] = {"hello": silent, "floods": floods, "messages": messages}
