"""The person at the page, as a robot teacher: microphone context in, page rewards in.

:class:`HumanTeacher` is a :class:`~babbler.teachers.port.RobotTeacher` like the synthetic
teachers, so the robot's one tick loop (:mod:`babbler.brain.session`) drives it the same
way. The server only hands it what the page sent:

- :meth:`HumanTeacher.listen` — a microphone chunk; the teacher's prompt, every tick, is
  what the robot last heard the person say (:class:`~babbler.teachers.microphone.MicrophoneContext`),
  read when the robot hears it, at the end of the second it fills;
- :meth:`HumanTeacher.give` — a reward button, queued with the utterance id it names and its
  arrival time until the loop takes it (:meth:`HumanTeacher.rewards`).

The page keeps the robot's own voice out of the microphone (it sends nothing, or flagged
frames, while the robot speaks), so the robot never hears itself under this teacher
(``ear_on`` False). A person's rewards cannot be recomputed: they live in the store's log,
and a resumed robot replays them from there, so the teacher's own state is empty.
"""

from __future__ import annotations

import threading
from collections import deque
from typing import Any

import numpy as np

from babbler.learners.base import LABELS
from babbler.teachers.microphone import MicrophoneContext
from babbler.teachers.port import Reward, Utterance

__all__ = ["PAGE_SOURCE", "HumanTeacher", "MicrophonePrompt"]

PAGE_SOURCE = "web"  # the store's ``source`` of a reward the page sent


class MicrophonePrompt:
    """The person's side of one second: the microphone's context, read when it is heard.

    ``cue`` is the (715,) ear vector the robot hears (the newest second that held the
    person's voice, or silence); ``audio`` is None (the page plays nothing back).
    """

    audio = None
    vowel = None

    def __init__(self, teacher: "HumanTeacher") -> None:
        self._teacher = teacher

    @property
    def cue(self) -> np.ndarray:
        """(715,) float64: what the teacher's microphone holds now."""
        return self._teacher.microphone.ear()


class HumanTeacher:
    """The person at the page (see the module docstring).

    Parameters
    ----------
    silence : ndarray, shape (715,)
        The ear vector of silence (the body's ``silence_features``).
    voice_rms : float
        RMS (full scale 1.0) from which a microphone chunk counts as voice.

    Thread safety: :meth:`listen` and :meth:`give` (the server's event loop) may run while
    the loop ticks in a worker thread.
    """

    name = "human"
    ear_on = False
    live_prompt = True

    def __init__(self, silence: np.ndarray, voice_rms: float) -> None:
        self.microphone = MicrophoneContext(silence, voice_rms)
        self._queue: deque[Reward] = deque()
        self._lock = threading.Lock()
        self.last_heard: int | None = None

    # ------------------------------------------------------------ page input
    def listen(self, samples: np.ndarray, sample_rate: int, echo: bool = False) -> bool:
        """A microphone chunk (n,) at ``sample_rate`` Hz; returns whether it counted as voice.

        Raises ValueError for a rate the ear refuses or samples that are not finite.
        """
        return self.microphone.push(samples, sample_rate, echo=echo)

    def give(self, utterance_id: int, label: str, arrival: float) -> Reward:
        """Queue the page's ``label`` for ``utterance_id``, arrived at ``arrival`` (s); returns it.

        Raises ValueError for a label other than "good", "none", "bad".
        """
        if label not in LABELS:
            raise ValueError(f"a reward's label must be one of {LABELS}, got {label!r}")
        if isinstance(utterance_id, bool) or not isinstance(utterance_id, (int, np.integer)):
            raise TypeError(f"utterance_id must be an int, got {type(utterance_id).__name__}")
        reward = Reward(int(utterance_id), label, float(arrival), PAGE_SOURCE)
        with self._lock:
            self._queue.append(reward)
        return reward

    @property
    def waiting(self) -> int:
        """Rewards queued and not yet taken by the loop."""
        return len(self._queue)

    # ------------------------------------------------------------- the port
    def prompt(self, now: float) -> MicrophonePrompt:
        """The microphone's context for the second starting at ``now`` (read when heard)."""
        return MicrophonePrompt(self)

    def hear(self, utterance: Utterance) -> None:
        """The robot said ``utterance`` (the person hears it on the page and judges it there)."""
        self.last_heard = utterance.id

    def rewards(self, now: float) -> list[Reward]:
        """The page's rewards that arrived by ``now`` (s), oldest first; each is returned once."""
        with self._lock:
            due = sorted((r for r in self._queue if r.arrival <= now), key=lambda r: r.arrival)
            if due:
                self._queue = deque(r for r in self._queue if r.arrival > now)
        return due

    def state_dict(self) -> dict[str, Any]:
        """Nothing to save: the person's rewards are in the store's log, the microphone is live."""
        return {}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict` (accepts only the empty state)."""
        if state:
            raise ValueError(f"the human teacher keeps no state, got keys {sorted(state)}")
