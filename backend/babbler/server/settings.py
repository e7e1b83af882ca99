"""Server settings, read once at start-up from arguments or ``BABBLER_*`` variables."""

from __future__ import annotations

import ipaddress
import math
import os
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from babbler.paths import DEFAULT_DB, FRONTEND_DIST

PACINGS = ("continuous", "turn-taking")
TEACHER_MODES = ("human", "stage2", "listening")


@dataclass(frozen=True)
class Settings:
    """Everything the app needs to know about its environment.

    Attributes:
        host: interface to bind; 127.0.0.1 unless told otherwise.
        port: TCP port.
        db_path: the SQLite database file (created on first use).
        frontend_dist: the built web page (``frontend/dist``); served at ``/`` when present.
        allowed_origins: browser origins (``"http://host:port"``) allowed to open a robot's
            WebSocket besides the server's own; a request without an Origin header (a
            non-browser client) is always allowed.
        max_message_bytes: largest WebSocket message (text or binary) a page may send;
            bigger ones are answered with an ``ErrorMessage`` "too_large" and dropped.
        max_messages_per_second: each connection's token bucket refills this many
            messages per second (its burst is the same number); excess messages are
            dropped with one "rate_limited" error per second.
        flood_disconnect_after: a connection that has this many messages dropped within
            10 seconds is closed with code 1008.
        max_brain_file_bytes: largest brain file ``POST /api/robots/import`` accepts (413 beyond).
        checkpoint_every: a live robot's brain is checkpointed every this many ticks
            (and on pause, on its last disconnection and at shutdown).
        tick_seconds: seconds between ticks of a new live session (0.1 to 5).
        pacing: "continuous" or "turn-taking" for a new live session.
        turn_timeout: turn-taking: longest wait for a reward after an utterance (seconds; the page can change it per robot).
        teacher: who teaches a new live session: "human", "stage2" or "listening".
        voice_rms: microphone chunks whose RMS (full scale 1.0) reaches this count as the
            teacher's voice; 0.01 is -40 dBFS, well above a quiet room through a laptop mic.
        hello_timeout: seconds a new connection has to send its Hello.

        require_tokens: whether every robot route and socket needs a token (see
            :mod:`babbler.server.access`). None (the default) decides from ``host``: optional on a
            loopback address (one person at home), mandatory on any other (a classroom).
        host_token: the teacher's token (host view, robot list, import, any robot); at least 16
            characters. None: a fresh random one each start (``babbler serve`` prints it).
        open_creation: whether anyone who reaches the page may create a robot (each student
            makes their own); False: creating needs the host token.
        max_robots: robots the database may hold; creating or importing more is refused (409).
        max_connections: WebSocket connections open at once, robot and host pages together;
            one more is closed with code 1013.
        max_connections_per_robot: pages connected to one robot at once; one more is refused
            (code 1013).
        max_brain_unpacked_bytes: the most an imported brain file may expand to (the sum of
            its members' uncompressed sizes): a decompression bomb is refused before it is read.
        reconnect_grace: seconds a robot whose last page dropped stays open, paused, waiting
            for a page to come back (it then resumes the same live session); 0 closes at once.
        host_update_seconds: period of the host socket's summaries (``/ws/host``).
        host_curve_points: newest ticks per robot in the host view's curves.
        durability: "rewards" (the default) or "full" (see :mod:`babbler.server.durability`).
            Both: nothing committed is lost when the server is killed, and a reward is
            acknowledged only once it is on the disk. "rewards" syncs the disk for rewards
            (many at once) and lets tick commits skip the wait; "full" syncs every commit.
        compute_slots: ticks and states computed at once, across all robots (0: one per CPU).
        malloc_arenas: ``babbler serve`` limits the C library's malloc to this many arenas (glibc's
            ``M_ARENA_MAX``; 0 leaves its default of 8 per CPU): each worker thread would otherwise
            get an arena of its own that keeps its freed memory, and the server's resident memory
            would creep up for minutes.
        worker_threads: threads for brain and store work (the event loop's default executor):
            each live robot may have a tick and a state in flight, and waits for the database
            hold a thread, so a classroom needs more than Python's default (CPUs + 4).
    """

    host: str = "127.0.0.1"
    port: int = 8000
    db_path: Path = field(default_factory=lambda: DEFAULT_DB)
    frontend_dist: Path = field(default_factory=lambda: FRONTEND_DIST)
    allowed_origins: tuple[str, ...] = ()
    max_message_bytes: int = 256 * 1024
    max_messages_per_second: int = 100
    flood_disconnect_after: int = 5000
    max_brain_file_bytes: int = 64 * 1024 * 1024
    checkpoint_every: int = 25
    tick_seconds: float = 1.0
    pacing: str = "continuous"
    turn_timeout: float = 15.0  # a person listens, thinks, then clicks
    teacher: str = "human"
    voice_rms: float = 0.01
    hello_timeout: float = 10.0
    require_tokens: bool | None = None
    host_token: str | None = field(default=None, repr=False)
    open_creation: bool = True
    max_robots: int = 200
    max_connections: int = 300
    max_connections_per_robot: int = 4
    max_brain_unpacked_bytes: int = 512 * 1024 * 1024
    reconnect_grace: float = 30.0
    host_update_seconds: float = 1.0
    host_curve_points: int = 60
    durability: str = "rewards"
    compute_slots: int = 0
    malloc_arenas: int = 2
    worker_threads: int = 64

    def __post_init__(self) -> None:
        object.__setattr__(self, "db_path", Path(self.db_path))
        object.__setattr__(self, "frontend_dist", Path(self.frontend_dist))
        object.__setattr__(self, "allowed_origins", tuple(o.rstrip("/").lower() for o in self.allowed_origins))
        for name in ("max_message_bytes", "max_messages_per_second", "flood_disconnect_after",
                     "max_brain_file_bytes", "checkpoint_every", "max_robots", "max_connections",
                     "max_connections_per_robot", "max_brain_unpacked_bytes", "host_curve_points",
                     "worker_threads"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
        if self.max_message_bytes < 1024:
            raise ValueError(f"max_message_bytes must be >= 1024, got {self.max_message_bytes}")
        if not 0.1 <= self.tick_seconds <= 5.0:
            raise ValueError(f"tick_seconds must be between 0.1 and 5, got {self.tick_seconds}")
        if self.pacing not in PACINGS:
            raise ValueError(f"pacing must be one of {PACINGS}, got {self.pacing!r}")
        for name in ("compute_slots", "malloc_arenas"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ValueError(f"{name} must be an integer >= 0, got {value!r}")
        if self.durability not in ("rewards", "full"):
            raise ValueError(f"durability must be 'rewards' or 'full', got {self.durability!r}")
        if self.teacher not in TEACHER_MODES:
            raise ValueError(f"teacher must be one of {TEACHER_MODES}, got {self.teacher!r}")
        for name in ("turn_timeout", "hello_timeout"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be > 0 seconds, got {value!r}")
        if not (math.isfinite(self.voice_rms) and 0 < self.voice_rms < 1):
            raise ValueError(f"voice_rms must be in (0, 1), got {self.voice_rms!r}")
        if not (math.isfinite(self.reconnect_grace) and 0 <= self.reconnect_grace <= 3600):
            raise ValueError(f"reconnect_grace must be between 0 and 3600 seconds, got {self.reconnect_grace!r}")
        if not (math.isfinite(self.host_update_seconds) and 0.05 <= self.host_update_seconds <= 60):
            raise ValueError(f"host_update_seconds must be between 0.05 and 60, got {self.host_update_seconds!r}")
        if self.require_tokens is not None and not isinstance(self.require_tokens, bool):
            raise ValueError(f"require_tokens must be true, false or None (auto), got {self.require_tokens!r}")
        if self.host_token is not None and (not isinstance(self.host_token, str) or len(self.host_token) < 16
                                            or len(self.host_token) > 256 or not self.host_token.isprintable()
                                            or " " in self.host_token):
            raise ValueError("host_token must be 16 to 256 printable characters without spaces")

    @property
    def loopback(self) -> bool:
        """Whether the server is bound to a loopback address only (127.0.0.0/8, ::1, localhost)."""
        return is_loopback(self.host)

    @property
    def tokens_required(self) -> bool:
        """Whether requests and sockets must carry a token: :attr:`require_tokens`, or when it is
        None, true unless the server is bound to a loopback address."""
        return (not self.loopback) if self.require_tokens is None else self.require_tokens

    @classmethod
    def from_env(cls, **overrides: object) -> "Settings":
        """Settings from ``BABBLER_<FIELD>`` variables (``BABBLER_DB`` for ``db_path``,
        ``BABBLER_ALLOWED_ORIGINS`` comma-separated), with explicit overrides winning."""
        values: dict[str, Any] = {}
        for spec in fields(cls):
            variable = "BABBLER_DB" if spec.name == "db_path" else f"BABBLER_{spec.name.upper()}"
            if variable in os.environ:
                values[spec.name] = _parse(spec.name, os.environ[variable])
        values.update({k: v for k, v in overrides.items() if v is not None})
        return cls(**values)


def is_loopback(host: str) -> bool:
    """Whether ``host`` (an address or ``localhost``) reaches only this machine."""
    if host.strip().lower() in ("localhost", "localhost.localdomain"):
        return True
    try:
        return ipaddress.ip_address(host.strip().strip("[]")).is_loopback
    except ValueError:
        return False


def _parse(name: str, text: str) -> Any:
    defaults = Settings.__dataclass_fields__[name].default
    if name in ("db_path", "frontend_dist"):
        return Path(text)
    if name == "require_tokens":
        lowered = text.strip().lower()
        if lowered in ("", "auto"):
            return None
        if lowered in ("1", "true", "yes", "on"):
            return True
        if lowered in ("0", "false", "no", "off"):
            return False
        raise ValueError(f"BABBLER_REQUIRE_TOKENS={text!r} must be true, false or auto")
    if name == "host_token":
        return text.strip() or None
    if name == "allowed_origins":
        return tuple(part.strip() for part in text.split(",") if part.strip())
    try:
        if isinstance(defaults, bool):
            if text.strip().lower() not in ("1", "true", "yes", "on", "0", "false", "no", "off"):
                raise ValueError
            return text.strip().lower() in ("1", "true", "yes", "on")
        if isinstance(defaults, int):
            return int(text)
        if isinstance(defaults, float):
            return float(text)
    except ValueError:
        raise ValueError(f"BABBLER_{name.upper()}={text!r} is not a valid {type(defaults).__name__}") from None
    return text
