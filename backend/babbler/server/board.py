"""The host view: every robot of the server at a glance, for the teacher's projector.

:func:`snapshot` builds one :class:`~babbler.server.models.HostSnapshot`: per robot its
name, learner, voice, whether a page is connected, ticks, contexts, reward balance and
counts, and its learning curve (the newest :attr:`Settings.host_curve_points` ticks: reward
balance after each tick, and the distance to the target under a synthetic teacher).

An open robot's row comes from its live session (in memory, no store access). A robot
that is not open is read from the store once (:func:`offline_row`: its stats, its reward
tally, the newest rows of its log) and cached in the hub until it opens again; it does not
change meanwhile. Both rows' counts and curve are :class:`~babbler.brain.progress.Progress`.

The host sockets share one snapshot (:class:`SharedSnapshot`): however many are open, it is
built at most once per :attr:`Settings.host_update_seconds`.
"""

from __future__ import annotations

import asyncio
import math
import time
from typing import Any

from babbler.brain.progress import Progress
from babbler.server.live.hub import LiveHub
from babbler.server.live.session import LiveSession
from babbler.server.models import HostRobot, HostSnapshot
from babbler.store import NotFoundError, Robot, Store

__all__ = ["SharedSnapshot", "offline_row", "snapshot"]

def offline_row(store: Store, robot: Robot, points: int) -> dict[str, Any]:
    """The host view's row of a robot that is not open (blocking: reads the store)."""
    tally = store.reward_tally(robot.id)
    history = store.utterance_history(robot.id, limit=points)
    progress = Progress.from_log(history, {"good": tally.good, "none": tally.none, "bad": tally.bad}, points)
    return {
        "id": robot.id, "name": robot.name, "learner": robot.learner, "voice": robot.voice,
        "live": False, "pages": 0, "paused": None, "teacher": None,
        "ticks": robot.ticks, "contexts": robot.contexts, **progress.row(),
    }


async def snapshot(hub: LiveHub, store: Store, points: int) -> HostSnapshot:
    """Every robot, oldest first, as the host view shows it now."""
    robots = await asyncio.to_thread(store.list_robots)

    def session_of(robot_id: int) -> LiveSession | None:
        return hub.get(robot_id) or hub.closing.get(robot_id)

    missing = [robot for robot in robots if session_of(robot.id) is None and robot.id not in hub.offline_rows]
    if missing:

        def read() -> dict[int, dict[str, Any]]:
            rows = {}
            for robot in missing:
                try:
                    rows[robot.id] = offline_row(store, robot, points)
                except NotFoundError:  # deleted meanwhile
                    continue
            return rows

        for robot_id, row in (await asyncio.to_thread(read)).items():
            if session_of(robot_id) is None:
                hub.offline_rows[robot_id] = row
    data = []
    for robot in robots:
        session = session_of(robot.id)
        row = session.host_row() if session is not None else hub.offline_rows.get(robot.id)
        if row is not None:
            data.append(HostRobot(**row))
    return HostSnapshot(time=round(time.time(), 3), count=len(data), live=sum(1 for r in data if r.live),
                        connections=hub.connections, data=data)


class SharedSnapshot:
    """The host view's snapshot as JSON, built at most once per ``period`` seconds for every reader.

    Args:
        hub: the live robots.
        store: the database.
        points: ticks per robot curve.
        period: seconds a snapshot is served before the next reader builds a new one.
    """

    def __init__(self, hub: LiveHub, store: Store, points: int, period: float) -> None:
        self.hub, self.store, self.points, self.period = hub, store, points, period
        self.builds = 0
        self._text: str | None = None
        self._built_at = -math.inf
        self._lock = asyncio.Lock()

    async def json(self) -> str:
        """The newest snapshot's JSON (readers that arrive while it is being built wait for it)."""
        async with self._lock:
            if time.monotonic() - self._built_at >= self.period:
                self._text = (await snapshot(self.hub, self.store, self.points)).model_dump_json()
                self._built_at = time.monotonic()
                self.builds += 1
            assert self._text is not None
            return self._text
