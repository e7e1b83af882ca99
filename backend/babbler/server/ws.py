"""The WebSocket endpoints: ``/ws/robots/{robot_id}``, one page's connection to a live robot, and
``/ws/host``, the host view (:func:`host_socket`).

Every connection passes the same gates, in order: Host and Origin
(:class:`~babbler.server.security.RequestGuard`, :class:`~babbler.server.hosts.HostPolicy`), the
doorway for sockets that have not said Hello (:mod:`babbler.server.doorway`), the robot, the Hello
(:attr:`Settings.hello_timeout`), the token (:mod:`babbler.server.access`), a connection slot, flood
control, the message size and validation (:mod:`babbler.server.protocol`, :class:`_AudioBudget`).
Each bad message is answered with an :class:`~babbler.server.protocol.ErrorMessage` and the
connection carries on; each limit hit is logged (:meth:`~babbler.server.metrics.Metrics.limit`).
A page that reconnects within :attr:`Settings.reconnect_grace` rejoins the same live session and
re-sends its unacknowledged rewards. The gates, their close codes and limits in full:
``docs/reference/websocket-gates.md``.
"""

from __future__ import annotations

import asyncio
import json
import logging
import time
from collections import deque
from collections.abc import Callable
from functools import partial

from fastapi import APIRouter, WebSocket, WebSocketDisconnect
from pydantic import ValidationError

from babbler.errors import BabblerError, Conflict, RateLimited, TooLarge
from babbler.server.access import Access
from babbler.server.board import SharedSnapshot
from babbler.server.doorway import Doorway, Refusal
from babbler.server.failures import (
    CLOSE_FULL,
    CLOSE_NO_TOKEN,
    CLOSE_POLICY,
    CLOSE_PROTOCOL,
    CLOSE_SERVER_ERROR,
    CLOSE_UNKNOWN_ROBOT,
    CLOSE_WRONG_TOKEN,
    close_code,
    socket_message,
)
from babbler.server.live import LiveHub, LiveSession
from babbler.server.live.session import UNDO_KEPT
from babbler.server.metrics import Metrics
from babbler.server.protocol import (
    AUDIO_HEADER,
    KIND_MICROPHONE,
    PROTOCOL_VERSION,
    AudioFrameError,
    ControlMessage,
    ErrorMessage,
    Hello,
    PacingMessage,
    RewardMessage,
    TeacherMessage,
    UndoMessage,
    client_message_adapter,
    audio_header,
    decode_audio,
)
from babbler.server.settings import Settings
from babbler.store import NotFoundError

__all__ = ["CLOSE_FULL", "CLOSE_NO_TOKEN", "CLOSE_WRONG_TOKEN", "SocketPeer", "router"]

log = logging.getLogger(__name__)

router = APIRouter()

FLOOD_WINDOW_S = 10.0
SEND_QUEUE = 512  # messages waiting for a slow page; beyond, new ones are dropped for it
HOST_QUEUE = 2  # host snapshots waiting for a slow host page (each can be ~100 KB)
AUDIO_QUEUE = 4  # microphone frames of one socket waiting for the ear (each at most max_message_bytes)


