"""REST shapes: one family per resource (input, stored and returned shapes never mix)."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from babbler import learners, validation
from babbler.errors import InvalidInput
from babbler.brain.babbling import robot_learner
from babbler.mouth.voices import VOICE_NAMES
from babbler.server.protocol import TeacherMode

Voice = Literal[VOICE_NAMES]  # type: ignore[valid-type]  # the mouth's voices, one list


class RobotCreate(BaseModel):
    """A new robot: a name (unique on the server; a friendly one is picked when omitted), its learner
    (``babbler.learners.names()``) and voice."""

    model_config = ConfigDict(extra="forbid")

    name: str | None = Field(None, min_length=1, max_length=validation.MAX_NAME_CHARS,
                             description="unique on the server (case aside); omitted: a friendly free name")
    learner: str = Field("default", description="registry name of the per-context learner")
    voice: Voice = "child"
    seed: int | None = Field(None, ge=0, le=2**31 - 1, strict=True, description="brain seed (random when omitted)")

    @field_validator("name")
    @classmethod
    def _name(cls, value: str | None) -> str | None:
        if value is None:
            return None
        value = value.strip(" ")  # only spaces: any other blank is refused below, not silently dropped
        if not value:
            raise InvalidInput("the name must be printable text")
        return validation.name_text(value, "the name")

    @field_validator("learner")
    @classmethod
    def _learner(cls, value: str) -> str:
        if not learners.is_known(value):
            raise InvalidInput(f"unknown learner {value!r}; choose one of {', '.join(learners.names())}")
        return robot_learner(value)


class RobotPublic(BaseModel):
    """A robot as the page sees it."""

    id: int
    name: str
    learner: str
    voice: str
    created_at: float = Field(description="unix seconds")
    ticks: int = Field(description="ticks lived, as of its last checkpoint")
    contexts: int = Field(description="contexts known, as of its last checkpoint")
    live: bool = Field(description="whether a page is connected to it now")


class RobotsPublic(BaseModel):
    data: list[RobotPublic]
    count: int


class SessionPublic(BaseModel):
    """One teaching session (a teacher's stretch with the robot); ``ended_at`` None while it runs."""

    id: int
    robot_id: int
    teacher: str
    config: dict[str, Any]
    started_at: float
    ended_at: float | None


class HistoryRow(BaseModel):
    """One logged tick (see :meth:`babbler.store.Store.utterance_history`)."""

    id: int
    session_id: int
    tick: int
    created_at: float
    teacher: str
    target: str | None
    distance: float | None
    context_id: int | None
    is_new_context: bool
    reward: Literal["good", "none", "bad"] | None = Field(description="newest applied reward not undone")
    action: list[float] | None
    hl: dict[str, float] | None


class HistoryPublic(BaseModel):
    data: list[HistoryRow]
    count: int


class GalleryEntry(BaseModel):
    """What one context has learned: its learner's best action, heard and measured."""

    context_id: int
    steps: int = Field(description="rewards rounds the context's learner has had")
    action: list[float] = Field(description="10 unit-box values")
    hl: dict[str, float] = Field(description="the action's HL values (Hz, mm², cm H2O)")
    formants: list[float | None] = Field(description="F1-F3 of its utterance (Hz, LPC)")
    audio_url: str = Field(description="the utterance as a WAV file")


class Gallery(BaseModel):
    robot_id: int
    live: bool
    contexts: list[GalleryEntry]


# ------------------------------------------------------------------ access
class RobotCreated(RobotPublic):
    """A robot just created (or imported), with its secret: shown once, never again.

    The page should keep ``token`` (e.g. in ``localStorage``) and send it with every request
    about this robot (``Authorization: Bearer <token>``, or ``?token=`` on links) and in its
    socket's Hello. ``join_path`` is the link a student opens to come back to this robot
    from any browser: the page reads ``robot`` and ``token`` from its query.
    """

    token: str = Field(description="the robot's access token (43 characters); the server keeps only a hash")
    join_path: str = Field(description='the join link, relative to the server: "/?robot={id}&token={token}"')


class ClassCreate(BaseModel):
    """A class in one step: robots named ``names`` (each unique), then friendly names up to ``count``."""

    model_config = ConfigDict(extra="forbid")

    names: list[str] = Field(default_factory=list, max_length=100)
    count: int = Field(0, ge=0, le=100, strict=True, description="robots in all (at least len(names))")
    learner: str = Field("default", description="registry name of the per-context learner")
    voice: Voice = "child"

    @field_validator("names")
    @classmethod
    def _names(cls, value: list[str]) -> list[str]:
        return [RobotCreate._name(name) for name in value if name.strip()]

    @field_validator("learner")
    @classmethod
    def _learner(cls, value: str) -> str:
        return RobotCreate._learner(value)

    @model_validator(mode="after")
    def _some(self) -> "ClassCreate":
        if not self.names and self.count == 0:
            raise InvalidInput("a class needs names or a count of robots")
        return self


class ClassCreated(BaseModel):
    """The robots made, each with its token and join link (shown once: print them now)."""

    robots: list[RobotCreated]


class TokenIssued(BaseModel):
    """A new token for a robot (the old one no longer works)."""

    robot_id: int
    token: str
    join_path: str


class ClassLink(BaseModel):
    """The class join link: whoever opens it may create a robot (and nothing else)."""

    token: str = Field(description="the class token (derived from the host token; changes with it)")
    join_path: str = Field(description='the link, relative to the server: "/#token={token}"')


class LimitsPublic(BaseModel):
    """The server's limits (each a setting and a ``BABBLER_*`` variable)."""

    max_robots: int = Field(description="robots the server holds; creating more is refused with 409")
    max_connections: int = Field(description="WebSocket connections at once; more are closed with code 1013")
    max_connections_per_robot: int = Field(description="pages on one robot at once; more are closed with 1013")
    max_message_bytes: int = Field(description="largest WebSocket message; bigger ones get error too_large")
    max_messages_per_second: int = Field(description="per connection; the excess gets error rate_limited")
    max_brain_file_bytes: int = Field(description="largest brain file to import; bigger ones are refused with 413")
    reconnect_grace: float = Field(description="seconds a dropped robot waits, paused, for its page to reconnect")


class AccessInfo(BaseModel):
    """What this server asks of its clients (public: the page reads it before anything else)."""

    tokens_required: bool = Field(description="whether every robot route and socket needs a token "
                                  "(false only on a server bound to a loopback address)")
    open_creation: bool = Field(description="whether a robot can be created without the host token or the class "
                                            "join link's token")
    robots: int = Field(description="robots on the server now")
    limits: LimitsPublic


# ------------------------------------------------------------------ host view
class CurvePoint(BaseModel):
    """One tick of a robot's learning curve."""

    tick: int
    balance: int = Field(description="the robot's reward balance (good minus bad, all sessions) after this tick")
    distance: float | None = Field(description="distance to the synthetic teacher's target (unit HL box); "
                                   "None under the human teacher")


class HostRobot(BaseModel):
    """One robot as the teacher's projector shows it."""

    id: int
    name: str
    learner: str
    voice: str
    live: bool = Field(description="whether a page is connected to it now")
    pages: int = Field(description="pages connected to it now")
    paused: bool | None = Field(description="whether its live session is paused (None when not live)")
    teacher: TeacherMode | None = Field(
        description="who teaches its live session (None when not live)")
    ticks: int = Field(description="ticks lived (live: now; else as of its last checkpoint)")
    contexts: int = Field(description="contexts learned (live: now; else as of its last checkpoint)")
    reward_balance: int = Field(description="good minus bad over all its applied rewards not undone")
    rewards: dict[Literal["good", "none", "bad"], int] = Field(description="applied rewards not undone, by label")
    last_distance: float | None = Field(description="the newest known distance to a target, if any")
    curve: list[CurvePoint] = Field(description="its newest ticks, oldest first (for a sparkline); at most "
                                    "Settings.host_curve_points (BABBLER_HOST_CURVE_POINTS, 60 by default)")


class HostSnapshot(BaseModel):
    """Every robot of the server, at ``time`` (also each message of the host socket ``/ws/host``)."""

    type: Literal["host"] = "host"
    time: float = Field(description="unix seconds")
    count: int
    live: int = Field(description="robots with a page connected")
    connections: int = Field(description="WebSocket connections open (robot pages and host pages)")
    data: list[HostRobot]


class TimingSummary(BaseModel):
    count: int
    p50_ms: float | None
    p99_ms: float | None
    max_ms: float | None


class ServerMetrics(BaseModel):
    """The server's own measurements (see :mod:`babbler.server.metrics` for the definitions)."""

    uptime_s: float
    window_s: float | None = Field(description="timings are over this many newest seconds (None: all kept)")
    tick: TimingSummary = Field(description="tick due -> its utterance frame queued to the pages")
    state: TimingSummary = Field(description="tick due -> its TickState queued to the pages")
    reward: TimingSummary = Field(description="reward received -> its ack queued (commit included)")
    limits: dict[str, int] = Field(description="limits hit since start, by name")
    refusals: dict[str, int] = Field(description="access checks refused since start, by kind")
    rss_mb: float | None = Field(description="resident memory of the server process (MiB)")
    robots_live: int
    connections: int


class VowelPublic(BaseModel):
    """One vowel a teacher can ask for (``shared/vowels.json``)."""

    key: str = Field(description="its key in messages and targets, e.g. \"ae\"")
    ipa: str = Field(description="its IPA symbol")
    keyword: str = Field(description="the English word Joshi (2003) uses for it")
    core: bool = Field(description="one of the thesis' five vowels")


class Catalog(BaseModel):
    """Every name a page offers, from the registry that owns it (``GET /api/catalog``)."""

    learners: list[str] = Field(description="learners a robot can be created with (babbler.learners), default first")
    teachers: list[TeacherMode] = Field(description="who can teach a live robot (the protocol's teacher modes)")
    voices: list[Voice] = Field(description="the robot's voices (babbler.mouth.voices)")
    vowels: list[VowelPublic] = Field(description="the vowels, in the shared order")
    limits: LimitsPublic
