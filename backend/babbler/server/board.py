"""The host view: every robot of the server at a glance, for the teacher's projector.

:func:`snapshot` builds one :class:`~babbler.server.models.HostSnapshot`: per robot its
name, learner, voice, whether a page is connected, ticks, contexts, reward balance and
counts, and its learning curve (the newest :attr:`Settings.host_curve_points` ticks: reward
balance after each tick, and the distance to the target under a synthetic teacher).

An open robot's row comes from its live session (in memory, no store access). A robot
that is not open is read from the store once (:func:`offline_row`: its stats, its reward
tally, the newest rows of its log) and cached in the hub until it opens again; it does not
change meanwhile. Both rows' counts and curve are :class:`~babbler.brain.progress.Progress`.
"""

from __future__ import annotations

import asyncio
import time
from typing import Any

from babbler.brain.progress import Progress
from babbler.server.live.hub import LiveHub
from babbler.server.live.session import LiveSession
from babbler.server.models import HostRobot, HostSnapshot
from babbler.store import NotFoundError, Robot, Store

__all__ = ["offline_row", "snapshot"]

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
