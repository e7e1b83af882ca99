"""Server settings, read once at start-up from arguments or ``BABBLER_*`` variables (pydantic-settings)."""

from __future__ import annotations

import ipaddress
from pathlib import Path
from typing import Annotated, Any

from pydantic import BeforeValidator, Field, ValidationError, ValidationInfo, field_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict

from babbler import validation
from babbler.errors import BabblerError, InvalidInput, WrongType
from babbler.paths import DEFAULT_DB, FRONTEND_DIST
from babbler.server.protocol import TEACHER_MODES

__all__ = ["PACINGS", "DURABILITIES", "Settings", "SettingsError", "is_loopback"]

PACINGS = ("continuous", "turn-taking")
DURABILITIES = ("rewards", "full")
_PREFIX = "BABBLER_"
_DB_VARIABLE = "BABBLER_DB"
_TRUE = ("1", "true", "yes", "on")
_FALSE = ("0", "false", "no", "off")


class SettingsError(InvalidInput):
    """A setting (an argument or a ``BABBLER_*`` variable) that the server cannot start with; the message
    names the variable."""


def _no_bool(value: Any) -> Any:
    if isinstance(value, bool):
        raise WrongType(f"must be a number, not {value}")
    return value


def _comma_list(value: Any) -> Any:
    if isinstance(value, str):  # a variable: comma-separated
        return tuple(part.strip() for part in value.split(",") if part.strip())
    return value


def _blank_is_none(value: Any) -> Any:
    if isinstance(value, str):
        return value.strip() or None
    return value


def _auto_flag(value: Any) -> bool | None:
    """``true``/``false`` words, or None for ``auto`` or blank."""
    if isinstance(value, str):
        lowered = value.strip().lower()
        if lowered in ("", "auto"):
            return None
        if lowered in _TRUE + _FALSE:
            return lowered in _TRUE
        raise InvalidInput(f"must be true, false or auto, got {value!r}")
    return value


Count = Annotated[int, BeforeValidator(_no_bool)]
Seconds = Annotated[float, BeforeValidator(_no_bool)]
Names = Annotated[tuple[str, ...], NoDecode, BeforeValidator(_comma_list)]
Flag = Annotated[bool | None, BeforeValidator(_auto_flag)]
Secret = Annotated[str | None, BeforeValidator(_blank_is_none)]

_AT_LEAST_ONE = ("max_message_bytes", "max_messages_per_second", "flood_disconnect_after", "max_brain_file_bytes",
                 "checkpoint_every", "max_robots", "max_connections", "max_connections_per_robot",
                 "max_brain_unpacked_bytes", "host_curve_points", "worker_threads", "max_waiting_sockets",
                 "max_waiting_per_address", "max_connections_per_address")
_FLAGS = ("require_tokens", "open_creation")
_CHOICES: dict[str, tuple[str, ...]] = {"pacing": PACINGS, "teacher": TEACHER_MODES, "durability": DURABILITIES}
_SECONDS_BOUNDS: dict[str, tuple[float | None, float | None, bool]] = {
    # name: (low, high, low end open)
    "tick_seconds": (0.1, 5.0, False),
    "turn_timeout": (0.0, None, True),
    "hello_timeout": (0.0, None, True),
    "max_audio_seconds_per_second": (1.0, 60.0, False),
    "reconnect_grace": (0.0, 3600.0, False),
    "host_update_seconds": (0.05, 60.0, False),
}


