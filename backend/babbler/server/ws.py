"""The WebSocket endpoints: ``/ws/robots/{robot_id}``, one page's connection to a live robot, and
``/ws/host``, the host view (:func:`host_socket`).

Every connection goes through the same gates, in order, and nothing a page sends can stop
the robot or touch its brain except the messages of the protocol:

1. **Origin.** A browser's Origin must be the server's own (same host and port as the
   request's Host) or one of :attr:`Settings.allowed_origins`; otherwise the socket is
   accepted only to be closed with code 1008. No Origin header means a non-browser client
   (a script, the latency bench): allowed. (Cross-site WebSocket hijacking needs a
   browser, and browsers always send Origin.)
2. **Room.** More than :attr:`Settings.max_connections` sockets open at once (robot and
   host pages together): closed with code 1013 (try again later).
3. **Robot.** An unknown robot: closed with code 4404.
4. **Hello.** The first message must be :class:`~babbler.server.protocol.Hello` within
   :attr:`Settings.hello_timeout` (else code 1008); another message first gets an
   ``ErrorMessage`` "protocol" and the page may still say hello. A wrong protocol version
   gets "protocol" and code 1002.
5. **Token.** ``Hello.token`` is checked as every request is (:mod:`babbler.server.access`):
   the robot's token or the host token opens the robot; no token passes only where tokens
   are not required. Refused: an ``ErrorMessage`` "refused", then code 4401 (no token) or
   4403 (a token that does not open this robot). The token is only ever read from the
   Hello, never from the socket's URL.
6. **Robot's room.** A robot with :attr:`Settings.max_connections_per_robot` pages already:
   "refused", then code 1013. Then :class:`Welcome`, and the robot's broadcasts.
7. **Flood control.** A token bucket per connection (:attr:`Settings.max_messages_per_second`
   per second, the same burst): excess messages are dropped, with at most one
   "rate_limited" error a second; a connection with more than
   :attr:`Settings.flood_disconnect_after` drops within 10 s is closed with code 1008.
8. **Size.** A message over :attr:`Settings.max_message_bytes`: "too_large", dropped.
9. **Validation.** Text frames: JSON ("bad_json" otherwise), then the pydantic
   ``client_message_adapter`` ("bad_message" naming each wrong field or the unknown type).
   Binary frames: :func:`~babbler.server.protocol.decode_audio`, only kind 2 (microphone)
   and only rates the ear takes ("bad_audio" with the reason otherwise).

Each error is answered with an :class:`ErrorMessage` and the connection carries on. Every limit
hit is also a WARNING line on the logger ``babbler.server`` (:meth:`~babbler.server.metrics.Metrics.limit`).

Reconnecting. A page whose socket dropped opens a new one and says hello again (with the
same token); within :attr:`Settings.reconnect_grace` seconds it is attached to the same live
session (see :class:`~babbler.server.live.LiveHub`), so it should re-send every reward it
has no acknowledgement for: each is applied once — a second sending of a committed reward
is acknowledged as "duplicate".
"""

from __future__ import annotations

import asyncio
import json
import logging
import time
from collections import deque
from collections.abc import Callable
from functools import partial
from urllib.parse import urlsplit

from fastapi import APIRouter, WebSocket, WebSocketDisconnect
from pydantic import ValidationError

from babbler.server import board
from babbler.server.access import Access
from babbler.server.live import LiveHub, LiveSession
from babbler.server.live.hub import RobotFull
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
    decode_audio,
)
from babbler.server.settings import Settings
from babbler.store import NotFoundError

__all__ = ["CLOSE_FULL", "CLOSE_NO_TOKEN", "CLOSE_WRONG_TOKEN", "SocketPeer", "origin_allowed", "router"]

log = logging.getLogger(__name__)

router = APIRouter()

CLOSE_POLICY = 1008
CLOSE_PROTOCOL = 1002
CLOSE_UNKNOWN_ROBOT = 4404
CLOSE_NO_TOKEN = 4401
CLOSE_WRONG_TOKEN = 4403
CLOSE_FULL = 1013
FLOOD_WINDOW_S = 10.0
SEND_QUEUE = 512  # messages waiting for a slow page; beyond, new ones are dropped for it
_DEFAULT_PORTS = {"http": 80, "ws": 80, "https": 443, "wss": 443}


