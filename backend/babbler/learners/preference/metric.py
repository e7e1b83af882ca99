"""The teacher's sense of distance, learned from its comparisons.

A person's "closer" is not the learner's Euclidean distance in the action box: controls that
barely change the sound count little, and controls that move two formants together count as
one (``shared/reference/teachers.md``). Modelling the teacher's distance as a Mahalanobis
metric ``|u|_M^2 = u^T M u``, the comparison "``x`` is closer to ``t`` than ``p``" reads

    |t - p|_M^2 - |t - x|_M^2 = <M, A(t)> > 0,   A(t) = (t - p)(t - p)^T - (t - x)(t - x)^T

which is *linear* in ``M`` (the observation behind metric learning from relative comparisons,
Schultz & Joachims 2003, NeurIPS). So, at the posterior's estimate of ``t``, fitting ``M`` to the
labels is a logistic regression over symmetric matrices, penalised towards the identity (the
learner's own metric, the only one it has grounds for before any evidence).
"""

from __future__ import annotations

import numpy as np

_SHARPNESS = 8.0           # logistic slope on the scale-free margin <M, A> / (|t-p|^2 + |t-x|^2)
_EIGEN_RANGE = (0.1, 10.0)  # the fitted metric's eigenvalues are kept in this range (trace fixed at dim)
_NEWTON_STEPS = 8


def _features(target: np.ndarray, previous: np.ndarray, current: np.ndarray) -> np.ndarray:
    """(k, dim, dim) A_k(t) / (|t-p_k|^2 + |t-x_k|^2), the scale-free comparison matrices."""
    u, v = target - previous, target - current
    scale = np.einsum("ij,ij->i", u, u) + np.einsum("ij,ij->i", v, v)
    outer = np.einsum("ki,kj->kij", u, u) - np.einsum("ki,kj->kij", v, v)
    return outer / np.maximum(scale, 1e-300)[:, None, None]


def fit_metric(target: np.ndarray, previous: np.ndarray, current: np.ndarray, signs: np.ndarray,
               strength: float) -> np.ndarray:
    """The metric (dim, dim), trace ``dim``, that best explains ``signs`` at ``target``.

    Parameters
    ----------
    target : ndarray, shape (dim,)
        The estimate of the wanted point.
    previous, current : ndarray, shape (k, dim)
        Each comparison's earlier and later utterance.
    signs : ndarray, shape (k,)
        +1 where the label said "closer", -1 "farther", 0 where it said neither (ignored).
    strength : float
        Weight of the penalty ``|M - I|_F^2`` (larger keeps ``M`` nearer the identity).
    """
    dim = len(target)
    used = signs != 0
    if not np.any(used):
        return np.eye(dim)
    features = _features(target, previous[used], current[used]).reshape(-1, dim * dim)
    s = signs[used].astype(np.float64)
    identity = np.eye(dim).ravel()
    m = identity.copy()
    for _ in range(_NEWTON_STEPS):
        z = _SHARPNESS * s * (features @ m)
        p = 1.0 / (1.0 + np.exp(np.clip(z, -50.0, 50.0)))            # sigma(-z)
        grad = -_SHARPNESS * features.T @ (s * p) + 2.0 * strength * (m - identity)
        curvature = _SHARPNESS ** 2 * p * (1.0 - p)
        hessian = (features * curvature[:, None]).T @ features + 2.0 * strength * np.eye(dim * dim)
        m = m - np.linalg.solve(hessian, grad)
    metric = m.reshape(dim, dim)
    metric = 0.5 * (metric + metric.T)
    eigenvalues, vectors = np.linalg.eigh(metric)
    eigenvalues = np.maximum(eigenvalues, 1e-6)
    eigenvalues *= dim / eigenvalues.sum()
    eigenvalues = np.clip(eigenvalues, *_EIGEN_RANGE)
    return (vectors * eigenvalues) @ vectors.T


def whitening(metric: np.ndarray) -> np.ndarray:
    """(dim, dim) ``W`` with ``W^T W = metric``: distances under ``metric`` are Euclidean after ``u -> W u``."""
    eigenvalues, vectors = np.linalg.eigh(0.5 * (metric + metric.T))
    return (vectors * np.sqrt(np.maximum(eigenvalues, 0.0))).T
