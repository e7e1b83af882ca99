"""The ask/tell contract every learner in Babbler follows.

A learner searches the unit box ``[0, 1]^dim`` for the point a teacher wants, from
tri-state labels alone. One round is exactly::

    x = learner.propose()      # (dim,) float64 in [0, 1]^dim, already repaired (feasible)
    learner.feedback(label)    # "good", "none", "bad", or None (no reward came)

``propose`` and ``feedback`` strictly alternate: a second ``propose`` before the
``feedback`` of the first, or a ``feedback`` with nothing pending, raises
:class:`ProtocolError`. The contract is deliberately that small (compare Gymnasium's
``reset``/``step``): any outside harness can drive any learner.

- ``label`` semantics (thesis §5, ST-1): ``"good"`` = the utterance was close enough at
  the teacher's current level; ``"bad"`` = worse than the previous utterance; ``"none"`` =
  neither; ``None`` = the teacher gave no reward at all (abstained or too late), which a
  learner must treat as *no information*, not as ``"none"``.
- ``start`` is where the learner "is" before its first utterance (ST-1's x0); the teacher
  judged it implicitly as utterance 0.
- ``repair`` is an optional callable mapping any point of the box to a feasible one
  (the mouth's formant-order constraint). A learner must pass every proposal through it.
- ``state_dict()`` returns plain values only (dict/list/str/int/float/bool/None and numpy
  arrays), storable with :mod:`babbler.serialization`; ``restore`` of that state (with the
  same ``repair``) continues the episode exactly, mid-episode included, RNG state too.
- ``best()`` is the learner's current estimate of the target (what the robot would say
  if asked to say its best version now); it is feasible and inside the box.
"""

from __future__ import annotations

import inspect
from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import Any

import numpy as np

from babbler.errors import Internal

Label = str | None
LABELS: tuple[str, ...] = ("good", "none", "bad")
Repair = Callable[[np.ndarray], np.ndarray]


_BASE_PARAMETERS = ("self", "dim", "start", "seed", "repair")


def constructor_options(cls: type) -> dict[str, inspect.Parameter]:
    """The keyword options of ``cls``'s constructor (every parameter after ``repair``), by name, in order."""
    parameters = inspect.signature(cls.__init__).parameters
    return {name: parameter for name, parameter in parameters.items()
            if name not in _BASE_PARAMETERS and parameter.kind in (parameter.KEYWORD_ONLY,
                                                                   parameter.POSITIONAL_OR_KEYWORD)}


class ProtocolError(Internal, RuntimeError):
    """``propose``/``feedback`` called out of order, or an unknown label."""


def check_label(label: Label) -> Label:
    """Validate a label; returns it unchanged or raises :class:`ProtocolError`."""
    if label is not None and label not in LABELS:
        raise ProtocolError(f"label must be one of {LABELS} or None, got {label!r}")
    return label


def check_flag(name: str, value: Any) -> bool:
    """Validate a true/false option ``name``; returns it as bool or raises ValueError."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be true or false, got {value!r}")
    return bool(value)


def clip_to_box(x: np.ndarray, repair: Repair | None) -> np.ndarray:
    """Clip ``x`` (dim,) to ``[0, 1]^dim`` and apply ``repair`` if given; returns float64 (dim,)."""
    x = np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0)
    if repair is not None:
        x = np.clip(np.asarray(repair(x), dtype=np.float64), 0.0, 1.0)
    return x


class Learner(ABC):
    """Base class: enforces the propose/feedback alternation and validates labels.

    Subclasses implement :meth:`_propose`, :meth:`_feedback`, :meth:`best`,
    :meth:`_state` and :meth:`_load_state`; ``name`` is the registry name.
    """

    name: str = ""

    def __init__(self, dim: int, start: np.ndarray, seed: int, repair: Repair | None = None) -> None:
        if not isinstance(dim, (int, np.integer)) or dim < 1:
            raise ValueError(f"dim must be a positive integer, got {dim!r}")
        start = np.asarray(start, dtype=np.float64)
        if start.shape != (dim,) or not np.all(np.isfinite(start)):
            raise ValueError(f"start must be a finite array of shape ({dim},), got shape {start.shape}")
        self.dim = int(dim)
        self.seed = int(seed)
        self.repair = repair
        self.start = clip_to_box(start, repair)
        self._pending: np.ndarray | None = None
        self.steps = 0

    @property
    def pending(self) -> np.ndarray | None:
        """The proposal awaiting feedback, or None."""
        return None if self._pending is None else self._pending.copy()

    def propose(self) -> np.ndarray:
        """The next utterance, (dim,) float64, inside the box and feasible."""
        if self._pending is not None:
            raise ProtocolError("propose() called twice without feedback()")
        x = clip_to_box(self._propose(), self.repair)
        self._pending = x
        return x.copy()

    def feedback(self, label: Label) -> None:
        """The teacher's label for the pending proposal (None = no reward came)."""
        check_label(label)
        if self._pending is None:
            raise ProtocolError("feedback() called with no pending proposal")
        x, self._pending = self._pending, None
        self.steps += 1
        self._feedback(x, label)

    def state_dict(self) -> dict[str, Any]:
        """Plain-value state (see module docstring)."""
        return {
            "name": self.name,
            "dim": self.dim,
            "seed": self.seed,
            "start": self.start.copy(),
            "steps": self.steps,
            "options": self.options(),
            "pending": None if self._pending is None else self._pending.copy(),
            "learner": self._state(),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore what :meth:`state_dict` returned (raises ValueError on a mismatch)."""
        if state.get("name") != self.name or int(state.get("dim", -1)) != self.dim:
            raise ValueError(f"state is for {state.get('name')!r} dim {state.get('dim')}, not {self.name!r} dim {self.dim}")
        self.seed = int(state["seed"])
        self.start = self._saved_point(state["start"], "start")
        self.steps = int(state["steps"])
        pending = state.get("pending")
        self._pending = None if pending is None else self._saved_point(pending, "pending")
        self._load_state(state["learner"])

    def _saved_point(self, value: Any, name: str) -> np.ndarray:
        """A saved point as a (dim,) float64 array in the box; ValueError if it is not one."""
        point = np.asarray(value, dtype=np.float64)
        if point.shape != (self.dim,) or not np.all(np.isfinite(point)):
            raise ValueError(f"the saved {name} must be {self.dim} finite numbers, got shape {point.shape}")
        return point

    def options(self) -> dict[str, Any]:
        """The constructor keyword options (plain values) needed to rebuild this learner.

        By default each option of the constructor's signature (:func:`constructor_options`) is read
        from the attribute of the same name, tuples as lists; a learner that keeps an option under
        another name or in another form overrides this.
        """
        values = {name: getattr(self, name) for name in constructor_options(type(self))}
        return {name: list(value) if isinstance(value, tuple) else value for name, value in values.items()}

    @abstractmethod
    def _propose(self) -> np.ndarray:
        """The raw next point (it will be clipped and repaired by :meth:`propose`)."""

    @abstractmethod
    def _feedback(self, x: np.ndarray, label: Label) -> None:
        """Learn from ``label`` given for the utterance ``x`` (already clipped and repaired)."""

    @abstractmethod
    def best(self) -> np.ndarray:
        """The current estimate of the target, (dim,) inside the box and feasible."""

    @abstractmethod
    def _state(self) -> dict[str, Any]:
        """Subclass state as plain values (include the RNG state)."""

    @abstractmethod
    def _load_state(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`_state`."""
