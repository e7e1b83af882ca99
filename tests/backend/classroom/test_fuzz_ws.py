"""Property-based fuzzing of the robot socket (hypothesis): thousands of malformed, oversize and
type-confused JSON and binary messages.

One page (robot A) gets the garbage; A may change (some generated messages are valid:
that is A being driven). Robot B is live and paused with a quiet page of its own, robot C is
not live: neither may change — B's brain bit for bit, B's and C's rows in every table — and
the server must still answer, the fuzzed socket included. A third test fuzzes what comes
before and with the Hello, where the token gate stands: no generated message ever opens B.
"""

from __future__ import annotations

import json
import sqlite3
import struct
from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from babbler.server.app import create_app
from babbler.server.protocol import encode_audio
from babbler.server.settings import Settings
from babbler.store.brain_file import encode_brain
from server_testkit import HOST_TOKEN, Page, bearer, closed_with

MAX_BYTES = 4096
TYPES = ["hello", "reward", "undo", "control", "teacher", "pacing", "welcome", "state", "ack", "error", "nope", ""]
FIELDS = ["type", "protocol", "token", "utterance_id", "label", "request_id", "action", "mode", "vowels",
          "error_rate", "abstain_rate", "tick_seconds", "extra"]
FUZZ = settings(deadline=None, database=None, suppress_health_check=list(HealthCheck))

json_values = st.recursive(
    st.none() | st.booleans() | st.integers(min_value=-(2**70), max_value=2**70)
    | st.floats(allow_nan=False, allow_infinity=False) | st.text(max_size=12),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=16)
typed = st.fixed_dictionaries({"type": st.sampled_from(TYPES) | json_values},
                              optional={name: json_values for name in FIELDS[1:]})
