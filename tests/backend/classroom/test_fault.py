"""A real server killed with SIGKILL in the middle of a lesson, then restarted on the same database.

Every reward a page saw acknowledged is in the ``rewards`` table, the database passes
``PRAGMA integrity_check``, and every robot resumes: a page reconnects, is welcomed, and the
ticks go on from the tick after the last one logged.
"""

from __future__ import annotations

import asyncio
import json
import sqlite3
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import websockets
from classroom_testkit import HOST_TOKEN, ServerProcess, request

ROBOTS = 4
ACKS_BEFORE_THE_KILL = 6  # per robot
LABELS = ("good", "bad", "none")
UNKNOWN = 900_000  # utterance ids no robot has spoken


@dataclass
class Lesson:
    """What one page sent and saw."""

    robot_id: int
    token: str
    sent: dict[int, tuple[int, int, str]] = field(default_factory=dict)  # request id -> (utterance, tick, label)
    acked: list[tuple[int, int, str, str]] = field(default_factory=list)  # (utterance, tick, label, status)
    last_tick: int = -1
    closed: bool = False


async def _teach(server: ServerProcess, lesson: Lesson) -> None:
    url = f"{server.ws_base}/ws/robots/{lesson.robot_id}"
    try:
        async with websockets.connect(url, max_size=None, compression=None, open_timeout=30) as ws:
            await ws.send(json.dumps({"type": "hello", "protocol": 1, "token": lesson.token}))
            assert json.loads(await ws.recv())["type"] == "welcome"
            request_id = 0
            while True:
                message = await ws.recv()
                if isinstance(message, bytes):
                    continue
                data = json.loads(message)
                if data["type"] == "state":
                    lesson.last_tick = data["tick"]
                    if data["utterance_id"] is None:
                        continue
                    request_id += 1
                    label = LABELS[request_id % 3]
                    utterance = data["utterance_id"]
                    if request_id % 4 == 0:  # now and then a reward naming nothing: logged all the same
                        utterance = UNKNOWN + request_id
                    lesson.sent[request_id] = (utterance, data["tick"], label)
                    await ws.send(json.dumps({"type": "reward", "utterance_id": utterance, "label": label,
                                              "request_id": request_id}))
                elif data["type"] == "ack":
                    utterance, tick, label = lesson.sent[data["request_id"]]
                    assert data["utterance_id"] == utterance and data["label"] == label
                    lesson.acked.append((utterance, tick, label, data["status"]))
                elif data["type"] == "error":
                    raise AssertionError(f"robot {lesson.robot_id}: {data}")
    except websockets.ConnectionClosed:
        lesson.closed = True


async def _lesson_until_killed(server: ServerProcess, lessons: list[Lesson]) -> None:
    pages = [asyncio.create_task(_teach(server, lesson)) for lesson in lessons]
    for _ in range(1200):  # at most 60 s
        if all(len(lesson.acked) >= ACKS_BEFORE_THE_KILL for lesson in lessons):
            break
        assert not any(page.done() for page in pages), [page.exception() for page in pages if page.done()]
        await asyncio.sleep(0.05)
    else:
        raise AssertionError(f"too few acknowledgements: {[len(lesson.acked) for lesson in lessons]}")
    await asyncio.to_thread(server.kill)  # the pages are still rewarding
    await asyncio.wait_for(asyncio.gather(*pages), 60)


async def _resume(server: ServerProcess, lesson: Lesson, last_logged: int) -> list[int]:
    url = f"{server.ws_base}/ws/robots/{lesson.robot_id}"
    async with websockets.connect(url, max_size=None, compression=None, open_timeout=30) as ws:
        await ws.send(json.dumps({"type": "hello", "protocol": 1, "token": lesson.token}))
        welcome = json.loads(await asyncio.wait_for(ws.recv(), 30))
        assert welcome["type"] == "welcome" and welcome["robot_id"] == lesson.robot_id
        ticks: list[int] = []
        acked = None
        while acked is None:
            message = await asyncio.wait_for(ws.recv(), 30)
            if isinstance(message, bytes):
                continue
            data = json.loads(message)
            if data["type"] == "state":
                ticks.append(data["tick"])
                if data["utterance_id"] is not None and len(ticks) >= 2:
                    await ws.send(json.dumps({"type": "reward", "utterance_id": data["utterance_id"],
                                              "label": "good", "request_id": 1}))
            elif data["type"] == "ack":
                acked = data
        assert acked["status"] == "applied", acked
        return ticks


