"""``check_teacher(name)``: every contract check over one registered teacher.

In the spirit of scikit-learn's ``check_estimator`` and Gymnasium's ``check_env``: a new
teacher registered in :mod:`babbler.teachers.family` is usable by every learner and
benchmark once this passes. The checks, in order:

1. ``verdicts`` — it is a :class:`~babbler.teachers.port.Judge` named ``name``; every
   verdict has a spoken label in ``LABELS`` or None, a true label in ``LABELS``, a finite
   distance >= 0; the true labels are not all alike on a walk towards the target.
2. ``determinism`` — the same streams give the same verdicts.
3. ``noise`` — at a 30 % error rate another noise stream changes the spoken labels, not
   the true labels or the distances (the noise is the channel's alone).
4. ``round_trip`` — ``state_dict`` mid-episode, stored and read back with
   :mod:`babbler.serialization`, loaded into a fresh teacher: it continues identically.
5. ``bad_options`` — an error rate or abstention outside [0, 1], an unknown option, a
   target and start of different shapes or outside the box, and a bad value of each of
   its own options (:func:`~babbler.teachers.family.options_of`) raise ValueError or TypeError.
6. ``perception`` — a listener's verdicts do not change when ``utterance.action`` is NaN
   (it must not read it); a box teacher refuses such an utterance with ValueError.

Any failure raises :class:`TeacherCheckError` naming the check.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from babbler.body import SAMPLE_RATE
from babbler.errors import Internal
from babbler.learners.base import LABELS
from babbler.serialization import dumps, loads
from babbler.teachers import family
from babbler.teachers.episode import draw
from babbler.teachers.port import Judge, Utterance, Verdict

CHECKS = ("verdicts", "determinism", "noise", "round_trip", "bad_options", "perception")
# A value each option must refuse; every option a registered teacher takes needs one here.
_BAD_VALUES: dict[str, Any] = {
    "abstain": 1.5, "rule": "lenient", "jnd": -0.1, "absolute": "yes", "condition": 0.5, "weights": [-1.0, 1.0, 1.0],
    "rate": -0.01, "voice": "robot", "matrix": [[1.0, 2.0], [2.0, 1.0]],
}


class TeacherCheckError(Internal, AssertionError):
    """A registered teacher broke the contract; the message names the check."""


def _walk(dim: int, target: np.ndarray, start: np.ndarray, n: int, seed: int) -> list[np.ndarray]:
    """A noisy walk from ``start`` towards ``target``, with jumps away, so that every label can occur."""
    rng = np.random.default_rng(seed)
    points = []
    for k in range(n):
        progress = min(1.0, (k + 1) / (0.7 * n))
        jitter = rng.normal(0.0, 0.15 if k % 7 == 3 else 0.02, dim)
        points.append(np.clip(start + progress * (target - start) + jitter, 0.0, 1.0))
    return points


class _Harness:
    """Builds the teacher on a fixed draw and feeds it utterances (rendered when it listens)."""

    def __init__(self, name: str, dim: int, seed: int) -> None:
        self.name = name
        self.seed = seed
        self.episode = draw(seed, dim, "random")
        self.points = _walk(dim, self.episode.target, self.episode.start, 60, seed)

    def make(self, error: float = 0.0, noise_offset: int = 0, **options: Any) -> family.Teacher:
        noise = np.random.default_rng([self.seed, noise_offset] if noise_offset else self.episode.noise_seed)
        return family.make_teacher(self.name, self.episode.target, self.episode.start, error, noise,
                                   np.random.default_rng(self.episode.teacher_seed), **options)

    def utterance(self, teacher: family.Teacher, k: int, action: np.ndarray | None = None) -> Utterance:
        point = self.points[k]
        audio = teacher.voice.render(point, seed=0) if teacher.listens else None
        return Utterance(k + 1, point if action is None else action, audio, SAMPLE_RATE)

    def run(self, teacher: family.Teacher, ks: range) -> list[Verdict]:
        return [teacher.judge(self.utterance(teacher, k)) for k in ks]


def _fail(check: str, message: str) -> None:
    raise TeacherCheckError(f"check_teacher: {check}: {message}")


def _check_verdicts(harness: _Harness) -> None:
    teacher = harness.make(error=0.2)
    if not isinstance(teacher, Judge) or teacher.name != harness.name:
        _fail("verdicts", f"not a Judge named {harness.name!r}")
    verdicts = harness.run(teacher, range(len(harness.points)))
    for k, verdict in enumerate(verdicts):
        if not isinstance(verdict, Verdict):
            _fail("verdicts", f"utterance {k + 1} gave {type(verdict).__name__}, not a Verdict")
        if verdict.label not in (*LABELS, None) or verdict.true_label not in LABELS:
            _fail("verdicts", f"utterance {k + 1} has labels {verdict.label!r} / {verdict.true_label!r}")
        if not (np.isfinite(verdict.distance) and verdict.distance >= 0):
            _fail("verdicts", f"utterance {k + 1} has distance {verdict.distance!r}")
    if len({verdict.true_label for verdict in verdicts}) < 2:
        _fail("verdicts", "every true label is the same on a walk towards the target")


def _check_determinism(harness: _Harness) -> None:
    ks = range(len(harness.points))
    if harness.run(harness.make(error=0.3), ks) != harness.run(harness.make(error=0.3), ks):
        _fail("determinism", "the same streams gave different verdicts")


def _check_noise(harness: _Harness) -> None:
    ks = range(len(harness.points))
    one, other = harness.run(harness.make(error=0.3), ks), harness.run(harness.make(error=0.3, noise_offset=1), ks)
    if [v.label for v in one] == [v.label for v in other]:
        _fail("noise", "another noise stream gave the same spoken labels at a 30 % error rate")
    if [(v.true_label, v.distance) for v in one] != [(v.true_label, v.distance) for v in other]:
        _fail("noise", "the noise stream changed the true labels or the distances")


def _check_round_trip(harness: _Harness) -> None:
    half = len(harness.points) // 2
    original = harness.make(error=0.3)
    harness.run(original, range(half))
    stored, _ = loads(dumps(original.state_dict(), "teacher", 1), "teacher", [1])
    restored = harness.make(error=0.3)
    restored.load_state_dict(stored)
    rest = range(half, len(harness.points))
    if harness.run(original, rest) != harness.run(restored, rest):
        _fail("round_trip", "a restored teacher did not continue identically")


def _refuses(build: Callable[[], Any]) -> bool:
    try:
        build()
    except (ValueError, TypeError):
        return True
    return False


def _check_bad_options(harness: _Harness) -> None:
    target, start = harness.episode.target, harness.episode.start
    rng = np.random.default_rng(0)
    cases: dict[str, Callable[[], Any]] = {
        "error=1.5": lambda: harness.make(error=1.5),
        "an unknown option": lambda: harness.make(loudness=3),
        "mismatched shapes": lambda: family.make_teacher(harness.name, target, start[:-1], 0.0, rng, rng),
        "a target outside the box": lambda: family.make_teacher(harness.name, target + 2.0, start, 0.0, rng, rng),
    }
    options = family.options_of(harness.name)
    rule_options = options["rule"] if family.default_rule(harness.name) != "st1" else ()
    for option in (*options["common"], *rule_options, *options["percept"]):
        if option not in _BAD_VALUES:
            _fail("bad_options", f"no bad value is known for the option {option!r} (add one to _BAD_VALUES)")
        cases[f"{option}={_BAD_VALUES[option]!r}"] = lambda o=option: harness.make(**{o: _BAD_VALUES[o]})
    for what, build in cases.items():
        if not _refuses(build):
            _fail("bad_options", f"{what} was accepted")


def _check_perception(harness: _Harness) -> None:
    nan = np.full(harness.episode.target.shape, np.nan)
    teacher = harness.make()
    if teacher.listens:
        blind, seeing = harness.make(), harness.make()
        for k in range(len(harness.points)):
            try:
                unseen = blind.judge(harness.utterance(blind, k, nan))
            except ValueError as error:
                _fail("perception", f"a listener failed on utterance {k + 1} with a NaN action ({error})")
            if unseen != seeing.judge(harness.utterance(seeing, k)):
                _fail("perception", f"a listener's verdict on utterance {k + 1} depends on its action")
    elif not _refuses(lambda: teacher.judge(harness.utterance(teacher, 0, nan))):
        _fail("perception", "a box teacher accepted an utterance whose action is NaN")


_RUNNERS = {"verdicts": _check_verdicts, "determinism": _check_determinism, "noise": _check_noise,
            "round_trip": _check_round_trip, "bad_options": _check_bad_options, "perception": _check_perception}


def check_teacher(name: str, dim: int = 5, seed: int = 0) -> tuple[str, ...]:
    """Run every check of the module docstring on the registered teacher ``name``.

    Parameters
    ----------
    name : str, one of :func:`babbler.teachers.family.names`
    dim : int in [1, 10], default 5, the box dimension of the checks
    seed : int >= 0, default 0, the episode draw the checks use

    Returns
    -------
    tuple of str, the names of the checks passed (:data:`CHECKS`).

    Raises
    ------
    ValueError if ``name`` is not registered; TeacherCheckError on the first failed check.
    """
    if name not in family.names():
        raise ValueError(f"unknown teacher {name!r}; choose one of {', '.join(family.names())}")
    harness = _Harness(name, dim, seed)
    for check in CHECKS:
        _RUNNERS[check](harness)
    return CHECKS