near_rewards = st.fixed_dictionaries({
    "type": st.just("reward"),
    "utterance_id": st.integers(min_value=-5, max_value=2**64) | st.floats() | st.text(max_size=5) | st.booleans(),
    "label": st.sampled_from(["good", "none", "bad", "GOOD", "", "great"]) | json_values,
}, optional={"request_id": st.integers(min_value=-(2**60), max_value=2**60) | json_values})
text_messages = st.one_of(
    st.text(max_size=300),
    json_values.map(json.dumps),
    typed.map(json.dumps),
    near_rewards.map(lambda m: json.dumps(m, allow_nan=True)),
    st.integers(min_value=MAX_BYTES + 1, max_value=5 * MAX_BYTES).map(
        lambda n: '{"type":"undo","pad":"' + "x" * n + '"}'),
    st.integers(min_value=50, max_value=MAX_BYTES // 2).map(lambda n: "[" * n + "]" * n),
    st.integers(min_value=50, max_value=MAX_BYTES // 6).map(lambda n: '{"a":' * n + "1" + "}" * n),
)
frame_headers = st.tuples(
    st.sampled_from([b"BBA1", b"BBA0", b"RIFF", b"\0\0\0\0"]) | st.binary(min_size=4, max_size=4),
    st.sampled_from([0, 1, 2, 3, 2**31, 2**32 - 1]) | st.integers(min_value=0, max_value=2**32 - 1),
    st.integers(min_value=0, max_value=2**32 - 1),
    st.sampled_from([0, 999, 1000, 3999, 4000, 11025, 48000, 384000, 384001, 2**32 - 1])
    | st.integers(min_value=0, max_value=2**32 - 1),
).map(lambda h: struct.pack("<4sIII", *h))
binary_messages = st.one_of(
    st.binary(max_size=400),
    st.tuples(frame_headers, st.binary(max_size=1200)).map(lambda p: p[0] + p[1]),
    st.tuples(frame_headers, st.integers(min_value=MAX_BYTES, max_value=4 * MAX_BYTES)).map(
        lambda p: p[0] + b"\x01" * p[1]),
    st.tuples(st.sampled_from([4000, 8000, 44100, 48000]), st.integers(min_value=0, max_value=2**32 - 1),
              st.lists(st.integers(min_value=-32768, max_value=32767), max_size=1500)).map(
        lambda p: struct.pack("<4sIII", b"BBA1", 2, p[1] % 3, p[0]) + np.asarray(p[2], "<i2").tobytes()),
)


@dataclass
class Classroom:
    client: TestClient
    db: Path
    a: int
    b: int
    c: int
    tokens: dict[int, str]
    fuzzed: Page
    quiet: Page

    def rows(self) -> dict[str, Any]:
        """Every row of B and C, in every table, plus B's live brain."""
        out: dict[str, Any] = {}
        with sqlite3.connect(self.db) as db:
            for robot in (self.b, self.c):
                out[f"robot {robot}"] = db.execute("SELECT * FROM robots WHERE id = ?", (robot,)).fetchall()
                for table in ("sessions", "utterances", "rewards", "checkpoints"):
                    out[f"{table} {robot}"] = db.execute(
                        f"SELECT * FROM {table} WHERE robot_id = ? ORDER BY id", (robot,)).fetchall()
        session = self.client.app.state.hub.get(self.b)
        out["brain b"] = encode_brain({"brain": session.brain.state_dict()})
        return out

    def probe(self, tag: int, codes: Counter[str]) -> None:
        """A round trip on the fuzzed socket (everything sent before it has been handled); counts the
        error codes the fuzzed page was sent on the way."""
        self.fuzzed.send(type="undo", request_id=tag)
        self.fuzzed.wait_type("undo_ack", request_id=tag)
        codes.update(m["code"] for m in self.fuzzed.texts if m.get("type") == "error")
        del self.fuzzed.texts[:], self.fuzzed.frames[:]


def _settings(tmp_path: Path, **overrides: Any) -> Settings:
    values: dict[str, Any] = dict(db_path=tmp_path / "db.sqlite3", frontend_dist=tmp_path / "none", tick_seconds=0.1,
                                  checkpoint_every=10, max_message_bytes=MAX_BYTES, reconnect_grace=0,
                                  max_messages_per_second=1_000_000, flood_disconnect_after=1_000_000_000,
                                  public_names=("testserver",))
    values.update(overrides)
    return Settings(**values)


def _lesson(page: Page, rounds: int) -> None:
    for label in ("good", "bad", "none")[:rounds]:
        utterance = page.wait_utterance()
        page.send(type="reward", utterance_id=utterance, label=label)
        page.wait_type("ack", utterance_id=utterance)


@pytest.fixture
def classroom(tmp_path: Path) -> Iterator[Classroom]:
    with TestClient(create_app(_settings(tmp_path))) as client:
        ids, tokens = [], {}
        for name in ("A", "B", "C"):
            robot = client.post("/api/robots", json={"name": name, "seed": len(ids)}).json()
            ids.append(robot["id"])
            tokens[robot["id"]] = robot["token"]
        a, b, c = ids
        with client.websocket_connect(f"/ws/robots/{c}") as ws:  # C learns a little, then goes offline
            page = Page(ws)
            page.hello()
            _lesson(page, 2)
        with client.websocket_connect(f"/ws/robots/{b}") as quiet_ws, \
                client.websocket_connect(f"/ws/robots/{a}") as fuzzed_ws:
            quiet, fuzzed = Page(quiet_ws), Page(fuzzed_ws)
            quiet.hello()
            _lesson(quiet, 1)
            quiet.send(type="control", action="pause")
            quiet.wait_type("status", paused=True)
            fuzzed.hello()
            _lesson(fuzzed, 1)
            fuzzed.send(type="control", action="pause")
            fuzzed.wait_type("status", paused=True)
            room = Classroom(client, tmp_path / "db.sqlite3", a, b, c, tokens, fuzzed, quiet)
            while client.app.state.hub.get(c) is not None or c in client.app.state.hub.closing:
                quiet.ws.send_text("{}")  # (C's page is gone: wait for its session to close)
                quiet.wait_type("error")
            yield room


def _unchanged(room: Classroom, before: dict[str, Any]) -> None:
    after = room.rows()
    for key in before:
        assert after[key] == before[key], f"{key} changed"
    assert room.client.get("/api/health").json()["status"] == "ok"
    with sqlite3.connect(room.db) as db:
        assert db.execute("PRAGMA integrity_check").fetchone() == ("ok",)
    room.quiet.send(type="control", action="pause")
    assert room.quiet.wait_type("status")["message"] == "already paused"


def _fuzz(classroom: Classroom, messages: st.SearchStrategy, deliver: Callable[[Any], None]) -> Counter[str]:
    """Deliver 1500 drawn ``messages`` on the fuzzed robot's socket, each followed by a probe;
    returns how often each error code came back."""
    count = iter(range(10**6, 10**7))
    codes: Counter[str] = Counter()

    @settings(FUZZ, max_examples=1500)
    @given(messages)
    def send(message: Any) -> None:
        deliver(message)
        classroom.probe(next(count), codes)

    send()
    return codes


def test_fuzzed_text_messages_change_no_other_robot(classroom: Classroom) -> None:
    before = classroom.rows()
    codes = _fuzz(classroom, text_messages, classroom.fuzzed.ws.send_text)
    assert {"bad_json", "bad_message", "too_large", "protocol"} <= set(codes), codes
    assert "internal" not in codes, codes  # no message made the server fail
    _unchanged(classroom, before)


def test_fuzzed_binary_frames_change_no_other_robot(classroom: Classroom) -> None:
    before = classroom.rows()
    codes = _fuzz(classroom, binary_messages, classroom.fuzzed.ws.send_bytes)
    assert {"bad_audio", "too_large"} <= set(codes) and "internal" not in codes, codes
    # The fuzzed robot heard noise at any rate and still ticks on it.
    classroom.fuzzed.ws.send_bytes(encode_audio(2, 0, 48000, np.sin(np.arange(4800) / 5.0) * 0.5))
    classroom.fuzzed.send(type="control", action="resume")
    classroom.fuzzed.wait_state()
    _unchanged(classroom, before)


def test_fuzzed_hellos_never_open_a_robot_without_its_token(tmp_path: Path) -> None:
    with TestClient(create_app(_settings(tmp_path, require_tokens=True, host_token=HOST_TOKEN))) as client:
        host = bearer(HOST_TOKEN)  # a classroom server reserves creation to the host (and the class link)
        target = client.post("/api/robots", json={"name": "B"}, headers=host).json()
        other = client.post("/api/robots", json={"name": "C"}, headers=host).json()
        tokens = st.none() | st.text(max_size=300) | st.sampled_from(
            [other["token"], target["token"][:-1], target["token"] + "x", target["token"].upper(), HOST_TOKEN[:-1],
             " " + target["token"], target["token"] + "\0", ""])
        hellos = st.fixed_dictionaries({"type": st.just("hello")}, optional={
            "protocol": st.integers(min_value=-3, max_value=3) | json_values, "token": tokens | json_values,
            "extra": json_values})
        first = st.one_of(hellos.map(json.dumps), text_messages, binary_messages)

        @settings(FUZZ, max_examples=300)
        @given(first, tokens)
        def connect(message: str | bytes, token: str | None) -> None:
            with client.websocket_connect(f"/ws/robots/{target['id']}") as ws:
                page = Page(ws)
                if isinstance(message, bytes):
                    ws.send_bytes(message)
                else:
                    ws.send_text(message)
                ws.send_text(json.dumps({"type": "hello", "protocol": 1, "token": token}))
                code, seen = closed_with(page)
                assert code in (4401, 4403, 1002), (code, seen)
                assert all(m["type"] == "error" for m in seen), seen

        connect()
        with client.websocket_connect(f"/ws/robots/{target['id']}") as ws:  # the gate still opens for its token
            assert Page(ws).hello(target["token"])["robot_id"] == target["id"]
        sessions = client.get(f"/api/robots/{target['id']}/sessions", headers=bearer(HOST_TOKEN)).json()
        assert len(sessions) == 1  # only that last page ever joined the robot