class SocketPeer:
    """A page as a :class:`~babbler.server.live.Peer`: sends are queued and written by one task,
    so the robot never waits for a slow network."""

    def __init__(self, websocket: WebSocket) -> None:
        self.websocket = websocket
        self.undoable: deque[tuple[int, int, str]] = deque(maxlen=UNDO_KEPT)
        self.dropped = 0
        self._queue: asyncio.Queue[tuple[str, object, object]] = asyncio.Queue()
        self._closing = False
        self._task = asyncio.create_task(self._drain())

    @property
    def queued(self) -> int:
        """Messages waiting to be written to the page."""
        return self._queue.qsize()

    def send_text(self, text: str) -> None:
        self._put(("text", text, None))

    def send_bytes(self, data: bytes, on_sent: Callable[[], None] | None = None) -> None:
        self._put(("bytes", data, on_sent))

    def error(self, code: str, message: str) -> None:
        self.send_text(ErrorMessage(code=code, message=message).model_dump_json())  # type: ignore[arg-type]

    def fail(self, error: BabblerError) -> None:
        """Tell the page about ``error`` (its code from :mod:`babbler.server.failures`)."""
        self.send_text(socket_message(error).model_dump_json())

    def _put(self, item: tuple[str, object, object]) -> None:
        if self._closing:
            return
        if self._queue.qsize() >= SEND_QUEUE:
            self.dropped += 1
            return
        self._queue.put_nowait(item)

    async def _drain(self) -> None:
        try:
            while True:
                kind, payload, extra = await self._queue.get()
                if kind == "close":
                    await self.websocket.close(code=payload, reason=str(extra))  # type: ignore[arg-type]
                    return
                if kind == "text":
                    await self.websocket.send_text(payload)  # type: ignore[arg-type]
                else:
                    await self.websocket.send_bytes(payload)  # type: ignore[arg-type]
                if callable(extra):
                    extra()
        except Exception:  # the page went away: nothing more to send
            return

    async def close(self, code: int, reason: str) -> None:
        """Send what is queued, then close with ``code``."""
        if self._closing:
            return
        self._closing = True
        self._queue.put_nowait(("close", code, reason[:120]))
        try:
            await asyncio.wait_for(asyncio.shield(self._task), 5.0)
        except (TimeoutError, asyncio.CancelledError):
            pass

    async def stop(self) -> None:
        if not self._task.done():
            self._task.cancel()
        await asyncio.gather(self._task, return_exceptions=True)


class _Gate:
    """Flood control and size limit of one connection."""

    def __init__(self, settings: Settings, metrics: Metrics, who: str) -> None:
        self.metrics = metrics
        self.who = who
        self.rate = float(settings.max_messages_per_second)
        self.tokens = self.rate
        self.stamp = time.monotonic()
        self.max_bytes = settings.max_message_bytes
        self.flood_limit = settings.flood_disconnect_after
        self.drops: deque[float] = deque()
        self.last_rate_error = -1e9

    def take(self) -> bool:
        now = time.monotonic()
        self.tokens = min(self.rate, self.tokens + (now - self.stamp) * self.rate)
        self.stamp = now
        if self.tokens >= 1.0:
            self.tokens -= 1.0
            return True
        self.drops.append(now)
        while self.drops and now - self.drops[0] > FLOOD_WINDOW_S:
            self.drops.popleft()
        return False

    @property
    def flooding(self) -> bool:
        return len(self.drops) > self.flood_limit

    def should_report(self) -> bool:
        now = time.monotonic()
        if now - self.last_rate_error >= 1.0:
            self.last_rate_error = now
            return True
        return False


def _describe(error: ValidationError) -> str:
    parts = []
    for item in error.errors()[:6]:
        where = ".".join(str(part) for part in item["loc"])
        parts.append(f"{where}: {item['msg']}" if where else item["msg"])
    return "; ".join(parts)


def _parse(text: str, peer: SocketPeer) -> object | None:
    """The client message in ``text``, or None after answering the page with what is wrong."""
    try:
        data = json.loads(text)
    except ValueError as error:
        peer.error("bad_json", f"the message is not JSON: {error}")
        return None
    except RecursionError:
        peer.error("bad_json", "the message is not JSON this server reads: nested too deeply")
        return None
    try:
        return client_message_adapter.validate_python(data)
    except ValidationError as error:
        peer.error("bad_message", f"invalid message: {_describe(error)}")
        return None
    except RecursionError:
        peer.error("bad_message", "invalid message: nested too deeply")
        return None


