"""What the page plots about each utterance: PCA coordinates, formants, a log spectrum, the teacher's aim.

Pure functions and one small class, free of the server, so they are tested on arrays.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from babbler.acoustics import measure_formants
from babbler.brain.brain import Brain, TickResult

__all__ = ["SPECTRUM_BINS", "SPECTRUM_TOP_HZ", "ActionPCA", "log_spectrum", "teacher_target", "utterance_formants"]

SPECTRUM_BINS = 128
SPECTRUM_TOP_HZ = 5512.5  # Nyquist of 11025 Hz
# The central 0.1 s of a (static) vowel: 8 LPC frames give F1-F3 within ~3 % of the central 0.4 s, for
# a fifth of the time (this runs once per tick of every live robot).
_DB_FLOOR = -120.0


def log_spectrum(audio: np.ndarray, sample_rate: int, bins: int = SPECTRUM_BINS) -> list[float]:
    """``bins`` levels (dB, power re full scale) of ``audio`` (n,) from 0 Hz to Nyquist, equal widths.

    One Hann-windowed FFT of the whole utterance; each bin is the mean power of the FFT
    lines whose frequency falls in it, floored at -120 dB.
    """
    audio = np.asarray(audio, dtype=np.float64)
    if audio.ndim != 1 or audio.size < 2 * bins:
        raise ValueError(f"audio must be 1-D with at least {2 * bins} samples, got shape {audio.shape}")
    window = np.hanning(audio.size)
    power = np.abs(np.fft.rfft(audio * window)) ** 2 / np.sum(window**2)
    frequencies = np.fft.rfftfreq(audio.size, 1.0 / sample_rate)
    index = np.minimum((frequencies / (sample_rate / 2.0) * bins).astype(int), bins - 1)
    sums = np.bincount(index, weights=power, minlength=bins)
    counts = np.maximum(np.bincount(index, minlength=bins), 1)
    levels = 10.0 * np.log10(np.maximum(sums / counts, 10 ** (_DB_FLOOR / 10)))
    return [round(float(v), 2) for v in levels]


def utterance_formants(audio: np.ndarray, sample_rate: int) -> list[float | None]:
    """F1-F3 (Hz, to 0.1) of a vowel, as every part of Babbler measures them (:func:`babbler.acoustics.measure_formants`)."""
    return [None if f is None else round(f, 1) for f in measure_formants(np.asarray(audio, dtype=np.float64),
                                                                          sample_rate)]


class ActionPCA:
    """A running 2-D PCA of the robot's actions (unit-box coordinates) whose picture stays still.

    The plane is refitted (SVD of the centred actions kept, at most ``capacity``) every
    ``refresh_every`` added actions. A bare refit may flip an axis, swap the two when their
    variances cross, or turn the plane, and the page keeps each point where it was first drawn;
    so each new basis is rotated (or reflected) within its plane, and shifted, to put the points
    kept as close as they can be to where the previous projection had them: the orthogonal
    Procrustes problem (Schönemann 1966, "A generalized solution of the orthogonal Procrustes
    problem", Psychometrika 31(1), 1-10). The two axes then span the top two components but are
    not ordered by variance, and the origin is where the alignment put it.

    Args:
        refresh_every: actions added between recomputations (>= 1).
        capacity: newest actions kept (>= 2).
    """

    def __init__(self, refresh_every: int = 5, capacity: int = 2000) -> None:
        if refresh_every < 1 or capacity < 2:
            raise ValueError("refresh_every must be >= 1 and capacity >= 2")
        self.refresh_every = refresh_every
        self.capacity = capacity
        # The actions kept, a ring (capacity, dim) made (and written through, so resident) with the first
        # action: a live robot's memory stays flat while it fills (a deque of small arrays grew ~0.2 KB a tick).
        self._ring: np.ndarray | None = None
        self._next = 0
        self._count = 0
        self._since_refresh = 0
        self.mean: np.ndarray | None = None
        self.basis: np.ndarray | None = None  # (2, dim), orthonormal rows
        self.offset = np.zeros(2)  # where ``mean`` is drawn

    def __len__(self) -> int:
        return self._count

    def add(self, action: np.ndarray) -> None:
        """Remember one action (dim,); refreshes the basis when due (or while there is none)."""
        action = np.asarray(action, dtype=np.float64).reshape(-1)
        if self._ring is None:
            self._ring = np.full((self.capacity, action.size), np.nan)
        elif action.size != self._ring.shape[1]:
            raise ValueError(f"actions must have {self._ring.shape[1]} coordinates, got {action.size}")
        self._ring[self._next] = action
        self._next = (self._next + 1) % self.capacity
        self._count = min(self._count + 1, self.capacity)
        self._since_refresh += 1
        if self.basis is None or self._since_refresh >= self.refresh_every:
            self.refresh()

    def _points(self) -> np.ndarray:
        """(count, dim) the actions kept, oldest first."""
        assert self._ring is not None
        if self._count < self.capacity:
            return self._ring[:self._count].copy()
        return np.concatenate([self._ring[self._next:], self._ring[:self._next]])

    def refresh(self) -> None:
        """Recompute mean and basis from the actions kept; no basis until two distinct actions exist."""
        self._since_refresh = 0
        if self._count < 2:
            return
        points = self._points()
        mean = points.mean(axis=0)
        centred = points - mean
        if not np.any(np.abs(centred) > 1e-12):
            return
        _, _, vt = np.linalg.svd(centred, full_matrices=False)
        basis = np.zeros((2, points.shape[1]))
        basis[: min(2, vt.shape[0])] = vt[:2]
        offset = np.zeros(2)
        if self.basis is not None and self.mean is not None:
            drawn = (points - self.mean) @ self.basis.T + self.offset  # (n, 2): where they are on the page
            fresh = centred @ basis.T  # (n, 2), centred
            # Schönemann (1966): the orthogonal R minimising ||fresh R - (drawn - mean drawn)|| is U V^T
            # for the SVD U S V^T of fresh^T (drawn - mean drawn); the shift is the drawn points' mean.
            u, _, wt = np.linalg.svd(fresh.T @ (drawn - drawn.mean(axis=0)))
            basis = (u @ wt).T @ basis
            offset = drawn.mean(axis=0)
        self.mean, self.basis, self.offset = mean, basis, offset

    def project(self, action: np.ndarray | None) -> list[float] | None:
        """[pc1, pc2] of ``action`` (dim,), or None without a basis (or without an action)."""
        if action is None or self.basis is None or self.mean is None:
            return None
        coordinates = self.basis @ (np.asarray(action, dtype=np.float64) - self.mean) + self.offset
        return [round(float(c), 5) for c in coordinates]


def teacher_target(teacher: Any, brain: Brain, tick: TickResult) -> tuple[str | None, np.ndarray | None, float | None]:
    """What a tick's state shows of the teacher's aim: (vowel, target action (10,), estimate distance).

    The vowel is the one the utterance answered, else the one the teacher is asking for; the
    estimate is the distance (unit HL box) of the context's learner's best action, after this
    tick, to the target — what the robot would say now. All None under a teacher without a
    target (the person at the page). Call it where the brain cannot change meanwhile.
    """
    judgement = tick.judgement
    vowel = judgement.vowel if judgement is not None else getattr(teacher, "awaiting", None)
    target = None if vowel is None else getattr(teacher, "targets", {}).get(vowel)
    estimate = None
    if judgement is not None and target is not None and tick.context_id in brain.learners:
        estimate = float(np.linalg.norm(brain.best_action(tick.context_id) - target))
    return vowel, target, estimate