def origin_allowed(origin: str | None, host: str | None, scheme: str, allowed: tuple[str, ...]) -> bool:
    """Whether a browser at ``origin`` may connect to this server (reached as ``host`` over ``scheme``).

    ``origin`` None (no header) is a non-browser client: allowed. Otherwise the origin's
    host and port (default ports filled in) must equal the Host header's, or the origin must
    be listed in ``allowed`` (lower case, no trailing slash).
    """
    if origin is None:
        return True
    origin = origin.strip().rstrip("/").lower()
    if origin in allowed:
        return True
    try:
        parsed = urlsplit(origin)
        origin_port = parsed.port or _DEFAULT_PORTS.get(parsed.scheme)
        served = urlsplit(f"//{host or ''}")
        served_port = served.port or _DEFAULT_PORTS.get(scheme)
    except ValueError:  # a malformed port
        return False
    if parsed.scheme not in ("http", "https") or not parsed.hostname or not served.hostname:
        return False
    return (parsed.hostname, origin_port) == (served.hostname.lower(), served_port)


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

    def send_text(self, text: str) -> None:
        self._put(("text", text, None))

    def send_bytes(self, data: bytes, on_sent: Callable[[], None] | None = None) -> None:
        self._put(("bytes", data, on_sent))

    def error(self, code: str, message: str) -> None:
        self.send_text(ErrorMessage(code=code, message=message).model_dump_json())  # type: ignore[arg-type]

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
            peer.error("rate_limited", f"more than {gate.rate:g} messages per second: messages are being dropped")
        return False
    size = len(message["bytes"]) if message.get("bytes") is not None else len((message.get("text") or "").encode())
    if size > gate.max_bytes:
        gate.metrics.limit("message_size", f"{gate.who}: a message of {size} bytes, the limit is {gate.max_bytes}")
        peer.error("too_large", f"a message of {size} bytes is over the limit of {gate.max_bytes} bytes")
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


async def refuse(peer: SocketPeer, status: int, reason: str) -> None:
    """Tell the page why its token was refused, then close (4401: no token, 4403: a wrong one)."""
    peer.error("refused", reason)
    await peer.close(CLOSE_NO_TOKEN if status == 401 else CLOSE_WRONG_TOKEN, reason)


async def _handshake(websocket: WebSocket, peer: SocketPeer, gate: _Gate, hub: LiveHub, robot_id: int,
                     settings: Settings, access: Access) -> LiveSession | None:
    hello = await read_hello(websocket, peer, gate, settings)
    if hello is None:
        return None
    decision = await asyncio.to_thread(access.robot, robot_id, hello.token)
    if not decision.allowed:
        hub.metrics.refused("robot socket", f"robot {robot_id} ({gate.who}): {decision.reason}")
        await refuse(peer, decision.status, decision.reason)
        return None
    try:
        return await hub.join(robot_id, peer)
    except RobotFull as full:
        peer.error("refused", f"{full}; close one of its pages first")
        await peer.close(CLOSE_FULL, "the robot has its maximum of pages")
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


def _dispatch_audio(frame: bytes, peer: SocketPeer, session: LiveSession, max_samples: int) -> None:
    try:
        kind, utterance_id, sample_rate, samples = decode_audio(frame, max_samples)
    except AudioFrameError as error:
        peer.error("bad_audio", str(error))
        return
    if kind != KIND_MICROPHONE:
        peer.error("bad_audio", f"a page may send only microphone audio (kind {KIND_MICROPHONE}), not kind {kind}")
        return
    try:
        session.hear(samples, sample_rate, echo=utterance_id != 0)
    except ValueError as error:
        peer.error("bad_audio", f"the ear cannot take this audio: {error}")


async def _open(websocket: WebSocket) -> tuple[Settings, LiveHub, Access] | None:
    """Accept a socket and pass the gates every socket shares: origin (1008), a started server
    (1011) and room for one more connection (1013). None when the socket was closed; otherwise
    the caller holds a connection slot and must call ``hub.close_connection()``."""
    settings: Settings = websocket.app.state.settings
    hub: LiveHub | None = getattr(websocket.app.state, "hub", None)
    access: Access | None = getattr(websocket.app.state, "access", None)
    await websocket.accept()
    if not origin_allowed(websocket.headers.get("origin"), websocket.headers.get("host"), websocket.url.scheme,
                          settings.allowed_origins):
        await websocket.close(code=CLOSE_POLICY, reason="origin not allowed")
        return None
    if hub is None or access is None:
        await websocket.close(code=1011, reason="the server is not started")
        return None
    if not hub.open_connection():
        await websocket.close(code=CLOSE_FULL, reason="the server has its maximum of connections")
        return None
    return settings, hub, access


