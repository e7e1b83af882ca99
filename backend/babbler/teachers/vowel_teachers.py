"""Teachers of the whole robot: what they say each second and how they judge its answers.

All are in-process and deterministic for a seed (thesis §6.1.1):

- :class:`Stage1Teacher` — ear off, one fixed context per vowel (a constant cue, as if the
  teacher held up a card); rewards by the ST-1 rules on the distance in the unit HL box
  to the vowel's target. The robot answers every tick ("no delay due to utterance").
- :class:`Stage2Teacher` — ear on; whenever the robot is silent, the teacher plays its
  prompt for the vowel it wants (a rendering in the teacher's own voice, with small
  variations each time, like a new recording); it rewards the robot's answer by HL
  distance to that vowel's target. It keeps prompting one vowel until the robot has
  answered it, then moves to the next one (round robin).
- :class:`ListeningTeacher` — prompts like stage 2 but judges only by ear: the distance
  between the ear features of the robot's utterance and those of the teacher's reference
  for the vowel (see :func:`listening_distance`); no access to HL parameters.

Each is a :class:`~babbler.teachers.port.RobotTeacher` for the robot's tick loop:
:meth:`Teacher.prompt`, :meth:`Teacher.hear` (judges, and schedules the spoken label to
arrive ``delay`` seconds after the end of the utterance), :meth:`Teacher.rewards` and
:meth:`Teacher.reward_due`; benchmarks may call :meth:`Teacher.judge` directly.

Every teacher takes an ``error`` rate (wrong labels), an ``abstain`` rate (no reward) and a
``delay`` (seconds after the end of the utterance at which the reward arrives). Each vowel
— and, when the caller says which context answered, each (vowel, context) pair — has its
own :class:`~babbler.teachers.judge.TriStateJudge` (bar and previous distance), so a
context's learner is judged only against its own earlier attempts. That matters when one
vowel's prompts fall into two contexts (a microphone vowel heard earlier, a prompt on the
novelty threshold): with one judge per vowel, each learner's Bad / None would compare it
with the *other* learner's last answer, which is noise to both.
"""

from __future__ import annotations

import heapq
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np

from babbler import validation
from babbler.body import Body
from babbler.teachers.channel import NoisyChannel
from babbler.teachers.judge import TriStateJudge
from babbler.teachers.listener import ListenerPercept
from babbler.teachers.port import Reward, Utterance

CONVERGENCE_FACTOR = 20.0


@dataclass(frozen=True)
class Prompt:
    """What the teacher says in one second: ``audio`` (float32 at ``sample_rate``) for ``vowel``.

    ``cue`` replaces the ear vector (715,) when the ear is off (stage 1).
    """

    vowel: str
    audio: np.ndarray | None
    sample_rate: int
    cue: np.ndarray | None = None


@dataclass(frozen=True)
class Judgement:
    """A teacher's reaction to one utterance.

    Attributes
    ----------
    vowel
        the vowel the teacher wanted.
    label
        the spoken label ("good"/"none"/"bad") or None (abstained).
    true_label
        what an exact judge would say.
    delay
        seconds after the end of the utterance at which the label arrives.
    hl_distance
        distance in the unit HL box to the vowel's target (the harness's
        convergence measure; the listening teacher does not use it).
    judged_distance
        the distance the teacher judged by (its own metric).
    converged
        the ST-1 criterion on the teacher's own distance, ``judged_distance <= D0 / 20``
        with ``D0`` the rest posture's distance in that metric. For stage 1 and 2 that is the
        unit-HL distance; for the listening teacher the cepstral one, since an ear cannot
        tell HL settings that sound alike (at the target a 0.05 change of ps or al moves
        the cepstral distance by less than the renderings' own noise, 0.2-0.3).
    """

    vowel: str
    label: str | None
    true_label: str
    delay: float
    hl_distance: float
    judged_distance: float
    converged: bool