async def _admit(message: dict, peer: SocketPeer, gate: _Gate) -> bool:
    """Flood control, then size; False when the message is dropped (the page was told)."""
    if not gate.take():
        if gate.flooding:
            gate.metrics.limit("flood", f"{gate.who}: more than {gate.flood_limit} messages dropped within "
                               f"{FLOOD_WINDOW_S:g} s; disconnected")
            await peer.close(CLOSE_POLICY, "too many messages: flooding")
            raise WebSocketDisconnect(CLOSE_POLICY)
        if gate.should_report():
            gate.metrics.limit("message_rate", f"{gate.who}: more than {gate.rate:g} messages per second")
            peer.fail(RateLimited(f"more than {gate.rate:g} messages per second: messages are being dropped"))
        return False
    size = len(message["bytes"]) if message.get("bytes") is not None else len((message.get("text") or "").encode())
    if size > gate.max_bytes:
        gate.metrics.limit("message_size", f"{gate.who}: a message of {size} bytes, the limit is {gate.max_bytes}")
        peer.fail(TooLarge(f"a message of {size} bytes is over the limit of {gate.max_bytes} bytes"))
        return False
    return True


async def _receive(websocket: WebSocket, timeout: float | None = None) -> dict:
    try:
        message = await asyncio.wait_for(websocket.receive(), timeout)
    except RuntimeError:  # receive after a disconnect
        raise WebSocketDisconnect(1000) from None
    if message["type"] == "websocket.disconnect":
        raise WebSocketDisconnect(message.get("code", 1000))
    return message


async def read_hello(websocket: WebSocket, peer: SocketPeer, gate: _Gate, settings: Settings) -> Hello | None:
    """The connection's Hello (None after closing it: no hello in time, or a wrong protocol version)."""
    deadline = time.monotonic() + settings.hello_timeout
    while True:
        try:
            message = await _receive(websocket, max(0.0, deadline - time.monotonic()))
        except TimeoutError:
            await peer.close(CLOSE_POLICY, "no hello")
            return None
        if not await _admit(message, peer, gate):
            continue
        if message.get("text") is None:
            peer.error("protocol", "send hello first (no audio before it)")
            continue
        parsed = _parse(message["text"], peer)
        if parsed is None:
            continue
        if not isinstance(parsed, Hello):
            peer.error("protocol", f"send hello first, not {parsed.type}")  # type: ignore[attr-defined]
            continue
        if parsed.protocol != PROTOCOL_VERSION:
            peer.error("protocol", f"this server speaks protocol {PROTOCOL_VERSION}, the page {parsed.protocol}")
            await peer.close(CLOSE_PROTOCOL, "protocol version mismatch")
            return None
        return parsed


async def refuse(peer: SocketPeer, error: BabblerError) -> None:
    """Tell the page why it is refused, then close the socket with the error's close code
    (:func:`babbler.server.failures.close_code`: 4401 no token, 4403 a wrong one, 1013 full or busy)."""
    peer.fail(error)
    await peer.close(close_code(error) or CLOSE_SERVER_ERROR, error.message)


async def _exists(hub: LiveHub, robot_id: int) -> bool:
    if not 0 <= robot_id <= 2**63 - 1:
        return False
    try:
        await asyncio.to_thread(hub.store.get_robot, robot_id)
    except NotFoundError:
        return False
    return True


class _Place:
    """A socket's place: one of the doorway's while it has not said Hello, then one of the server's
    connections (see :mod:`babbler.server.doorway`)."""

    def __init__(self, websocket: WebSocket, hub: LiveHub) -> None:
        self.hub = hub
        self.doorway: Doorway = websocket.app.state.doorway
        self.address = websocket.client.host if websocket.client else "?"
        self.held = False

    async def greet(self, websocket: WebSocket, peer: SocketPeer, gate: _Gate, settings: Settings) -> Hello | None:
        """The socket's Hello, read while it waits in the doorway (None after closing it)."""
        refusal = self.doorway.enter(self.address)
        if refusal is not None:
            await self._refuse(peer, refusal)
            return None
        try:
            return await read_hello(websocket, peer, gate, settings)
        finally:
            self.doorway.leave(self.address)

    async def take(self, peer: SocketPeer) -> bool:
        """Take a connection slot (past the Hello and the token); False after closing the socket (1013)."""
        refusal = self.doorway.admit(self.address)
        if refusal is not None:
            await self._refuse(peer, refusal)
            return False
        if not self.hub.open_connection():
            self.doorway.release(self.address)
            await refuse(peer, Conflict("the server has its maximum of connections; try again later"))
            return False
        self.held = True
        return True

    def give_back(self) -> None:
        if self.held:
            self.held = False
            self.hub.close_connection()
            self.doorway.release(self.address)

    async def _refuse(self, peer: SocketPeer, refusal: Refusal) -> None:
        self.hub.metrics.limit(refusal.limit, refusal.reason)
        await refuse(peer, Conflict(refusal.reason))


