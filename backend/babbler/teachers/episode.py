"""One box episode of any learner under any teacher of the family, and its measures.

Seeding (pairing)
-----------------
Episode ``run`` at dimension ``d`` and placement ``p`` extends ST-1's scheme
(:mod:`babbler.teachers.st1`): ``np.random.SeedSequence([run, d, PLACEMENTS[p]]).spawn(4)``
gives, in order, the *geometry* (target, then start), the *noise* (the channel's three
uniforms per utterance), the *learner* seed and, new, the *teacher* stream (a metric's
rotation, a target's drift). The first three are exactly ST-1's, so for ST-1's placements
the targets, starts and noise equal :func:`babbler.teachers.st1.draw_episode`'s. Nothing
else enters the seed: every learner, teacher and error rate of a cell sees the same
targets, starts and noise (a metric teacher's rotation is the same for every learner).

``outer`` (new): every coordinate uniform on ``[0, 0.2] U [0.8, 1]``, targets outside the
central region.

Convergence is the ST-1 criterion in the teacher's own metric: the first utterance whose
distance is ``<= D0 / 20``, ``D0`` the start point's distance in that metric.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from babbler import learners
from babbler.body import SAMPLE_RATE
from babbler.teachers import family
from babbler.teachers.port import Utterance
from babbler.teachers.st1 import CONVERGENCE_FACTOR, PLACEMENT_CODES, draw_target

PLACEMENTS: dict[str, int] = {**PLACEMENT_CODES, "outer": 4}
DEFAULT_CAP = 2000
RISE_WINDOW = 10
RISE_STRETCH = 30
SAME_SOUND = 1e-9


@dataclass(frozen=True)
class Draw:
    """Everything random about one episode: ``target``, ``start`` (d,), the streams, the learner seed."""

    target: np.ndarray
    start: np.ndarray
    noise_seed: np.random.SeedSequence
    learner_seed: int
    teacher_seed: np.random.SeedSequence


def draw(run: int, dim: int, placement: str) -> Draw:
    """The draw of episode ``run`` (int >= 0) at ``dim`` (int >= 1) and ``placement`` (a key of :data:`PLACEMENTS`)."""
    if placement not in PLACEMENTS:
        raise ValueError(f"placement must be one of {', '.join(PLACEMENTS)}, got {placement!r}")
    if not isinstance(dim, (int, np.integer)) or dim < 1:
        raise ValueError(f"dim must be a positive integer, got {dim!r}")
    if not isinstance(run, (int, np.integer)) or run < 0:
        raise ValueError(f"run must be an integer >= 0, got {run!r}")
    geometry_seed, noise_seed, learner_seed, teacher_seed = np.random.SeedSequence(
        [int(run), int(dim), PLACEMENTS[placement]]).spawn(4)
    geometry = np.random.default_rng(geometry_seed)
    if placement == "outer":
        u = geometry.random(int(dim)) * 0.4
        target = np.where(u < 0.2, u, u + 0.6)
    else:
        target = draw_target(placement, int(dim), geometry)
    start = geometry.random(int(dim))
    return Draw(target, start, noise_seed, int(learner_seed.generate_state(1)[0]), teacher_seed)


def worst_rise(distances: np.ndarray, d0: float, window: int = RISE_WINDOW, stretch: int = RISE_STRETCH) -> float:
    """Largest ``m[j] - m[i]`` over ``j - i >= stretch``, divided by ``d0``; 0 if none is positive.

    ``m`` is the rolling median of ``distances`` (n,) over ``window`` utterances (full
    windows only, ``m[k]`` ends at utterance ``k + window - 1``).
    """
    distances = np.asarray(distances, dtype=np.float64)
    if distances.size < window + stretch or d0 <= 0:
        return 0.0
    medians = np.median(np.lib.stride_tricks.sliding_window_view(distances, window), axis=1)
    lowest_before = np.minimum.accumulate(medians[:-stretch])
    return max(0.0, float(np.max(medians[stretch:] - lowest_before)) / d0)


def longest_repeat(distances: np.ndarray, labels: list[str | None], tolerance: float = SAME_SOUND) -> int:
    """The most consecutive utterances sounding like the one before (``|ΔD| < tolerance``).

    A stretch of repeats begun by an utterance heard as Good is not counted.

    ``distances`` (n,) and ``labels`` (n, what the learner heard) per utterance; a stretch of
    repeats of an utterance heard as ``"good"`` (saying the praised sound again) is not counted.
    """
    distances = np.asarray(distances, dtype=np.float64)
    if len(labels) != distances.size:
        raise ValueError(f"labels ({len(labels)}) and distances ({distances.size}) must have one length")
    longest = current = 0
    for k in range(1, distances.size):
        if abs(distances[k] - distances[k - 1]) < tolerance:
            if current == 0 and labels[k - 1] == "good":
                current = -1
            if current >= 0:
                current += 1
                longest = max(longest, current)
        else:
            current = 0
    return longest


@dataclass(frozen=True)
class TeacherEpisode:
    """Outcome of one episode.

    Attributes
    ----------
    steps : int or None
        Index of the first utterance with ``D <= D0 / 20`` in the teacher's metric (None: cap reached).
    cap : int
    d0 : float, the start point's distance in the teacher's metric
    distances : ndarray (n,), each utterance's distance (what was actually produced), n = steps or cap
    labels : list of str or None (n,), what the learner heard
    worst_rise : float, see :func:`worst_rise` (fraction of ``d0``)
    longest_repeat : int, see :func:`longest_repeat`
    """

    steps: int | None
    cap: int
    d0: float
    distances: np.ndarray
    labels: list[str | None]
    worst_rise: float
    longest_repeat: int

    @property
    def converged(self) -> bool:
        return self.steps is not None


def run_teacher_episode(learner_name: str, teacher_name: str, dim: int, error: float, placement: str, run: int,
                        cap: int = DEFAULT_CAP, *, teacher_options: dict[str, Any] | None = None,
                        **learner_options: Any) -> TeacherEpisode:
    """Episode ``run`` of ``learner_name`` (a name of :func:`babbler.learners.names`) taught by ``teacher_name``.

    Parameters
    ----------
    learner_name : str
    teacher_name : str, a name of :func:`babbler.teachers.family.names`
    dim : int >= 1 (<= 10 for the listener)
    error : float in [0, 1], label error rate
    placement : str, a key of :data:`PLACEMENTS`
    run : int >= 0 (see the module docstring for the seeding)
    cap : int >= 1, utterance budget
    teacher_options : options of the teacher (see :mod:`babbler.teachers.family`)
    learner_options : keyword options of the learner
    """
    if not isinstance(cap, (int, np.integer)) or cap < 1:
        raise ValueError(f"cap must be a positive integer, got {cap!r}")
    episode = draw(run, dim, placement)
    teacher = family.make_teacher(teacher_name, episode.target, episode.start, error,
                                  np.random.default_rng(episode.noise_seed),
                                  np.random.default_rng(episode.teacher_seed), **(teacher_options or {}))
    learner = learners.create(learner_name, dim=dim, start=episode.start, seed=episode.learner_seed,
                              **learner_options)
    d0 = teacher.initial_distance
    radius = d0 / CONVERGENCE_FACTOR
    distances: list[float] = []
    labels: list[str | None] = []
    steps = None
    for step in range(1, int(cap) + 1):
        x = learner.propose()
        # The same posture always sounds the same: the listener's own noise is the channel's.
        audio = teacher.voice.render(x, seed=0) if teacher.listens else None
        verdict = teacher.judge(Utterance(step, x, audio, SAMPLE_RATE))
        learner.feedback(verdict.label)
        distances.append(verdict.distance)
        labels.append(verdict.label)
        if verdict.distance <= radius:
            steps = step
            break
    trace = np.asarray(distances)
    return TeacherEpisode(steps, int(cap), d0, trace, labels, worst_rise(trace, d0), longest_repeat(trace, labels))
