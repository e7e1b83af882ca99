"""The teacher family: percept x labelling rule x channel, and the registry of named teachers.

A :class:`Teacher` is a :class:`~babbler.teachers.port.Judge`: its percept turns an
utterance into a distance, its rule (:mod:`babbler.teachers.rules`) turns distances into
true labels, and a :class:`~babbler.teachers.channel.NoisyChannel` adds label errors and
silence (ST-1's three uniforms per utterance, so every teacher pairs with every other).

Registered teachers (:func:`names`; built on a box target by :func:`make_teacher`):

============  ==========================================  ==========  =============================================
name          perceives                                   rule        models
============  ==========================================  ==========  =============================================
st1           Euclidean distance in the box               st1         ST-1 (Joshi 2003 §6.1, st1.md)
comparative   Euclidean distance                          comparative COACH: relative feedback (MacGlashan 2017)
rotated       ``sqrt(dx^T M dx)``, random rotation, cond 3 st1         a listener's rotated metric (teachers.md)
anisotropic   diagonal ``M``, condition 10, shuffled       st1         parameters that barely matter (teachers.md)
listener      Bark F1-F3 of the rendered audio only        st1         Traunmüller 1990; Kewley-Port & Watson 1994
best_so_far   Euclidean distance                          best_so_far fewer rewards as it improves (Thomaz 2008)
drifting      Euclidean, target on a random walk          st1         a wandering standard over a session
silent        Euclidean distance, abstains on 30 %        st1         silence / a tired teacher (Thomaz 2008)
============  ==========================================  ==========  =============================================

Every teacher takes ``error`` (label errors, ST-1 semantics), and the options ``abstain``
(probability of silence; default 0, 0.3 for ``silent``), ``rule`` (another rule's name) and
that rule's options (``jnd``, ``absolute``), plus its percept's own options (``condition``,
``weights`` for the metrics, or any symmetric positive-definite ``matrix`` (d, d) for
``rotated``; ``rate`` for ``drifting``; ``weights``, ``voice`` for the
listener). Reward delay is a matter of scheduling (:class:`~babbler.teachers.port.RobotTeacher`),
not of judging.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from babbler.body import SAMPLE_RATE
from babbler.learners._rng import load_rng_state, rng_state
from babbler.mouth import hl_space, hl_to_kl
from babbler.teachers.box_voice import BoxVoice
from babbler.teachers.channel import NoisyChannel
from babbler.teachers.listener import ListenerPercept
from babbler.teachers.metrics import QuadraticMetric, anisotropic_metric, check_metric_matrix, rotated_metric
from babbler.teachers.percepts import DEFAULT_DRIFT_RATE, BoxPercept, DriftingBoxPercept
from babbler.teachers.port import Utterance, Verdict
from babbler.teachers.rules import DEFAULT_JND, make_rule
from babbler.teachers.st1 import euclidean


class Teacher:
    """A judge composed of a percept, a labelling rule and a channel.

    Parameters
    ----------
    name : str
        Registry name (or any label for a custom composition).
    percept : object with ``distance(utterance) -> float`` (may advance its own state, e.g. a drift),
        ``start_distance(utterance) -> float`` (does not) and ``state_dict``/``load_state_dict``
    rule : object with ``judge(distance) -> label`` and ``state_dict``/``load_state_dict``
        Already started at the start point's distance ``D0``.
    channel : NoisyChannel
    initial_distance : float >= 0
        ``D0``, the start point's distance in the percept's metric (the rule was started there).
    voice : BoxVoice or None
        For a listener on a box benchmark: how box points sound (the harness renders with it).
    """

    def __init__(self, name: str, percept: Any, rule: Any, channel: NoisyChannel, initial_distance: float,
                 voice: BoxVoice | None = None) -> None:
        if not isinstance(channel, NoisyChannel):
            raise TypeError(f"channel must be a NoisyChannel, got {type(channel).__name__}")
        self.name = str(name)
        self.percept = percept
        self.rule = rule
        self.channel = channel
        self.initial_distance = float(initial_distance)
        self.voice = voice

    @property
    def listens(self) -> bool:
        """True when the teacher judges the audio (the harness must render utterances)."""
        return self.voice is not None

    def judge(self, utterance: Utterance) -> Verdict:
        """The verdict on ``utterance``; the rule's state follows the true label."""
        distance = self.percept.distance(utterance)
        true_label = self.rule.judge(distance)
        return Verdict(self.channel.speak(true_label), true_label, distance)

    def state_dict(self) -> dict[str, Any]:
        """``{"name", "percept", "rule", "channel"}``, plain values (the channel's RNG state included)."""
        return {"name": self.name, "percept": self.percept.state_dict(), "rule": self.rule.state_dict(),
                "channel": rng_state(self.channel.rng)}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict` on a teacher built with the same arguments."""
        if state.get("name") != self.name:
            raise ValueError(f"state is for teacher {state.get('name')!r}, not {self.name!r}")
        self.percept.load_state_dict(state["percept"])
        self.rule.load_state_dict(state["rule"])
        load_rng_state(self.channel.rng, state["channel"])


# --- percept builders: (target, teacher rng, options) -> (percept, voice); each pops its own options ---

_Built = tuple[Any, BoxVoice | None]


def _euclidean(target: np.ndarray, rng: np.random.Generator, options: dict[str, Any]) -> _Built:
    return BoxPercept(euclidean, target), None


def _rotated(target: np.ndarray, rng: np.random.Generator, options: dict[str, Any]) -> _Built:
    if "matrix" in options:
        if "condition" in options:
            raise ValueError("give the rotated teacher a matrix or a condition number, not both")
        return BoxPercept(QuadraticMetric(check_metric_matrix(options.pop("matrix"), target.size)), target), None
    return BoxPercept(rotated_metric(target.size, rng, condition=options.pop("condition", 3.0)), target), None


def _anisotropic(target: np.ndarray, rng: np.random.Generator, options: dict[str, Any]) -> _Built:
    metric = anisotropic_metric(target.size, rng, condition=options.pop("condition", 10.0),
                                weights=options.pop("weights", None))
    return BoxPercept(metric, target), None


def _drifting(target: np.ndarray, rng: np.random.Generator, options: dict[str, Any]) -> _Built:
    return DriftingBoxPercept(euclidean, target, rng, rate=options.pop("rate", DEFAULT_DRIFT_RATE)), None


def _listener(target: np.ndarray, rng: np.random.Generator, options: dict[str, Any]) -> _Built:
    voice = BoxVoice(target, voice=options.pop("voice", "man"))
    weights = options.pop("weights", (1.0, 1.0, 1.0))
    try:
        percept = ListenerPercept.from_audio(voice.render_target(), voice.body.sample_rate, weights)
    except ValueError:
        # A silent target posture (d = 10 lets ps or the lips close): the listener still knows
        # the vowel it wants, the formants the synthesizer sets for that posture.
        formants = hl_to_kl(hl_space.from_unit(voice.posture(target)), voice.body.voice).formants[:3]
        percept = ListenerPercept(np.asarray(formants), weights)
    return percept, voice


@dataclass(frozen=True)
class _Entry:
    percept: Callable[[np.ndarray, np.random.Generator, dict[str, Any]], _Built]
    percept_options: tuple[str, ...] = ()
    rule: str = "st1"
    defaults: dict[str, Any] = field(default_factory=dict)


_REGISTRY: dict[str, _Entry] = {
    "st1": _Entry(_euclidean),
    "comparative": _Entry(_euclidean, rule="comparative", defaults={"jnd": DEFAULT_JND}),
    "rotated": _Entry(_rotated, ("condition", "matrix")),
    "anisotropic": _Entry(_anisotropic, ("condition", "weights")),
    "listener": _Entry(_listener, ("voice", "weights")),
    "best_so_far": _Entry(_euclidean, rule="best_so_far", defaults={"jnd": DEFAULT_JND}),
    "drifting": _Entry(_drifting, ("rate",)),
    "silent": _Entry(_euclidean, defaults={"abstain": 0.3}),
}
_RULE_OPTIONS = ("jnd", "absolute")
_COMMON_OPTIONS = ("abstain", "rule")


def names() -> tuple[str, ...]:
    """Registry names of every teacher, ``"st1"`` first."""
    return tuple(_REGISTRY)


def _entry(name: str) -> _Entry:
    if name not in _REGISTRY:
        raise ValueError(f"unknown teacher {name!r}; choose one of {', '.join(_REGISTRY)}")
    return _REGISTRY[name]


def options_of(name: str) -> dict[str, tuple[str, ...]]:
    """The options teacher ``name`` takes: ``{"common": ..., "rule": ..., "percept": ...}`` (rule options
    apply to the JND rules only)."""
    return {"common": _COMMON_OPTIONS, "rule": _RULE_OPTIONS, "percept": _entry(name).percept_options}


def default_rule(name: str) -> str:
    """The labelling rule teacher ``name`` uses unless told otherwise (a name of ``rules.RULES``)."""
    return _entry(name).rule


def make_teacher(name: str, target: np.ndarray, start: np.ndarray, error: float, noise: np.random.Generator,
                 rng: np.random.Generator, **options: Any) -> Teacher:
    """The registered teacher ``name`` for a box target.

    Parameters
    ----------
    name : str, one of :func:`names`
    target : array (d,) in [0, 1]
    start : array (d,) in [0, 1], utterance 0 (sets ``D0``; a listener hears it rendered, seed 0)
    error : float in [0, 1], label error rate of the channel
    noise : numpy.random.Generator, the channel's stream (three uniforms per utterance)
    rng : numpy.random.Generator, the teacher's own stream (rotation, drift)
    options : see the module docstring; an unknown option raises ValueError
    """
    entry = _entry(name)
    rule_name = options.pop("rule", entry.rule)
    defaults = entry.defaults if rule_name == entry.rule else \
        {key: value for key, value in entry.defaults.items() if key not in _RULE_OPTIONS}
    options = {**defaults, **options}
    target = np.asarray(target, dtype=np.float64)
    start = np.asarray(start, dtype=np.float64)
    if target.ndim != 1 or start.shape != target.shape:
        raise ValueError(f"target and start must be 1-d of one shape, got {target.shape} and {start.shape}")
    if not (np.all(np.isfinite(target)) and np.all(np.isfinite(start))) or np.any((target < 0) | (target > 1)) \
            or np.any((start < 0) | (start > 1)):
        raise ValueError("target and start must be finite points of the box [0, 1]^d")
    rule_options = {key: options.pop(key) for key in _RULE_OPTIONS if key in options}
    abstain = options.pop("abstain", 0.0)
    channel = NoisyChannel(error, noise, abstain)
    percept, voice = entry.percept(target, rng, options)
    if options:
        raise ValueError(f"teacher {name!r} does not take the option(s) {', '.join(sorted(options))}")
    audio = None if voice is None else voice.render(start, seed=0)
    d0 = percept.start_distance(Utterance(0, start, audio, SAMPLE_RATE))
    return Teacher(name, percept, make_rule(rule_name, d0, **rule_options), channel, d0, voice)
