"""The live robots of one server: at most one :class:`~.session.LiveSession` per robot."""

from __future__ import annotations

import asyncio
import logging
import os
from collections import defaultdict
from collections.abc import Awaitable, Callable
from typing import Any

import numpy as np

from babbler.errors import Conflict
from babbler.server.live.replay import restore_brain
from babbler.server.live.session import LiveSession, Peer
from babbler.server.metrics import Metrics
from babbler.server.settings import Settings
from babbler.store import Store

__all__ = ["LiveHub", "RobotElsewhere", "RobotFull"]

log = logging.getLogger(__name__)


class RobotFull(Conflict):
    """The robot already has :attr:`Settings.max_connections_per_robot` pages."""


class RobotElsewhere(Conflict):
    """Another instance on the same database serves the robot live (see :meth:`Store.claim_robot`)."""


class LiveHub:
    """Opens a robot's session for its first page; after its last page leaves, keeps it open (detached,
    not ticking) for :attr:`Settings.reconnect_grace` seconds, then closes it with a checkpoint.

    A robot ticks only while a page watches it. A page that comes back within the grace
    period resumes the very same session; after it, the robot is restored from the store
    (checkpoint + replay), as after a server restart.

    The hub also counts the server's open WebSocket connections (:attr:`connections`, robot
    and host pages alike), which the sockets check against :attr:`Settings.max_connections`.
    """

    def __init__(self, store: Store, settings: Settings, metrics: Metrics | None = None) -> None:
        self.store = store
        self.settings = settings
        self.metrics = metrics or Metrics()
        self.compute = asyncio.Semaphore(settings.compute_slots or max(1, os.cpu_count() or 1))
        self.sessions: dict[int, LiveSession] = {}
        self.connections = 0
        self._locks: defaultdict[int, asyncio.Lock] = defaultdict(asyncio.Lock)
        self._offline_best: dict[int, dict[int, tuple[np.ndarray, int]]] = {}
        self.offline_rows: dict[int, dict[str, Any]] = {}  # host view rows of robots not live (see board)
        self._releases: set[asyncio.Task] = set()
        self._expiries: dict[int, asyncio.Task] = {}
        self.closing: dict[int, LiveSession] = {}  # sessions out of `sessions`, still saving their state
        self._opening = 0  # sessions being opened now

    def get(self, robot_id: int) -> LiveSession | None:
        """The robot's open session (attached to pages, or detached in its grace period), if any."""
        return self.sessions.get(robot_id)

    async def _close(self, robot_id: int, session: LiveSession, **options: object) -> None:
        """Close a session already taken out of :attr:`sessions` (under the robot's lock); until its
        state is saved, the host view reads it from :attr:`closing`."""
        self.closing[robot_id] = session
        try:
            await session.close(**options)  # type: ignore[arg-type]
        finally:
            await asyncio.to_thread(self.store.release_robot, robot_id)
            self.closing.pop(robot_id, None)
            self.offline_rows.pop(robot_id, None)

    def is_live(self, robot_id: int) -> bool:
        """Whether a page is connected to the robot now."""
        session = self.sessions.get(robot_id)
        return session is not None and bool(session.peers)

    def open_connection(self) -> bool:
        """Count a new WebSocket connection; False (and a log line) when the server is full."""
        if self.connections >= self.settings.max_connections:
            self.metrics.limit("connections", f"{self.connections} WebSocket connections are open, the maximum "
                               f"is {self.settings.max_connections}")
            return False
        self.connections += 1
        return True

    def close_connection(self) -> None:
        self.connections = max(0, self.connections - 1)

    async def join(self, robot_id: int, peer: Peer) -> LiveSession:
        """Greet ``peer`` with the robot's Welcome and attach it to the robot's session, opening the
        session first if needed (raises NotFoundError, or RobotFull when the robot has its maximum
        of pages). The Welcome is the page's first message."""
        async with self._locks[robot_id]:
            session = self.sessions.get(robot_id)
            if session is None:
                spread = bool(self.sessions) or self._opening > 0  # others live, or opening with this one
                if not await asyncio.to_thread(self.store.claim_robot, robot_id):
                    raise RobotElsewhere(f"robot {robot_id} is live on another instance of this school's server; "
                                         "open it there, or wait until it is closed")
                self._opening += 1
                try:
                    session = await LiveSession.open(self.store, robot_id, self.settings, self.metrics,
                                                     self.compute, spread=spread)
                except BaseException:
                    await asyncio.to_thread(self.store.release_robot, robot_id)
                    raise
                finally:
                    self._opening -= 1
                self.sessions[robot_id] = session
                self._offline_best.pop(robot_id, None)
                self.offline_rows.pop(robot_id, None)
            limit = self.settings.max_connections_per_robot
            if len(session.peers) >= limit:
                self.metrics.limit("connections_per_robot", f"robot {robot_id} already has {limit} pages")
                raise RobotFull(f"robot {robot_id} already has {limit} pages connected; close one of its pages first")
            expiry = self._expiries.pop(robot_id, None)
            if expiry is not None:
                expiry.cancel()
            if session.detached:
                peer.undoable.extend(session.orphaned_undo)
                session.orphaned_undo = []
                log.info("robot %s: a page is back within the grace period; the session resumes", robot_id)
            peer.send_text(session.welcome().model_dump_json())
            session.add_peer(peer)
            session.attach()
            return session

    def release(self, session: LiveSession | None, peer: Peer, stop: Callable[[], Awaitable[None]]) -> None:
        """A page disconnected: detach it and stop its sender in a task of the hub's own (the
        connection's task may be cancelled as soon as the socket is gone); shutdown waits for it."""

        async def run() -> None:
            if session is not None:
                await self.leave(session, peer)
            await stop()

        task = asyncio.create_task(run())
        self._releases.add(task)
        task.add_done_callback(self._releases.discard)

    async def leave(self, session: LiveSession, peer: Peer) -> None:
        """Detach ``peer``; after the last page the session waits :attr:`Settings.reconnect_grace`
        seconds (detached) for one to come back, then closes (checkpoint, end of store session)."""
        robot_id = session.robot.id
        async with self._locks[robot_id]:
            if session.remove_peer(peer) != 0 or self.sessions.get(robot_id) is not session:
                return
            grace = self.settings.reconnect_grace
            if grace <= 0:
                del self.sessions[robot_id]
                await self._close(robot_id, session)
                return
            session.orphaned_undo = list(peer.undoable)
            session.detach()
            self._expiries[robot_id] = asyncio.create_task(self._expire(robot_id, session, grace),
                                                           name=f"robot-{robot_id}-grace")

    async def _expire(self, robot_id: int, session: LiveSession, grace: float) -> None:
        await asyncio.sleep(grace)
        async with self._locks[robot_id]:
            if self._expiries.get(robot_id) is asyncio.current_task():
                del self._expiries[robot_id]
            if self.sessions.get(robot_id) is not session or session.peers:
                return
            del self.sessions[robot_id]
            try:
                await self._close(robot_id, session)
            except Exception:
                log.exception("robot %s: could not close cleanly", robot_id)

    async def checkpoint(self, robot_id: int) -> bool:
        """Checkpoint the robot if it is open; returns whether it was."""
        session = self.sessions.get(robot_id)
        if session is None:
            return False
        await session.checkpoint()
        return True

    async def evict(self, robot_id: int, reason: str) -> None:
        """Close the robot's session without saving (it is being deleted); its pages get code 4404."""
        async with self._locks[robot_id]:
            expiry = self._expiries.pop(robot_id, None)
            if expiry is not None:
                expiry.cancel()
            session = self.sessions.pop(robot_id, None)
            self._offline_best.pop(robot_id, None)
            self.offline_rows.pop(robot_id, None)
            if session is not None:
                await self._close(robot_id, session, checkpoint=False, code=4404, reason=reason)

    async def best_actions(self, robot_id: int) -> dict[int, tuple[np.ndarray, int]]:
        """Context id -> (best action, learner steps): from the live brain, else from the store
        (checkpoint + replay, cached until the robot goes live again). Raises NotFoundError."""
        session = self.sessions.get(robot_id)
        if session is not None:
            return await session.best_actions()
        cached = self._offline_best.get(robot_id)
        if cached is None:
            restored = await asyncio.to_thread(restore_brain, self.store, robot_id)
            cached = {cid: (learner.best(), learner.steps)
                      for cid, learner in sorted(restored.brain.learners.items())}
            self._offline_best[robot_id] = cached
        return cached

    async def close_all(self) -> None:
        """Shutdown: checkpoint and close every open robot (detached ones included)."""
        await asyncio.gather(*list(self._releases), return_exceptions=True)
        for task in list(self._expiries.values()):
            task.cancel()
        await asyncio.gather(*list(self._expiries.values()), return_exceptions=True)
        self._expiries.clear()
        for robot_id in list(self.sessions):
            async with self._locks[robot_id]:
                session = self.sessions.pop(robot_id, None)
                if session is not None:
                    try:
                        await self._close(robot_id, session, code=1001, reason="the server is shutting down")
                    except Exception:
                        log.exception("robot %s: could not close cleanly", robot_id)