def _check_database(db: Path, lessons: list[Lesson]) -> dict[int, int]:
    """Every acknowledged reward is stored; returns each robot's last logged tick."""
    with sqlite3.connect(db) as connection:
        assert connection.execute("PRAGMA integrity_check").fetchone() == ("ok",)
        last = {}
        for lesson in lessons:
            for utterance, tick, label, status in lesson.acked:
                if utterance > UNKNOWN:
                    rows = connection.execute(
                        "SELECT label, applied FROM rewards WHERE robot_id = ? AND raw_utterance_id = ?",
                        (lesson.robot_id, -utterance)).fetchall()
                    assert rows == [(label, 0)] and status == "unknown", (utterance, rows, status)
                    continue
                rows = connection.execute(
                    "SELECT r.label, r.applied FROM rewards r JOIN utterances u ON u.id = r.utterance_id"
                    " WHERE u.robot_id = ? AND u.tick = ?", (lesson.robot_id, tick)).fetchall()
                assert (label, int(status == "applied")) in rows, (lesson.robot_id, tick, label, status, rows)
            (last[lesson.robot_id],) = connection.execute(
                "SELECT MAX(tick) FROM utterances WHERE robot_id = ?", (lesson.robot_id,)).fetchone()
    return last


@pytest.mark.slow
def test_sigkill_mid_lesson_loses_no_acknowledged_reward_and_every_robot_resumes(tmp_path: Path) -> None:
    env = {"BABBLER_TICK_SECONDS": "0.2", "BABBLER_CHECKPOINT_EVERY": "7"}
    server = ServerProcess(db=tmp_path / "class.sqlite3", log=tmp_path / "server.log", env=env).start()
    try:
        lessons = []
        for i in range(ROBOTS):
            status, robot = request("POST", f"{server.base}/api/robots", {"name": f"robot {i}", "seed": i},
                                    token=HOST_TOKEN)  # a classroom server reserves creation to the host
            assert status == 201, robot
            lessons.append(Lesson(robot["id"], robot["token"]))
        asyncio.run(_lesson_until_killed(server, lessons))
    finally:
        server.kill()
    assert server.process is not None and server.process.returncode == -9
    assert all(lesson.closed for lesson in lessons)
    acked = sum(len(lesson.acked) for lesson in lessons)
    assert acked >= ROBOTS * ACKS_BEFORE_THE_KILL
    last = _check_database(tmp_path / "class.sqlite3", lessons)
    for lesson in lessons:
        assert last[lesson.robot_id] >= lesson.last_tick  # every tick shown was logged

    again = ServerProcess(db=tmp_path / "class.sqlite3", log=tmp_path / "server-2.log", env=env).start()
    try:

        async def resume_all() -> list[list[int]]:
            return await asyncio.gather(*(_resume(again, lesson, last[lesson.robot_id]) for lesson in lessons))

        for lesson, ticks in zip(lessons, asyncio.run(resume_all())):
            assert ticks[0] == last[lesson.robot_id] + 1, (lesson.robot_id, last[lesson.robot_id], ticks)
            assert ticks == sorted(ticks) and len(set(ticks)) == len(ticks)
        status, host = request("GET", f"{again.base}/api/host/robots", token=HOST_TOKEN)
        assert status == 200 and host["count"] == ROBOTS
    finally:
        again.stop()
    _check_database(tmp_path / "class.sqlite3", lessons)  # and still there after a clean stop
    assert "Traceback" not in again.log_tail(100_000), again.log_tail()