class Teacher(ABC):
    """Shared machinery: vowel rotation, per-vowel judges, the noisy channel, HL distances.

    Parameters
    ----------
    body
        the robot's body (its voice defines the targets in the unit HL box).
    vowels
        the vowels to teach, e.g. ``("a", "e")``.
    seed
        seeds the prompts' variations and the channel.
    error
        probability of a wrong label.
    abstain
        probability of no label.
    delay
        seconds between the end of an utterance and its reward (>= 0).
    """

    name = ""
    ear_on = True

    def __init__(self, body: Body, vowels: tuple[str, ...], seed: int = 0, error: float = 0.0,
                 abstain: float = 0.0, delay: float = 0.0) -> None:
        if not vowels:
            raise ValueError("a teacher needs at least one vowel")
        for vowel in vowels:
            body.target_action(vowel)  # raises on an unknown vowel
        self.body = body
        self.vowels = tuple(vowels)
        self.error = validation.rate(error, "error")
        self.abstain = validation.rate(abstain, "abstain")
        self.delay = validation.finite(delay, "delay (seconds)", 0.0)
        streams = np.random.SeedSequence([seed, 0xB4B]).spawn(2)
        self.prompt_rng = np.random.default_rng(streams[0])
        self.channel = NoisyChannel(self.error, np.random.default_rng(streams[1]), self.abstain)
        self.targets = {vowel: body.target_action(vowel) for vowel in self.vowels}
        self.start_hl_distance = {v: self._hl_distance(body.rest_action, v) for v in self.vowels}
        self.judges: dict[str, TriStateJudge] = {}
        self.current = 0
        self.awaiting: str | None = None
        self._scheduled: list[tuple[float, int, int, str]] = []  # heap: (arrival, seq, utterance id, label)
        self._reward_seq = 0

    def _hl_distance(self, action: np.ndarray, vowel: str) -> float:
        return float(np.linalg.norm(np.asarray(action, dtype=np.float64) - self.targets[vowel]))

    @property
    def wanted(self) -> str:
        """The vowel the teacher is asking for now."""
        return self.vowels[self.current]

    def prompt(self, now: float | None = None) -> Prompt:
        """What the teacher says in the second starting at ``now`` (s), when the robot is silent.

        The prompt depends only on the teacher's state (``now`` is the port's signature).
        """
        self.awaiting = self.wanted
        return self._prompt(self.wanted)

    def hear(self, utterance: Utterance) -> Judgement:
        """Judge ``utterance`` (:meth:`judge`) and schedule its label, if any, as a reward.

        The reward arrives ``delay`` seconds after the end of the utterance (which lasts
        ``body.utterance_seconds`` from ``utterance.time``).
        """
        if utterance.audio is None:
            raise ValueError("a vowel teacher hears the rendered utterance: its audio is missing")
        judgement = self.judge(utterance.action, utterance.audio, context=utterance.context_id)
        if judgement.label is not None:
            arrival = utterance.time + self.body.utterance_seconds + judgement.delay
            heapq.heappush(self._scheduled, (arrival, self._reward_seq, int(utterance.id), judgement.label))
            self._reward_seq += 1
        return judgement

    def rewards(self, now: float) -> list[Reward]:
        """The scheduled rewards arrived by ``now`` (s), in arrival order; each is returned once."""
        due = []
        while self._scheduled and self._scheduled[0][0] <= now:
            arrival, _, utterance_id, label = heapq.heappop(self._scheduled)
            due.append(Reward(utterance_id, label, arrival, self.name))
        return due

    def reward_due(self, utterance_id: int) -> float | None:
        """Arrival time (s) of the reward scheduled for ``utterance_id``, or None."""
        return next((t for t, _, uid, _ in self._scheduled if uid == utterance_id), None)

    def judge(self, action: np.ndarray, audio: np.ndarray, context: int | None = None) -> Judgement:
        """Judge the robot's utterance ``action`` (10,) / ``audio`` as an answer to the last prompt.

        ``context``: the id of the robot's context that answered, if known; its answers are then
        compared with that context's earlier answers only.
        """
        vowel = self.awaiting or self.wanted
        judged = self._judged_distance(action, audio, vowel)
        key = vowel if context is None else f"{vowel}@{int(context)}"
        judge = self.judges.get(key)
        if judge is None:
            judge = self.judges[key] = TriStateJudge(self._judged_start(vowel))
        true_label = judge.judge(judged)
        spoken = self.channel.speak(true_label)
        hl = self._hl_distance(action, vowel)
        converged = judged <= self._judged_start(vowel) / CONVERGENCE_FACTOR
        self.awaiting = None
        self.current = (self.current + 1) % len(self.vowels)
        return Judgement(vowel, spoken, true_label, self.delay, hl, judged, converged)

    def state_dict(self) -> dict[str, Any]:
        """Plain-value state (RNGs, judges, rotation), so a resumed run continues identically."""
        return {
            "prompt_rng": self.prompt_rng.bit_generator.state,
            "channel_rng": self.channel.rng.bit_generator.state,
            "judges": {v: j.state_dict() for v, j in self.judges.items()},
            "current": self.current,
            "awaiting": self.awaiting,
            "scheduled": [list(entry) for entry in self._scheduled],
            "reward_seq": self._reward_seq,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.prompt_rng.bit_generator.state = state["prompt_rng"]
        self.channel.rng.bit_generator.state = state["channel_rng"]
        self.judges = {}
        for key, judge_state in state["judges"].items():
            judge = TriStateJudge(0.0)
            judge.load_state_dict(judge_state)
            self.judges[key] = judge
        self.current = int(state["current"])
        self.awaiting = state["awaiting"]
        # A state saved before the teacher kept its own rewards has none (the loop's migration moves them in).
        self._scheduled = [(float(t), int(s), int(u), str(lbl)) for t, s, u, lbl in state.get("scheduled", [])]
        heapq.heapify(self._scheduled)
        self._reward_seq = int(state.get("reward_seq", len(self._scheduled)))

    def start_distance(self, vowel: str) -> float:
        """``D0`` of ``vowel`` in this teacher's own metric: the rest posture's distance to the target."""
        return self._judged_start(vowel)

    @abstractmethod
    def _prompt(self, vowel: str) -> Prompt: ...

    def _judged_distance(self, action: np.ndarray, audio: np.ndarray, vowel: str) -> float:
        return self._hl_distance(action, vowel)

    def _judged_start(self, vowel: str) -> float:
        return self.start_hl_distance[vowel]


class Stage1Teacher(Teacher):
    """Ear off, one fixed context per vowel, ST-1 rules on the unit-HL distance (thesis §6.1.1, stage 1)."""

    name = "stage1"
    ear_on = False

    def _prompt(self, vowel: str) -> Prompt:
        # The cue is constant per vowel: the rendering of the target in the teacher's voice, seed 0.
        return Prompt(vowel, None, self.body.sample_rate, cue=self.body.cue(vowel))


class Stage2Teacher(Teacher):
    """Ear on: prompts in another voice with small variations; rewards by unit-HL distance (stage 2).

    Parameters
    ----------
    prompt_voice
        the teacher's voice; by default a different voice from the robot's.
    variation
        relative size of the per-prompt variations of f0 and formants (0.02 = ±2 %).
    """

    name = "stage2"

    def __init__(self, body: Body, vowels: tuple[str, ...], seed: int = 0, error: float = 0.0,
                 abstain: float = 0.0, delay: float = 0.0, prompt_voice: str | None = None,
                 variation: float = 0.015) -> None:
        super().__init__(body, vowels, seed, error, abstain, delay)
        # Default: a man's prompts (a child's for a man-voiced robot). Measured in the normalised
        # context units of the raw-frames ear (brains of state version 1, delta 3.5), six prompts
        # per vowel at ±1.5 % variation: the man's prompts spread by at most 1.1-1.6 and the
        # child's by 2.7-3.3, under the novelty threshold (3.5), while different vowels lie 5.4-6.6 apart; the woman's spread by
        # up to 14 (her breathy source and 220 Hz harmonics move the cepstral frames), so
        # each of her prompts would be a new context.
        self.prompt_voice = prompt_voice or ("man" if body.voice != "man" else "child")
        if not (0.0 <= variation <= 0.1):
            raise ValueError(f"variation must be in [0, 0.1], got {variation!r}")
        self.variation = float(variation)

    def _prompt(self, vowel: str) -> Prompt:
        audio = self.body.render_prompt(vowel, self.prompt_voice, self.prompt_rng, self.variation)
        return Prompt(vowel, audio, self.body.sample_rate)


def listening_features(body: Body, audio: np.ndarray) -> np.ndarray:
    """(12,) the time-averaged cepstrum c1..c12 of an utterance: what the listening teacher compares.

    c0 (overall level) is left out so that loudness does not count as vowel quality, and
    the frames are averaged because the vowels are static.
    """
    frames = body.hear(audio, body.sample_rate).reshape(55, 13)
    return frames[:, 1:].mean(axis=0)


def listening_distance(features: np.ndarray, reference: np.ndarray) -> float:
    """Euclidean distance between two :func:`listening_features` vectors (cepstral units)."""
    return float(np.linalg.norm(features - reference))


class ListeningTeacher(Stage2Teacher):
    """Judges by ear only: cepstral distance to its reference of the vowel.

    Calibration, measured on the child voice (cepstral units of :func:`listening_distance`):

    ======================================  ===========
    rest posture → reference (``D0``)       7.4 - 10.4
    silence → reference                     10.7 - 12.8
    same target, other noise seeds          0.19 - 0.32  (the floor: aspiration and jitter)
    convergence bar ``D0 / 20``             0.37 - 0.52
    ±0.05 (unit box) of F2 / F3 / an        1.6 - 2.9
    ±0.05 of f0 / F1 / ag                   0.7 - 1.5
    ±0.05 of ap / ps / al                   0.0 - 0.6
    ======================================  ===========

    So silence is never near a vowel, the bar sits just above the noise floor, and the
    phonation controls are nearly inaudible near the target — which is why this teacher's
    convergence is judged in its own metric (:class:`Judgement`). The metric is not
    separable: breathiness (ap) and pressure (ps) trade off, and large moves fall on flat
    plateaus (silence for ag near 0 or ps below 0.1; nasality for an above 0.2).

    The reference is the vowel's target rendered in the *robot's* voice: the teacher knows
    what a child's /a/ should sound like, and comparing across voices would reward the
    voice, not the vowel. The ST-1 rules run on that distance, starting from the distance
    of the robot's rest posture (its first babble), so the bar is calibrated per vowel.
    """

    name = "listening"

    def __init__(self, body: Body, vowels: tuple[str, ...], seed: int = 0, error: float = 0.0,
                 abstain: float = 0.0, delay: float = 0.0, prompt_voice: str | None = None,
                 variation: float = 0.015) -> None:
        super().__init__(body, vowels, seed, error, abstain, delay, prompt_voice, variation)
        self.references = {v: listening_features(body, body.utter(self.targets[v], seed=0)) for v in self.vowels}
        rest = listening_features(body, body.utter(body.rest_action, seed=0))
        self.start_listening_distance = {v: listening_distance(rest, self.references[v]) for v in self.vowels}

    def _judged_distance(self, action: np.ndarray, audio: np.ndarray, vowel: str) -> float:
        return listening_distance(listening_features(self.body, audio), self.references[vowel])

    def _judged_start(self, vowel: str) -> float:
        return self.start_listening_distance[vowel]


# Formant changes smaller than this (Bark, F1-F3) go unheard in ordinary listening: Kewley-Port &
# Watson (1994, JASA 95) measured about 0.1 Bark (14 Hz for F1, 1.5 % in the F2 region) for trained
# listeners in quiet, and note thresholds several times larger outside the laboratory.
LISTENER_JND = 0.3


class ListenerTeacher(Stage2Teacher):
    """The perceptual listener of the teacher family, teaching the whole robot by ear.

    It prompts like stage 2 and judges an answer by the Bark distance of its tracked F1-F3 to
    those of the vowel's target rendered in the robot's own voice
    (:class:`~babbler.teachers.listener.ListenerPercept`); it never reads HL parameters. Like a
    person it cannot hear differences below ``jnd`` (Bark): it perceives ``max(0, d - jnd)``, so
    every answer within ``jnd`` of the target sounds right to it and is praised (ST-1's bar, which
    halves after each Good, would otherwise shrink below what any ear can tell apart). ``D0`` is
    the rest posture's perceived distance.
    """

    name = "listener"

    def __init__(self, body: Body, vowels: tuple[str, ...], seed: int = 0, error: float = 0.0,
                 abstain: float = 0.0, delay: float = 0.0, prompt_voice: str | None = None,
                 variation: float = 0.015, jnd: float = LISTENER_JND) -> None:
        super().__init__(body, vowels, seed, error, abstain, delay, prompt_voice, variation)
        self.jnd = validation.finite(jnd, "jnd (Bark)", 0.0)
        self.percepts = {v: ListenerPercept.from_audio(body.utter(self.targets[v], seed=0), body.sample_rate)
                         for v in self.vowels}
        rest = body.utter(body.rest_action, seed=0)
        self.start_bark_distance = {v: self._perceived(rest, v) for v in self.vowels}

    def _perceived(self, audio: np.ndarray, vowel: str) -> float:
        return max(0.0, self.percepts[vowel].distance_of(audio, self.body.sample_rate) - self.jnd)

    def _judged_distance(self, action: np.ndarray, audio: np.ndarray, vowel: str) -> float:
        return self._perceived(audio, vowel)

    def _judged_start(self, vowel: str) -> float:
        return self.start_bark_distance[vowel]


TEACHERS: dict[str, type[Teacher]] = {"stage1": Stage1Teacher, "stage2": Stage2Teacher, "listening": ListeningTeacher,
                                      "listener": ListenerTeacher}


def create_teacher(name: str, body: Body, vowels: tuple[str, ...], **options: Any) -> Teacher:
    """A synthetic teacher by name ("stage1", "stage2", "listening")."""
    if name not in TEACHERS:
        raise ValueError(f"unknown teacher {name!r}; choose one of {', '.join(TEACHERS)}")
    return TEACHERS[name](body, vowels, **options)