async def _handshake(websocket: WebSocket, peer: SocketPeer, gate: _Gate, hub: LiveHub, robot_id: int,
                     settings: Settings, access: Access, place: _Place) -> LiveSession | None:
    hello = await place.greet(websocket, peer, gate, settings)
    if hello is None:
        return None
    decision = await asyncio.to_thread(access.robot, robot_id, hello.token)
    if not decision.allowed:
        hub.metrics.refused("robot socket", f"robot {robot_id} ({gate.who}): {decision.reason}")
        await refuse(peer, decision.error())
        return None
    if not await place.take(peer):
        return None
    if not await _exists(hub, robot_id):
        await peer.close(CLOSE_UNKNOWN_ROBOT, f"robot {robot_id} does not exist")
        return None
    try:
        return await hub.join(robot_id, peer)
    except Conflict as busy:  # the robot has all its pages, or is live on another instance
        await refuse(peer, busy)
        return None


async def _dispatch_text(text: str, peer: SocketPeer, session: LiveSession, received: float) -> None:
    parsed = _parse(text, peer)
    if parsed is None:
        return
    if isinstance(parsed, Hello):
        peer.error("protocol", "hello was already received")
    elif isinstance(parsed, RewardMessage):
        await session.reward(peer, parsed, received)
    elif isinstance(parsed, UndoMessage):
        await session.undo(peer, parsed.request_id)
    elif isinstance(parsed, ControlMessage):
        await session.control(parsed.action)
    elif isinstance(parsed, TeacherMessage):
        try:
            await session.set_teacher(parsed)
        except ValueError as error:
            peer.error("bad_message", f"the {parsed.mode} teacher refused: {error}")
    elif isinstance(parsed, PacingMessage):
        await session.set_pacing(parsed.mode, parsed.tick_seconds, parsed.turn_timeout)


class _AudioBudget:
    """Seconds of microphone audio one connection may still send: refilled at
    :attr:`Settings.max_audio_seconds_per_second`, holding twice that (a token bucket). It bounds the
    ear's work per page, whatever the frames' sample rate: 256 KiB at 4 kHz is 33 s of audio."""

    def __init__(self, settings: Settings) -> None:
        self.rate = settings.max_audio_seconds_per_second
        self.capacity = 2.0 * self.rate
        self.level = self.capacity
        self.stamp = time.monotonic()

    def take(self, seconds: float) -> bool:
        now = time.monotonic()
        self.level = min(self.capacity, self.level + (now - self.stamp) * self.rate)
        self.stamp = now
        if seconds > self.level:
            return False
        self.level -= seconds
        return True


