"""What goes into the store and what comes out: plain dataclasses, validated at the edge.

Arrays are stored as little-endian bytes: a context is 725 ``float32`` (2900 bytes), an
action 10 ``float32`` (40 bytes; schema version 3, before it 10 ``float64``). A context comes back
bit for bit; an action comes back as the float32 it was rounded to (a relative error below 6e-8,
far under what the mouth or the report can tell apart), and its HL values are computed from it
(:func:`hl_of`), not stored.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from babbler import validation
from babbler.brain.context import CONTEXT_DIM, MOUTH_DIM
from babbler.errors import InvalidInput, WrongType
from babbler.learners.base import LABELS  # the one list of reward labels
from babbler.mouth.hl_space import CONTROLS
from babbler.validation import finite as check_finite
from babbler.validation import shown_text as check_shown_text
from babbler.validation import text as check_text

ACTION_DIM = MOUTH_DIM  # an action is the mouth's part of a context
HL_DIM = 10
REWARD_VALUE: dict[str, int] = {"good": 1, "none": 0, "bad": -1}
"""A label's share of a robot's reward balance (good minus bad): the one map, for the store, the loop and reports."""
SQLITE_MAX_INT = 2**63 - 1

_CONTEXT_DTYPE = np.dtype("<f4")
_ACTION_DTYPE = np.dtype("<f4")
_HL_LOW = np.array([control.low for control in CONTROLS])
_HL_SPAN = np.array([control.span for control in CONTROLS])


@dataclass(frozen=True)
class Robot:
    """A robot as stored.

    Attributes:
        id: database id.
        name: display name.
        learner: registry name of its learner.
        voice: "man", "woman" or "child".
        config: the brain configuration it was created with (JSON object).
        created_at: unix seconds.
        ticks: ticks lived, as last reported with ``update_robot_stats``.
        contexts: contexts known, as last reported with ``update_robot_stats``.
    """

    id: int
    name: str
    learner: str
    voice: str
    config: dict[str, Any]
    created_at: float
    ticks: int
    contexts: int


@dataclass(frozen=True)
class Session:
    """One teaching session of a robot; ``ended_at`` is None while it runs (times in unix seconds)."""

    id: int
    robot_id: int
    teacher: str
    config: dict[str, Any]
    started_at: float
    ended_at: float | None


@dataclass(frozen=True)
class TickRecord:
    """One tick to log (see :meth:`babbler.store.Store.record_tick`).

    Attributes:
        session_id: the running session.
        robot_id: the robot (must own the session).
        tick: the robot's tick index, >= 0, unique per robot.
        context_id: IHDR prototype id of the tick's context, or None (listening tick).
        is_new_context: whether the context was stored as new this tick.
        context: (725,) float32, finite: the raw context (ear 715, mouth 10).
        action: (10,) float in [0, 1], finite: the action uttered, or None for silence.
        hl: the 10 HL values of the action in physical units (name -> value), or None; checked but
            not stored: a row read back has :func:`hl_of` its stored action.
        teacher: name of the teacher in charge.
        target: the vowel the teacher wanted, when known.
        distance: >= 0, distance of the utterance to the target, when known.
        created_at: seconds (unix time, or the session's virtual clock).
    """

    session_id: int
    robot_id: int
    tick: int
    context_id: int | None
    is_new_context: bool
    context: np.ndarray
    action: np.ndarray | None
    hl: dict[str, float] | None
    teacher: str
    target: str | None
    distance: float | None
    created_at: float


@dataclass(frozen=True)
class RewardRow:
    """One reward event as stored (times in seconds).

    Attributes:
        id: database id; ids grow in arrival order.
        robot_id: the robot it was addressed to.
        utterance_id: the utterance it judges, or None when the id it named is unknown.
        raw_utterance_id: the utterance id the reward named, as received.
        seq: the robot's event sequence number (its place among ticks and rewards).
        label: "good", "none" or "bad".
        source: who gave it (teacher name, "web", …).
        received_at: when it arrived.
        applied: whether the learner used it.
        note: why it was not applied ("duplicate", "late", "unknown utterance", …), or None.
        undone_at: when it was undone, or None.
    """

    id: int
    robot_id: int
    utterance_id: int | None
    raw_utterance_id: int
    seq: int
    label: str
    source: str
    received_at: float
    applied: bool
    note: str | None
    undone_at: float | None


@dataclass(frozen=True)
class RewardTally:
    """A robot's applied rewards that are not undone, by label; ``balance`` is good minus bad."""

    good: int = 0
    none: int = 0
    bad: int = 0

    @property
    def balance(self) -> int:
        return sum(REWARD_VALUE[label] * getattr(self, label) for label in LABELS)


@dataclass(frozen=True)
class RewardUndo:
    """The event of undoing reward ``reward_id`` at ``undone_at`` (seconds); ``seq`` places it."""

    reward_id: int
    robot_id: int
    seq: int
    undone_at: float


@dataclass(frozen=True)
class TickRow(TickRecord):
    """One logged tick read back: a :class:`TickRecord` with its id, ``seq`` and rewards.

    ``context`` is (725,) float32 — (0,) once no kept checkpoint replays the tick — and ``action``
    (10,) float64 (float32 values) or None, decoded from the stored bytes; ``hl`` is :func:`hl_of` it.
    ``rewards`` are the reward events naming this utterance, in arrival order
    (:meth:`~babbler.store.Store.ticks_after`); in the event stream of
    :meth:`~babbler.store.Store.events_after` it is empty, rewards being events of their own.
    """

    id: int
    seq: int
    rewards: tuple[RewardRow, ...] = field(default=())


@dataclass(frozen=True)
class Checkpoint:
    """A saved brain.

    Attributes:
        id: database id.
        robot_id: the robot.
        tick: the tick counter the caller saved it with.
        seq: the robot's event sequence number when saved: the tree includes every event
            with ``seq`` up to this one; replay :meth:`~babbler.store.Store.events_after` it.
        created_at: unix seconds.
        brain_tree: the brain state tree (plain values, see :mod:`babbler.serialization`).
    """

    id: int
    robot_id: int
    tick: int
    seq: int
    created_at: float
    brain_tree: dict[str, Any]


def check_tick_record(record: TickRecord) -> None:
    """Raise ValueError (TypeError for a wrong type) naming the first bad field of ``record``."""
    for name in ("session_id", "robot_id", "tick"):
        check_count(getattr(record, name), name)
    if record.context_id is not None:
        check_count(record.context_id, "context_id")
    if not isinstance(record.is_new_context, (bool, np.bool_)):
        raise WrongType(f"is_new_context must be a bool, got {type(record.is_new_context).__name__}")
    check_context(record.context)
    if record.action is not None:
        check_action(record.action)
    if record.hl is not None:
        check_hl(record.hl)
    check_text(record.teacher, "teacher")
    if record.target is not None:
        check_text(record.target, "target")
    if record.distance is not None:
        check_finite(record.distance, "distance")
        if record.distance < 0:
            raise InvalidInput(f"distance must be >= 0, got {record.distance}")
    check_finite(record.created_at, "created_at")


def check_count(value: Any, name: str) -> None:
    """An integer in [0, 2**63 - 1] (what an SQLite INTEGER holds); bools are refused."""
    validation.integer(value, name, 0, SQLITE_MAX_INT)


def check_int(value: Any, name: str) -> None:
    """Any integer an SQLite INTEGER holds ([-2**63, 2**63 - 1]); bools are refused."""
    validation.integer(value, name, -SQLITE_MAX_INT - 1, SQLITE_MAX_INT)


def check_context(context: Any) -> None:
    """A (725,) float32 array of finite values."""
    if not isinstance(context, np.ndarray):
        raise WrongType(f"context must be a numpy array, got {type(context).__name__}")
    if context.shape != (CONTEXT_DIM,):
        raise InvalidInput(f"context must have shape ({CONTEXT_DIM},), got {context.shape}")
    if context.dtype != np.float32:
        raise InvalidInput(f"context must be float32, got {context.dtype}")
    if not np.all(np.isfinite(context)):
        raise InvalidInput(f"context has {int(np.sum(~np.isfinite(context)))} non-finite values")


def check_action(action: Any) -> None:
    """A (10,) float array with finite values in the unit box [0, 1]."""
    if not isinstance(action, np.ndarray):
        raise WrongType(f"action must be a numpy array or None, got {type(action).__name__}")
    if action.shape != (ACTION_DIM,):
        raise InvalidInput(f"action must have shape ({ACTION_DIM},), got {action.shape}")
    if action.dtype.kind != "f":
        raise InvalidInput(f"action must be a float array, got {action.dtype}")
    if not np.all(np.isfinite(action)):
        raise InvalidInput("action has non-finite values")
    if np.any(action < 0.0) or np.any(action > 1.0):
        raise InvalidInput(f"action must lie in the unit box [0, 1], got min {action.min()} max {action.max()}")


def check_hl(hl: Any) -> None:
    """A dict of the 10 HL parameter names to finite numbers."""
    if not isinstance(hl, dict):
        raise WrongType(f"hl must be a dict or None, got {type(hl).__name__}")
    if len(hl) != HL_DIM:
        raise InvalidInput(f"hl must hold the {HL_DIM} HL values, got {len(hl)}")
    for key, value in hl.items():
        if not isinstance(key, str):
            raise WrongType(f"hl keys must be str, got {type(key).__name__}")
        check_finite(value, f"hl[{key!r}]")


def check_label(label: Any) -> None:
    """One of "good", "none", "bad"."""
    if label not in LABELS:
        raise InvalidInput(f"label must be one of {LABELS}, got {label!r}")


def encode_context(context: np.ndarray) -> bytes:
    return context.astype(_CONTEXT_DTYPE, copy=False).tobytes()


def decode_context(blob: bytes | None) -> np.ndarray:
    """(725,) float32 from the stored bytes (a fresh, writable array); (0,) for a tick whose context was
    dropped (None: behind every kept checkpoint, see :mod:`babbler.store.schema`)."""
    return np.zeros(0, np.float32) if blob is None else np.frombuffer(blob, dtype=_CONTEXT_DTYPE).astype(np.float32)


def encode_action(action: np.ndarray | None) -> bytes | None:
    """10 little-endian float32 (40 bytes), or None for silence."""
    return None if action is None else action.astype(_ACTION_DTYPE).tobytes()


def decode_action(blob: bytes | None) -> np.ndarray | None:
    """(10,) float64 from the stored bytes, or None for silence."""
    return None if blob is None else np.frombuffer(blob, dtype=_ACTION_DTYPE).astype(np.float64)


def as_logged(action: np.ndarray | None) -> np.ndarray | None:
    """``action`` (10,) as a row read back holds it: rounded to float32, as float64; None for silence."""
    return decode_action(encode_action(action))


def hl_of(action: np.ndarray | None) -> dict[str, float] | None:
    """The HL values (name -> physical units) of a stored action, or None for silence.

    The same linear map as :func:`babbler.mouth.hl_space.from_unit`, without its feasibility
    check: a logged action is shown as it was, feasible or not.
    """
    if action is None:
        return None
    values = _HL_LOW + np.asarray(action, dtype=np.float64) * _HL_SPAN
    return {control.name: float(value) for control, value in zip(CONTROLS, values, strict=True)}


def encode_json(value: Any, name: str) -> str:
    """``value`` as compact JSON; ValueError if it is not plain JSON (arrays, NaN, objects)."""
    try:
        return json.dumps(value, separators=(",", ":"), allow_nan=False, default=_numpy_scalar)
    except (TypeError, ValueError) as error:
        raise InvalidInput(f"{name} must be plain JSON: {error}") from None


def _numpy_scalar(value: Any) -> Any:
    # HL values and configs often arrive as numpy scalars; JSON takes them as Python numbers.
    if isinstance(value, (np.integer, np.floating, np.bool_)):
        return value.item()
    raise WrongType(f"{type(value).__name__} is not JSON-serializable")
