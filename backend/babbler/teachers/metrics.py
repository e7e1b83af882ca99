"""Distances a teacher may judge by: quadratic metrics of the unit box and the Bark scale.

- :class:`QuadraticMetric` — ``D(x, t) = sqrt((x - t)^T M (x - t))`` for a symmetric
  positive-definite ``M`` (``M = I`` is ST-1's Euclidean distance). Built by
  :func:`rotated_metric` (a random rotation of log-spaced eigenvalues with a given
  condition number) or :func:`anisotropic_metric` (a diagonal ``M``). A listener's
  distance looks like such a metric to the learner: "several HL parameters barely change
  what is heard, others move two formants at once" (``/work/shared/reference/teachers.md``).
- :func:`hz_to_bark` — Traunmüller (1990, JASA 88, p. 97), with his end corrections.
- :func:`bark_distance` — weighted Euclidean distance between formant triples in Bark.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

_SYMMETRY_TOLERANCE = 1e-10


def check_metric_matrix(matrix: np.ndarray, dim: int | None = None) -> np.ndarray:
    """``matrix`` as a float64 (d, d) array after checking it is finite, symmetric and positive definite.

    Raises ValueError otherwise (or when ``dim`` is given and the shape is not (dim, dim)).
    """
    matrix = np.array(matrix, dtype=np.float64)
    if matrix.ndim != 2 or matrix.shape[0] != matrix.shape[1] or matrix.shape[0] < 1:
        raise ValueError(f"a metric must be a square matrix, got shape {matrix.shape}")
    if dim is not None and matrix.shape != (dim, dim):
        raise ValueError(f"a metric for dimension {dim} must have shape ({dim}, {dim}), got {matrix.shape}")
    if not np.all(np.isfinite(matrix)):
        raise ValueError("a metric must be finite")
    scale = max(1.0, float(np.max(np.abs(matrix))))
    if np.max(np.abs(matrix - matrix.T)) > _SYMMETRY_TOLERANCE * scale:
        raise ValueError("a metric must be symmetric")
    matrix = 0.5 * (matrix + matrix.T)
    try:
        np.linalg.cholesky(matrix)
    except np.linalg.LinAlgError:
        raise ValueError("a metric must be positive definite") from None
    return matrix


class QuadraticMetric:
    """``D(x, t) = sqrt((x - t)^T M (x - t))``.

    Parameters
    ----------
    matrix : array (d, d)
        Symmetric positive definite (checked by :func:`check_metric_matrix`).
    """

    def __init__(self, matrix: np.ndarray) -> None:
        self.matrix = check_metric_matrix(matrix)
        self.matrix.setflags(write=False)
        # D = |L^T (x - t)| with M = L L^T: never negative under round-off, unlike the quadratic form.
        self._factor = np.linalg.cholesky(self.matrix)

    @property
    def dim(self) -> int:
        return self.matrix.shape[0]

    @property
    def condition(self) -> float:
        """Condition number of ``M`` (largest over smallest eigenvalue)."""
        eigenvalues = np.linalg.eigvalsh(self.matrix)
        return float(eigenvalues[-1] / eigenvalues[0])

    def __call__(self, x: np.ndarray, target: np.ndarray) -> float:
        """The distance (>= 0) between ``x`` (d,) and ``target`` (d,)."""
        delta = np.asarray(x, dtype=np.float64) - np.asarray(target, dtype=np.float64)
        if delta.shape != (self.dim,):
            raise ValueError(f"points must have shape ({self.dim},), got {delta.shape}")
        return float(np.linalg.norm(self._factor.T @ delta))


def _check_condition(condition: float) -> float:
    condition = float(condition)
    if not math.isfinite(condition) or condition < 1.0:
        raise ValueError(f"condition must be a finite number >= 1, got {condition!r}")
    return condition


def _spectrum(dim: int, condition: float) -> np.ndarray:
    """``dim`` eigenvalues log-spaced over ``[1, condition]``, scaled to a geometric mean of 1."""
    if not isinstance(dim, (int, np.integer)) or dim < 1:
        raise ValueError(f"dim must be a positive integer, got {dim!r}")
    condition = _check_condition(condition)
    if dim == 1:
        return np.ones(1)
    exponents = np.linspace(0.0, 1.0, int(dim))
    return condition ** (exponents - exponents.mean())


def rotated_metric(dim: int, rng: np.random.Generator, condition: float = 3.0) -> QuadraticMetric:
    """``M = Q diag(λ) Q^T`` with ``Q`` a Haar-random rotation and ``λ`` log-spaced, ``λmax / λmin = condition``.

    ``Q`` comes from the QR decomposition of a Gaussian matrix with the signs of ``R``'s
    diagonal moved into ``Q`` (Mezzadri 2007, Notices AMS 54), which makes it Haar-distributed.
    """
    eigenvalues = _spectrum(dim, condition)
    q, r = np.linalg.qr(rng.standard_normal((int(dim), int(dim))))
    q = q * np.sign(np.diag(r))[None, :]
    return QuadraticMetric((q * eigenvalues[None, :]) @ q.T)


def anisotropic_metric(dim: int, rng: np.random.Generator | None = None, condition: float = 10.0,
                       weights: Sequence[float] | None = None) -> QuadraticMetric:
    """A diagonal ``M``: the given ``weights`` (d, all > 0), or log-spaced ones with ``λmax / λmin = condition``.

    With ``rng`` the log-spaced weights are shuffled over the coordinates (so no learner
    gains from a fixed order); without it they rise with the coordinate index.
    """
    if weights is None:
        diagonal = _spectrum(dim, condition)
        if rng is not None:
            diagonal = rng.permutation(diagonal)
    else:
        diagonal = np.asarray(weights, dtype=np.float64)
        if diagonal.shape != (dim,):
            raise ValueError(f"weights must have shape ({dim},), got {diagonal.shape}")
    if not np.all(np.isfinite(diagonal)) or np.any(diagonal <= 0):
        raise ValueError("weights must be finite and > 0")
    return QuadraticMetric(np.diag(diagonal))


def hz_to_bark(frequency: np.ndarray | float) -> np.ndarray:
    """Traunmüller (1990): ``z = 26.81 f / (1960 + f) - 0.53``, then +0.15 (2 - z) below 2 Bark, +0.22 (z - 20.1)
    above 20.1.

    ``frequency`` in Hz (any shape, >= 0); returns Bark of the same shape (float64).
    """
    f = np.asarray(frequency, dtype=np.float64)
    z = 26.81 * f / (1960.0 + f) - 0.53
    z = np.where(z < 2.0, z + 0.15 * (2.0 - z), z)
    return np.where(z > 20.1, z + 0.22 * (z - 20.1), z)


def bark_distance(formants: np.ndarray, target: np.ndarray, weights: Sequence[float] = (1.0, 1.0, 1.0)) -> float:
    """``sqrt(sum_k w_k (z_k - zt_k)^2)`` over F1-F3 in Bark; ``formants``, ``target`` (3,) Hz."""
    w = np.asarray(weights, dtype=np.float64)
    delta = hz_to_bark(formants) - hz_to_bark(target)
    return float(np.sqrt(np.sum(w * delta**2)))