class Settings(BaseSettings):
    """Everything the app needs to know about its environment.

    Each attribute is read from ``BABBLER_`` + its name in capitals (``BABBLER_DB`` for ``db_path``;
    ``BABBLER_ALLOWED_ORIGINS`` and ``BABBLER_PUBLIC_NAMES`` comma-separated), an argument given to the
    constructor winning over the variable; :meth:`from_env` also drops the arguments that are None
    (``babbler serve``'s options left unset). A bad value raises :class:`SettingsError` naming its
    variable. The groups: where to listen and what to serve (``host``, ``port``, ``db_path``,
    ``database_url``, ``frontend_dist``); who may connect (``allowed_origins``, ``public_names``,
    ``require_tokens``, ``host_token``, ``open_creation``); what an outsider can make the server
    spend (the ``max_*`` limits, ``flood_disconnect_after``, ``hello_timeout``,
    ``max_audio_seconds_per_second``); how robots live (``checkpoint_every``, ``tick_seconds``,
    ``pacing``, ``turn_timeout``, ``teacher``, ``voice_rms``, ``reconnect_grace``, ``durability``);
    and how the process runs (``compute_slots``, ``malloc_arenas``, ``worker_threads``,
    ``profile_to``, ``host_update_seconds``, ``host_curve_points``). Each attribute's meaning and
    units: ``docs/reference/settings.md``.
    """

    model_config = SettingsConfigDict(env_prefix=_PREFIX, frozen=True, extra="forbid")

    host: str = "127.0.0.1"
    port: Count = 8000
    db_path: Path = Field(DEFAULT_DB, validation_alias=_DB_VARIABLE)
    database_url: Secret = Field(None, repr=False)
    frontend_dist: Path = FRONTEND_DIST
    allowed_origins: Names = ()
    public_names: Names = ()
    max_message_bytes: Count = 256 * 1024
    max_messages_per_second: Count = 100
    flood_disconnect_after: Count = 5000
    max_brain_file_bytes: Count = 64 * 1024 * 1024
    checkpoint_every: Count = 25
    tick_seconds: Seconds = 1.0
    pacing: str = "continuous"
    turn_timeout: Seconds = 15.0  # a person listens, thinks, then clicks
    teacher: str = "human"
    voice_rms: Seconds = 0.01
    hello_timeout: Seconds = 3.0
    max_audio_seconds_per_second: Seconds = 2.0
    max_waiting_sockets: Count = 64
    max_waiting_per_address: Count = 8
    max_connections_per_address: Count = 32
    require_tokens: Flag = None
    host_token: Secret = Field(None, repr=False)
    open_creation: Flag = None
    max_robots: Count = 200
    max_connections: Count = 300
    max_connections_per_robot: Count = 4
    max_brain_unpacked_bytes: Count = 256 * 1024 * 1024
    reconnect_grace: Seconds = 30.0
    host_update_seconds: Seconds = 1.0
    host_curve_points: Count = 60
    durability: str = "rewards"
    compute_slots: Count = 0
    malloc_arenas: Count = 2
    worker_threads: Count = 64
    profile_to: Annotated[Path | None, BeforeValidator(_blank_is_none)] = None

    def __init__(self, **values: Any) -> None:
        if "db_path" in values:  # the argument is db_path, the variable BABBLER_DB (the field's alias) alone
            values[_DB_VARIABLE] = values.pop("db_path")
        for name in _FLAGS:  # words are for variables; an argument is a bool or None
            if not isinstance(values.get(name), (bool, type(None))):
                raise SettingsError(f"{_variable(name)}: {name} must be True, False or None (auto), got "
                                    f"{values[name]!r}")
        try:
            super().__init__(**values)
        except ValidationError as error:
            raise SettingsError(_describe(error)) from None

    @classmethod
    def from_env(cls, **overrides: object) -> Settings:
        """Settings from the ``BABBLER_*`` variables, with the overrides that are not None winning."""
        return cls(**{name: value for name, value in overrides.items() if value is not None})

    # ------------------------------------------------------------------ checks
    @field_validator(*_AT_LEAST_ONE)
    @classmethod
    def _at_least_one(cls, value: int, info: ValidationInfo) -> int:
        return validation.integer(value, str(info.field_name), 1)

    @field_validator("max_message_bytes")
    @classmethod
    def _message_room(cls, value: int) -> int:
        return validation.integer(value, "max_message_bytes", 1024)

    @field_validator("compute_slots", "malloc_arenas")
    @classmethod
    def _zero_or_more(cls, value: int, info: ValidationInfo) -> int:
        return validation.integer(value, str(info.field_name), 0)

    @field_validator(*_SECONDS_BOUNDS)
    @classmethod
    def _seconds(cls, value: float, info: ValidationInfo) -> float:
        low, high, low_open = _SECONDS_BOUNDS[str(info.field_name)]
        return validation.finite(value, str(info.field_name), low, high, low_open=low_open)

    @field_validator("voice_rms")
    @classmethod
    def _voice_rms(cls, value: float) -> float:
        return validation.finite(value, "voice_rms", 0.0, 1.0, low_open=True, high_open=True)

    @field_validator(*_CHOICES)
    @classmethod
    def _choice(cls, value: str, info: ValidationInfo) -> str:
        return validation.one_of(value, str(info.field_name), _CHOICES[str(info.field_name)])

    @field_validator("database_url")
    @classmethod
    def _database_url(cls, value: str | None) -> str | None:
        if value is not None and "://" not in value:
            raise InvalidInput(f"database_url must be a URL such as postgresql://…, got {value!r}")
        return value

    @field_validator("host_token")
    @classmethod
    def _host_token(cls, value: str | None) -> str | None:
        if value is not None and not (16 <= len(value) <= 256 and value.isprintable() and " " not in value):
            raise InvalidInput("host_token must be 16 to 256 printable characters without spaces")
        return value

    @field_validator("allowed_origins")
    @classmethod
    def _origins(cls, value: tuple[str, ...]) -> tuple[str, ...]:
        return tuple(origin.rstrip("/").lower() for origin in value)

    @field_validator("public_names")
    @classmethod
    def _public_names(cls, value: tuple[str, ...]) -> tuple[str, ...]:
        return tuple(_public_name(name) for name in value)

    # ------------------------------------------------------------------ derived
    @property
    def store_url(self) -> str:
        """What :func:`babbler.store.open_store` opens: ``database_url``, else ``sqlite:///<db_path>``."""
        return self.database_url or f"sqlite:///{self.db_path}"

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


def _variable(field: str) -> str:
    """The environment variable of a field (or of its alias)."""
    return field.upper() if field.upper().startswith(_PREFIX) else _PREFIX + field.upper()


def _describe(error: ValidationError) -> str:
    """One part per bad setting, each naming its variable; a secret's value is never shown."""
    lines = []
    for item in error.errors():
        variable = str(item["loc"][0]) if item["loc"] else ""
        field = "db_path" if variable == _DB_VARIABLE else variable
        cause = (item.get("ctx") or {}).get("error")
        if isinstance(cause, BabblerError):
            reason = cause.message if cause.message.startswith(field) else f"{field} {cause.message}"
        elif field in ("host_token", "database_url"):
            reason = f"{field}: {item['msg']}"
        else:
            reason = f"{field}: {item['msg']} (got {item.get('input')!r})"
        lines.append(f"{_variable(variable)}: {reason}" if variable else reason)
    return "; ".join(lines)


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
        raise InvalidInput(f"public_names holds host names without scheme or port, got {name!r}")
    return cleaned


def _is_address(text: str) -> bool:
    try:
        ipaddress.ip_address(text)
    except ValueError:
        return False
    return True
