"""Helpers of the server tests (a uniquely named module: tests import it by name)."""

from __future__ import annotations

import json
import struct
from collections.abc import Callable
from pathlib import Path
from typing import Any

from babbler.server.settings import Settings

HEADER = struct.Struct("<4sIII")
MAX_MESSAGES = 3000  # a wait that reads this many messages without a match fails
HOST_TOKEN = "the-host-token-of-the-tests-0123456789"


def make_settings(tmp_path: Path, **overrides: Any) -> Settings:
    # "testserver" is the host name the TestClient sends: the tests' server answers to it.
    values: dict[str, Any] = {"db_path": tmp_path / "db.sqlite3", "frontend_dist": tmp_path / "no-page",
                              "tick_seconds": 0.1, "checkpoint_every": 10, "public_names": ("testserver",)}
    values.update(overrides)
    return Settings(**values)


def strict_settings(tmp_path: Path, **overrides: Any) -> Settings:
    """Settings of a classroom server: tokens required, a known host token."""
    return make_settings(tmp_path, **{"require_tokens": True, "host_token": HOST_TOKEN, **overrides})


def bearer(token: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}


def closed_with(page: "Page") -> tuple[int, list[dict]]:
    """Read until the socket closes: (close code, the JSON messages read on the way)."""
    seen: list[dict] = []
    for _ in range(MAX_MESSAGES):
        try:
            message = page.next()
        except ConnectionError as closed:
            return int(str(closed).split("code ")[1].split(":")[0]), seen
        if isinstance(message, dict):
            seen.append(message)
    raise AssertionError(f"the socket stayed open for {MAX_MESSAGES} messages")


class Page:
    """One connection: every message read is kept (``texts``, ``frames``) while waiting for one."""

    def __init__(self, ws: Any) -> None:
        self.ws = ws
        self.texts: list[dict] = []
        self.frames: list[tuple[int, int, int, bytes]] = []  # (kind, utterance id, rate, raw frame)

    def hello(self, token: str | None = None) -> dict:
        self.ws.send_json({"type": "hello", "protocol": 1, **({} if token is None else {"token": token})})
        welcome = self.next_json()
        assert welcome["type"] == "welcome", welcome
        return welcome

    def send(self, **message: Any) -> None:
        self.ws.send_json(message)

    def next(self) -> dict | tuple:
        """The next message: a JSON dict, or a frame (kind, utterance id, rate, raw bytes)."""
        message = self.ws.receive()
        if message["type"] == "websocket.close":
            raise ConnectionError(f"closed with code {message.get('code')}: {message.get('reason')}")
        if message.get("bytes") is not None:
            raw = message["bytes"]
            _, kind, utterance_id, rate = HEADER.unpack_from(raw)
            frame = (kind, utterance_id, rate, raw)
            self.frames.append(frame)
            return frame
        data = json.loads(message["text"])
        self.texts.append(data)
        return data

    def next_json(self) -> dict:
        while True:
            message = self.next()
            if isinstance(message, dict):
                return message

    def wait(self, match: Callable[[Any], bool], what: str = "a matching message") -> Any:
        for _ in range(MAX_MESSAGES):
            message = self.next()
            if match(message):
                return message
        raise AssertionError(f"no {what} in {MAX_MESSAGES} messages")

    def wait_type(self, kind: str, **fields: Any) -> dict:
        return self.wait(lambda m: isinstance(m, dict) and m.get("type") == kind
                         and all(m.get(k) == v for k, v in fields.items()), f"{kind} {fields}")

    def wait_utterance(self) -> int:
        """The id of the next utterance frame (kind 0)."""
        return self.wait(lambda m: isinstance(m, tuple) and m[0] == 0, "utterance frame")[1]

    def wait_state(self, match: Callable[[dict], bool] = lambda s: True, what: str = "state") -> dict:
        return self.wait(lambda m: isinstance(m, dict) and m.get("type") == "state" and match(m), what)


def wait_closed(client: Any, robot_id: int, timeout: float = 10.0) -> None:
    """Wait (bounded) until the robot's live session is closed and its state saved."""
    import time

    hub = client.app.state.hub
    deadline = time.monotonic() + timeout
    while hub.get(robot_id) is not None or robot_id in hub.closing:
        assert time.monotonic() < deadline, f"robot {robot_id} is still open after {timeout} s"
        time.sleep(0.01)


def taught(client: Any, robot_id: int, match: Callable[[dict], bool], what: str) -> dict:
    """Open a page of the robot, say hello, wait for a state that ``match`` accepts, close the page and
    wait until the robot's session is closed and saved (with ``reconnect_grace=0``); returns that state."""
    with client.websocket_connect(f"/ws/robots/{robot_id}") as ws:
        page = Page(ws)
        page.hello()
        state = page.wait_state(match, what)
    wait_closed(client, robot_id)
    return state


def live_session(client: TestClient, robot_id: int) -> Any:
    session = client.app.state.hub.get(robot_id)
    assert session is not None, f"robot {robot_id} is not live"
    return session


def brain_bytes(brain: Any) -> bytes:
    """The brain's whole state as the bytes of a safe file: equal bytes, equal brains."""
    from babbler.store.brain_file import encode_brain

    return encode_brain({"brain": brain.state_dict()})
