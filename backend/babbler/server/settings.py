"""Server settings, read once at start-up from arguments or ``BABBLER_*`` variables."""

from __future__ import annotations

import ipaddress
import math
import os
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from babbler.paths import DEFAULT_DB, FRONTEND_DIST
from babbler.server.protocol import TEACHER_MODES

PACINGS = ("continuous", "turn-taking")


@dataclass(frozen=True)
class Settings:
    """Everything the app needs to know about its environment.

    Read from ``BABBLER_*`` environment variables by :meth:`from_env` (``BABBLER_`` + the attribute's
    name in capitals; ``BABBLER_DB`` for ``db_path``), with the defaults below. The groups: where to listen and what to serve
    (``host``, ``port``, ``db_path``, ``database_url``, ``frontend_dist``); who may connect
    (``allowed_origins``, ``public_names``, ``require_tokens``, ``host_token``, ``open_creation``);
    what an outsider can make the server spend (the ``max_*`` limits, ``flood_disconnect_after``,
    ``hello_timeout``, ``max_audio_seconds_per_second``); how robots live (``checkpoint_every``,
    ``tick_seconds``, ``pacing``, ``turn_timeout``, ``teacher``, ``voice_rms``, ``reconnect_grace``,
    ``durability``); and how the process runs (``compute_slots``, ``malloc_arenas``,
    ``worker_threads``, ``profile_to``, ``host_update_seconds``, ``host_curve_points``). Each
    attribute's meaning and units: ``docs/reference/settings.md``.
    """

    host: str = "127.0.0.1"
    port: int = 8000
    db_path: Path = field(default_factory=lambda: DEFAULT_DB)
    database_url: str | None = field(default=None, repr=False)
    frontend_dist: Path = field(default_factory=lambda: FRONTEND_DIST)
    allowed_origins: tuple[str, ...] = ()
    public_names: tuple[str, ...] = ()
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
    hello_timeout: float = 3.0
    max_audio_seconds_per_second: float = 2.0
    max_waiting_sockets: int = 64
    max_waiting_per_address: int = 8
    max_connections_per_address: int = 32
    require_tokens: bool | None = None
    host_token: str | None = field(default=None, repr=False)
    open_creation: bool | None = None
    max_robots: int = 200
    max_connections: int = 300
    max_connections_per_robot: int = 4
    max_brain_unpacked_bytes: int = 256 * 1024 * 1024
    reconnect_grace: float = 30.0
    host_update_seconds: float = 1.0
    host_curve_points: int = 60
    durability: str = "rewards"
    compute_slots: int = 0
    malloc_arenas: int = 2
    worker_threads: int = 64
    profile_to: Path | None = None

    @property
    def store_url(self) -> str:
        """What :func:`babbler.store.open_store` opens: ``database_url``, else ``sqlite:///<db_path>``."""
        return self.database_url or f"sqlite:///{self.db_path}"

    def __post_init__(self) -> None:
        object.__setattr__(self, "db_path", Path(self.db_path))
        object.__setattr__(self, "frontend_dist", Path(self.frontend_dist))
        if self.profile_to is not None:
            object.__setattr__(self, "profile_to", Path(self.profile_to))
        object.__setattr__(self, "allowed_origins", tuple(o.rstrip("/").lower() for o in self.allowed_origins))
        object.__setattr__(self, "public_names", tuple(_public_name(n) for n in self.public_names))
        for name in ("max_message_bytes", "max_messages_per_second", "flood_disconnect_after",
                     "max_brain_file_bytes", "checkpoint_every", "max_robots", "max_connections",
                     "max_connections_per_robot", "max_brain_unpacked_bytes", "host_curve_points",
                     "worker_threads", "max_waiting_sockets", "max_waiting_per_address",
                     "max_connections_per_address"):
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
        if self.database_url is not None and "://" not in self.database_url:
            raise ValueError(f"database_url must be a URL such as postgresql://…, got {self.database_url!r}")
        if self.durability not in ("rewards", "full"):
            raise ValueError(f"durability must be 'rewards' or 'full', got {self.durability!r}")
        if self.teacher not in TEACHER_MODES:
            raise ValueError(f"teacher must be one of {TEACHER_MODES}, got {self.teacher!r}")
        for name in ("turn_timeout", "hello_timeout"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be > 0 seconds, got {value!r}")
        if not (math.isfinite(self.max_audio_seconds_per_second) and 1 <= self.max_audio_seconds_per_second <= 60):
            raise ValueError(f"max_audio_seconds_per_second must be between 1 and 60, got "
                             f"{self.max_audio_seconds_per_second!r}")
        if not (math.isfinite(self.voice_rms) and 0 < self.voice_rms < 1):
            raise ValueError(f"voice_rms must be in (0, 1), got {self.voice_rms!r}")
        if not (math.isfinite(self.reconnect_grace) and 0 <= self.reconnect_grace <= 3600):
            raise ValueError(f"reconnect_grace must be between 0 and 3600 seconds, got {self.reconnect_grace!r}")
        if not (math.isfinite(self.host_update_seconds) and 0.05 <= self.host_update_seconds <= 60):
            raise ValueError(f"host_update_seconds must be between 0.05 and 60, got {self.host_update_seconds!r}")
        for name in ("require_tokens", "open_creation"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, bool):
                raise ValueError(f"{name} must be true, false or None (auto), got {value!r}")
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

    @property
    def creation_open(self) -> bool:
        """Whether a robot may be created without the host or class token: :attr:`open_creation`, or
        when it is None, true unless tokens are required."""
        return (not self.tokens_required) if self.open_creation is None else self.open_creation

    @classmethod
    def from_env(cls, **overrides: object) -> "Settings":
        """Settings from ``BABBLER_<FIELD>`` variables (``BABBLER_DB`` for ``db_path``,
        ``BABBLER_ALLOWED_ORIGINS`` and ``BABBLER_PUBLIC_NAMES`` comma-separated), with explicit overrides winning."""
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


def _public_name(name: str) -> str:
    cleaned = name.strip().strip("[]").rstrip(".").lower()
    if not cleaned or not cleaned.isascii() or any(c in cleaned for c in "/@?#% ") or (
            ":" in cleaned and not _is_address(cleaned)):
        raise ValueError(f"public_names holds host names without scheme or port, got {name!r}")
    return cleaned


def _is_address(text: str) -> bool:
    try:
        ipaddress.ip_address(text)
    except ValueError:
        return False
    return True


def _parse(name: str, text: str) -> Any:
    defaults = Settings.__dataclass_fields__[name].default
    if name in ("db_path", "frontend_dist"):
        return Path(text)
    if name == "profile_to":
        return Path(text) if text.strip() else None
    if name in ("require_tokens", "open_creation"):
        lowered = text.strip().lower()
        if lowered in ("", "auto"):
            return None
        if lowered in ("1", "true", "yes", "on"):
            return True
        if lowered in ("0", "false", "no", "off"):
            return False
        raise ValueError(f"BABBLER_{name.upper()}={text!r} must be true, false or auto")
    if name in ("host_token", "database_url"):
        return text.strip() or None
    if name in ("allowed_origins", "public_names"):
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