class _AudioLane:
    """One socket's microphone frames, heard in arrival order off the event loop.

    On the loop a frame costs only its header's checks and the audio budget; its samples are
    decoded and heard (converted, checked, and the ear run when enough is pending) in a worker
    thread, under the hub's compute slots like a tick. One task per socket takes the frames in
    order; at most :data:`AUDIO_QUEUE` wait, and a frame that finds the queue full is dropped
    (reported as ``rate_limited``), so a page whose audio the ear cannot keep up with does not
    grow the server's memory.
    """

    def __init__(self, peer: SocketPeer, session: LiveSession, compute: asyncio.Semaphore, max_samples: int,
                 gate: _Gate, budget: _AudioBudget) -> None:
        self.peer, self.session, self.compute, self.max_samples = peer, session, compute, max_samples
        self.gate, self.budget = gate, budget
        self.frames: asyncio.Queue[bytes] = asyncio.Queue(maxsize=AUDIO_QUEUE)
        self.task = asyncio.create_task(self._hear_in_order())

    def offer(self, frame: bytes) -> None:
        """Check a frame's header and the budget (on the loop) and queue it for the ear."""
        try:
            kind, _, sample_rate, samples = audio_header(frame, self.max_samples)
        except AudioFrameError as error:
            self.peer.fail(error)
            return
        if kind != KIND_MICROPHONE:
            self.peer.error("bad_audio", f"a page may send only microphone audio (kind {KIND_MICROPHONE}), "
                                         f"not kind {kind}")
            return
        if not self.budget.take(samples / sample_rate):
            self._dropped(f"more than {self.budget.rate:g} seconds of audio per second")
            return
        try:
            self.frames.put_nowait(frame)
        except asyncio.QueueFull:
            self._dropped(f"{AUDIO_QUEUE} audio frames are already waiting for the ear")

    def close(self) -> None:
        self.task.cancel()

    def _dropped(self, why: str) -> None:
        if self.gate.should_report():
            self.gate.metrics.limit("audio_rate", f"{self.gate.who}: {why}")
            self.peer.fail(RateLimited(f"{why}: audio is being dropped"))

    async def _hear_in_order(self) -> None:
        while True:
            frame = await self.frames.get()
            try:
                async with self.compute:
                    problem = await asyncio.to_thread(self._hear, frame)
            except Exception:
                log.exception("a microphone frame could not be heard")
                problem = "the server could not hear that frame"
            if problem is not None:
                self.peer.error("bad_audio", problem)

    def _hear(self, frame: bytes) -> str | None:
        """Decode and hear one frame (worker thread); what was wrong with it, or None."""
        try:
            _, utterance_id, sample_rate, samples = decode_audio(frame, self.max_samples)
            self.session.hear(samples, sample_rate, echo=utterance_id != 0)
        except AudioFrameError as error:
            return str(error)
        except ValueError as error:
            return f"the ear cannot take this audio: {error}"
        return None


async def _open(websocket: WebSocket) -> tuple[Settings, LiveHub, Access] | None:
    """Accept a socket and pass the gates every socket shares before its Hello: origin (1008) and a
    started server (1011). None when the socket was closed. (It takes a connection slot only past
    its Hello: :class:`_Place`.)"""
    settings: Settings = websocket.app.state.settings
    hub: LiveHub | None = getattr(websocket.app.state, "hub", None)
    access: Access | None = getattr(websocket.app.state, "access", None)
    await websocket.accept()
    if not websocket.app.state.hosts.origin_allowed(websocket.headers.get("origin")):
        await websocket.close(code=CLOSE_POLICY, reason="origin not allowed")
        return None
    if hub is None or access is None:
        await websocket.close(code=CLOSE_SERVER_ERROR, reason="the server is not started")
        return None
    return settings, hub, access


@router.websocket("/ws/robots/{robot_id}")
async def robot_socket(websocket: WebSocket, robot_id: int) -> None:
    """A page's connection to robot ``robot_id`` (protocol: :mod:`babbler.server.protocol`)."""
    opened = await _open(websocket)
    if opened is None:
        return
    settings, hub, access = opened
    place = _Place(websocket, hub)
    try:
        await _serve_robot(websocket, robot_id, settings, hub, access, place)
    finally:
        place.give_back()


