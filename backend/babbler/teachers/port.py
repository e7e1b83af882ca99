"""The teacher port: what every teacher exchanges with the robot.

Two levels, one vocabulary:

- a **judge** hears one :class:`Utterance` at a time and returns a :class:`Verdict`
  (``judge(utterance)``). Box teachers (ST-1, comparative, metric, best-so-far, ...) read
  ``utterance.action``; a perceptual listener reads only ``utterance.audio``. Benchmarks
  drive judges directly.
- a **robot teacher** (:class:`RobotTeacher`) is what the robot's one tick loop talks to:
  it says something each second (:meth:`RobotTeacher.prompt`), hears what the robot said
  (:meth:`RobotTeacher.hear`) and hands over the rewards that have arrived by a given time
  (:meth:`RobotTeacher.rewards`). A synthetic teacher schedules its own rewards from its
  judges' verdicts; the person at the page (``teachers/human.py``) queues what the page sent.

Times are seconds on the session's clock. Labels are ``"good"``, ``"none"``, ``"bad"``
(:data:`babbler.learners.base.LABELS`); ``None`` means no reward came.

Two optional parts a robot teacher may add, read by the loop (:mod:`babbler.brain.session`):

- ``ear_on`` (class attribute, True when absent): False means the robot never hears its own
  voice under this teacher, and the teacher's prompt is the whole context, asked for every
  tick (stage 1's cue card; the person's microphone, which the page keeps free of echo);
- ``live_prompt`` (class attribute, False when absent): True when the teacher's prompt is
  read only when it is heard (the microphone): the loop puts it in the air from the start;
- :class:`SchedulesRewards`: a teacher that knows when its reward will arrive says so, so
  that a turn-taking robot on a virtual clock ticks again when it does.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np


@dataclass(frozen=True)
class Utterance:
    """One thing the robot said, as a teacher may perceive it.

    Attributes
    ----------
    id : int
        The robot's utterance id (in a box episode, the step index from 1).
    action : ndarray, shape (d,), float64 in [0, 1]
        The action in the learner's unit box. Only teachers that model inside knowledge
        (ST-1, metric teachers) may read it; a listener must not.
    audio : ndarray, shape (n,), float32, or None
        The rendered sound at ``sample_rate`` Hz (None where nothing was rendered).
    sample_rate : int
        Hz of ``audio``.
    context_id : int or None
        The robot's context that answered, when known.
    time : float
        Session clock at the start of the utterance, seconds.
    """

    id: int
    action: np.ndarray
    audio: np.ndarray | None = None
    sample_rate: int = 11025
    context_id: int | None = None
    time: float = 0.0


@dataclass(frozen=True)
class Verdict:
    """A judge's reaction to one utterance.

    Attributes
    ----------
    label : str or None
        What the learner hears (after label noise and abstention).
    true_label : str
        What the judge's exact rule said.
    distance : float
        The utterance's distance to the target in the judge's own metric (>= 0).
    """

    label: str | None
    true_label: str
    distance: float


@dataclass(frozen=True)
class Reward:
    """A reward on its way to the robot.

    Attributes
    ----------
    utterance_id : int
        The utterance it names.
    label : str
        "good", "none" or "bad".
    arrival : float
        Session clock when it arrives, seconds.
    source : str
        Who gave it (a teacher's registry name, or "page").
    """

    utterance_id: int
    label: str
    arrival: float
    source: str


@runtime_checkable
class Judge(Protocol):
    """A teacher that judges utterances one at a time (see the module docstring)."""

    name: str

    def judge(self, utterance: Utterance) -> Verdict:
        """The verdict on ``utterance``; updates the judge's own state."""
        ...

    def state_dict(self) -> dict[str, Any]:
        """Plain-value state, RNGs included, so a restored judge continues identically."""
        ...

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict`."""
        ...


@runtime_checkable
class RobotTeacher(Protocol):
    """What the robot's one tick loop talks to (synthetic teachers and the person alike)."""

    name: str

    def prompt(self, now: float) -> Any:
        """What the teacher says in the second starting at ``now`` (None: nothing)."""
        ...

    def hear(self, utterance: Utterance) -> Any:
        """The robot said ``utterance``; returns what the teacher made of it for the log, or None.

        A synthetic teacher returns its judgement (the vowel it wanted, the distance); the
        person returns None (their reward comes later, from the page).
        """
        ...

    def rewards(self, now: float) -> list[Reward]:
        """Rewards that have arrived by ``now``, oldest first; each is returned once."""
        ...

    def state_dict(self) -> dict[str, Any]:
        """Plain-value state, so a resumed session continues identically."""
        ...

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict`."""
        ...


@runtime_checkable
class SchedulesRewards(Protocol):
    """A robot teacher that knows, once it has heard an utterance, when its reward arrives."""

    def reward_due(self, utterance_id: int) -> float | None:
        """Arrival time (s) of the reward scheduled for ``utterance_id``, or None if none is."""
        ...
