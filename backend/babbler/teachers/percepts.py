"""What a box teacher perceives of an utterance: its distance to the target in the unit box.

A percept has ``distance(utterance) -> float >= 0`` (judging one utterance; it may advance the
percept's own state), ``start_distance(utterance)`` (``D0``, leaving the state alone) and
plain-value ``state_dict`` / ``load_state_dict``; it is the only part of a teacher that looks
at the utterance.

- :class:`BoxPercept` — a fixed target and any metric (Euclidean for ST-1, a
  :class:`~babbler.teachers.metrics.QuadraticMetric` for the metric teachers). It reads
  ``utterance.action``: inside knowledge, as ST-1 has.
- :class:`DriftingBoxPercept` — the target takes one step of a seeded Gaussian random walk
  per utterance (reflected at the box faces): a teacher whose idea of the vowel wanders,
  as a person's standard does over a long session.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from babbler.learners._rng import load_rng_state, rng_state
from babbler.teachers.port import Utterance

Metric = Callable[[np.ndarray, np.ndarray], float]
DEFAULT_DRIFT_RATE = 0.002


def _check_box_point(name: str, point: np.ndarray) -> np.ndarray:
    point = np.array(point, dtype=np.float64)
    if point.ndim != 1 or point.size < 1 or not np.all(np.isfinite(point)):
        raise ValueError(f"{name} must be a finite 1-d array, got shape {point.shape}")
    if np.any((point < 0) | (point > 1)):
        raise ValueError(f"{name} must lie in the box [0, 1]^d")
    return point


class BoxPercept:
    """``metric(clip(action), target)``.

    Parameters
    ----------
    metric : callable ``(x, t) -> float``
        Distance on the box (``x``, ``t`` of shape (d,)).
    target : array (d,) in [0, 1]
    """

    def __init__(self, metric: Metric, target: np.ndarray) -> None:
        if not callable(metric):
            raise TypeError(f"metric must be callable, got {type(metric).__name__}")
        self.metric = metric
        self.target = _check_box_point("target", target)

    def point(self, utterance: Utterance) -> np.ndarray:
        """The utterance's action (d,) after clipping to the box; ValueError if not finite or of another shape."""
        action = np.asarray(utterance.action, dtype=np.float64)
        if action.shape != self.target.shape or not np.all(np.isfinite(action)):
            raise ValueError(f"utterance action must be a finite array of shape {self.target.shape}, "
                             f"got shape {action.shape}")
        return np.clip(action, 0.0, 1.0)

    def distance(self, utterance: Utterance) -> float:
        """Distance of ``utterance`` to the target in the metric."""
        return float(self.metric(self.point(utterance), self.target))

    def start_distance(self, utterance: Utterance) -> float:
        """``D0``: the distance of the start point (utterance 0), leaving any state untouched."""
        return BoxPercept.distance(self, utterance)

    def state_dict(self) -> dict[str, Any]:
        return {}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        del state


class DriftingBoxPercept(BoxPercept):
    """A :class:`BoxPercept` whose target drifts: before each judgement ``t <- reflect(t + rate · g / sqrt(d))``.

    ``g ~ N(0, I)``; ``reflect`` folds the walk back into the box at its faces.

    Parameters
    ----------
    metric, target : as :class:`BoxPercept` (``target`` is where the walk starts)
    rng : numpy.random.Generator, the walk's stream (d normals per utterance)
    rate : float >= 0, default 0.002
        RMS length of one step (box units per utterance).
    """

    def __init__(self, metric: Metric, target: np.ndarray, rng: np.random.Generator,
                 rate: float = DEFAULT_DRIFT_RATE) -> None:
        super().__init__(metric, target)
        rate = float(rate)
        if not math.isfinite(rate) or rate < 0:
            raise ValueError(f"rate must be a finite number >= 0, got {rate!r}")
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        self.rate = rate
        self.rng = rng

    def distance(self, utterance: Utterance) -> float:
        """Moves the target one step, then measures ``utterance`` against it."""
        point = self.point(utterance)
        step = self.rng.standard_normal(self.target.size) * (self.rate / math.sqrt(self.target.size))
        # Reflection keeps the walk in the box without piling mass on the faces.
        moved = np.abs(self.target + step)
        self.target = np.where(moved > 1.0, 2.0 - moved, moved)
        return float(self.metric(point, self.target))

    def state_dict(self) -> dict[str, Any]:
        return {"target": self.target.copy(), "rng": rng_state(self.rng)}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.target = _check_box_point("target", state["target"])
        load_rng_state(self.rng, state["rng"])