async def _serve_robot(websocket: WebSocket, robot_id: int, settings: Settings, hub: LiveHub,
                       access: Access, place: _Place) -> None:
    # Where tokens are required, only a page whose token opens the robot learns whether it exists.
    if not access.required and not await _exists(hub, robot_id):
        await websocket.close(code=CLOSE_UNKNOWN_ROBOT, reason=f"robot {robot_id} does not exist")
        return
    client = websocket.client.host if websocket.client else "?"
    peer = SocketPeer(websocket)
    gate = _Gate(settings, hub.metrics, f"robot {robot_id} socket from {client}")
    max_samples = max(0, (settings.max_message_bytes - AUDIO_HEADER.size) // 2)
    budget = _AudioBudget(settings)
    session: LiveSession | None = None
    lane: _AudioLane | None = None
    try:
        session = await _handshake(websocket, peer, gate, hub, robot_id, settings, access, place)
        if session is not None:
            lane = _AudioLane(peer, session, hub.compute, max_samples, gate, budget)
        while session is not None:
            message = await _receive(websocket)
            received = time.perf_counter()
            if not await _admit(message, peer, gate):
                continue
            try:
                if message.get("text") is not None:
                    await _dispatch_text(message["text"], peer, session, received)
                elif message.get("bytes") is not None and lane is not None:
                    lane.offer(message["bytes"])
            except BabblerError as error:
                peer.fail(error)
            except Exception:
                log.exception("robot %s: a message could not be handled", robot_id)
                peer.error("internal", "the server could not handle that message; the robot carries on")
    except (WebSocketDisconnect, NotFoundError):
        pass
    finally:
        if lane is not None:
            lane.close()
        hub.release(session, peer, peer.stop)


@router.websocket("/ws/host")
async def host_socket(websocket: WebSocket) -> None:
    """The teacher's projector: after a Hello carrying the host token (none needed where tokens are
    not required), a :class:`~babbler.server.models.HostSnapshot` (the JSON of ``GET /api/host/robots``)
    at once and then every :attr:`Settings.host_update_seconds`: one snapshot shared by every host
    socket (:class:`~babbler.server.board.SharedSnapshot`), and at most :data:`HOST_QUEUE` waiting for
    a page that does not read. The page sends nothing after
    its Hello (anything else gets an ``ErrorMessage`` "protocol"). Same gates as a robot's socket:
    origin (1008), doorway (1013), hello (1008/1002), token ("refused", then 4401/4403), room
    (1013), flood, size.
    """
    opened = await _open(websocket)
    if opened is None:
        return
    settings, hub, access = opened
    place = _Place(websocket, hub)
    client = place.address
    peer = SocketPeer(websocket)
    gate = _Gate(settings, hub.metrics, f"host socket from {client}")
    sender: asyncio.Task | None = None
    shared: SharedSnapshot = websocket.app.state.board

    async def send_snapshots() -> None:
        while True:
            try:
                text = await shared.json()
                # A page that does not read keeps one snapshot waiting, not one per period.
                if peer.queued < HOST_QUEUE:
                    peer.send_text(text)
                else:
                    peer.dropped += 1
            except Exception:
                log.exception("the host view could not be built")
            await asyncio.sleep(settings.host_update_seconds)

    try:
        hello = await place.greet(websocket, peer, gate, settings)
        if hello is None:
            return
        decision = access.host(hello.token)
        if not decision.allowed:
            hub.metrics.refused("host socket", f"from {client}: {decision.reason}")
            await refuse(peer, decision.error())
            return
        if not await place.take(peer):
            return
        sender = asyncio.create_task(send_snapshots(), name="host-view")
        while True:
            message = await _receive(websocket)
            if await _admit(message, peer, gate):
                peer.error("protocol", "the host socket takes no messages after hello")
    except WebSocketDisconnect:
        pass
    finally:
        place.give_back()
        hub.release(None, peer, partial(_stop_host_view, sender, peer))


async def _stop_host_view(sender: asyncio.Task | None, peer: SocketPeer) -> None:
    """End a closed host socket's snapshot loop and sender, in a task of the hub's
    (:meth:`~babbler.server.live.hub.LiveHub.release`: the socket's own task may be cancelled meanwhile)."""
    if sender is not None:
        sender.cancel()
        await asyncio.gather(sender, return_exceptions=True)
    await peer.stop()