@router.websocket("/ws/robots/{robot_id}")
async def robot_socket(websocket: WebSocket, robot_id: int) -> None:
    """A page's connection to robot ``robot_id`` (protocol: :mod:`babbler.server.protocol`)."""
    opened = await _open(websocket)
    if opened is None:
        return
    settings, hub, access = opened
    try:
        await _serve_robot(websocket, robot_id, settings, hub, access)
    finally:
        hub.close_connection()


async def _serve_robot(websocket: WebSocket, robot_id: int, settings: Settings, hub: LiveHub,
                       access: Access) -> None:
    if not 0 <= robot_id <= 2**63 - 1:
        await websocket.close(code=CLOSE_UNKNOWN_ROBOT, reason=f"robot {robot_id} does not exist")
        return
    try:
        await asyncio.to_thread(hub.store.get_robot, robot_id)
    except NotFoundError:
        await websocket.close(code=CLOSE_UNKNOWN_ROBOT, reason=f"robot {robot_id} does not exist")
        return
    client = websocket.client.host if websocket.client else "?"
    peer = SocketPeer(websocket)
    gate = _Gate(settings, hub.metrics, f"robot {robot_id} socket from {client}")
    max_samples = max(0, (settings.max_message_bytes - AUDIO_HEADER.size) // 2)
    session: LiveSession | None = None
    try:
        session = await _handshake(websocket, peer, gate, hub, robot_id, settings, access)
        while session is not None:
            message = await _receive(websocket)
            received = time.perf_counter()
            if not await _admit(message, peer, gate):
                continue
            try:
                if message.get("text") is not None:
                    await _dispatch_text(message["text"], peer, session, received)
                elif message.get("bytes") is not None:
                    _dispatch_audio(message["bytes"], peer, session, max_samples)
            except Exception:
                log.exception("robot %s: a message could not be handled", robot_id)
                peer.error("internal", "the server could not handle that message; the robot carries on")
    except (WebSocketDisconnect, NotFoundError):
        pass
    finally:
        hub.release(session, peer, peer.stop)


@router.websocket("/ws/host")
async def host_socket(websocket: WebSocket) -> None:
    """The teacher's projector: after a Hello carrying the host token (none needed where tokens are
    not required), a :class:`~babbler.server.models.HostSnapshot` (the JSON of ``GET /api/host/robots``)
    at once and then every :attr:`Settings.host_update_seconds`. The page sends nothing after
    its Hello (anything else gets an ``ErrorMessage`` "protocol"). Same gates as a robot's socket:
    origin (1008), room (1013), hello (1008/1002), token ("refused", then 4401/4403), flood, size.
    """
    opened = await _open(websocket)
    if opened is None:
        return
    settings, hub, access = opened
    client = websocket.client.host if websocket.client else "?"
    peer = SocketPeer(websocket)
    gate = _Gate(settings, hub.metrics, f"host socket from {client}")
    sender: asyncio.Task | None = None

    async def send_snapshots() -> None:
        while True:
            try:
                snapshot = await board.snapshot(hub, hub.store, settings.host_curve_points)
                peer.send_text(snapshot.model_dump_json())
            except Exception:
                log.exception("the host view could not be built")
            await asyncio.sleep(settings.host_update_seconds)

    try:
        hello = await read_hello(websocket, peer, gate, settings)
        if hello is None:
            return
        decision = access.host(hello.token)
        if not decision.allowed:
            hub.metrics.refused("host socket", f"from {client}: {decision.reason}")
            await refuse(peer, decision.status, decision.reason)
            return
        sender = asyncio.create_task(send_snapshots(), name="host-view")
        while True:
            message = await _receive(websocket)
            if await _admit(message, peer, gate):
                peer.error("protocol", "the host socket takes no messages after hello")
    except WebSocketDisconnect:
        pass
    finally:
        hub.close_connection()
        hub.release(None, peer, partial(_stop_host_view, sender, peer))


async def _stop_host_view(sender: asyncio.Task | None, peer: SocketPeer) -> None:
    """End a closed host socket's snapshot loop and sender, in a task of the hub's
    (:meth:`~babbler.server.live.hub.LiveHub.release`: the socket's own task may be cancelled meanwhile)."""
    if sender is not None:
        sender.cancel()
        await asyncio.gather(sender, return_exceptions=True)
    await peer.stop()
