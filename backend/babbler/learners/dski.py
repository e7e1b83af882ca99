"""Density Sensitive Kernel Interpolation, DSKI (Joshi 2003, §5.2.2, eqs. 5.8–5.10).

Given micro-cluster centres ``x_i`` (n, d) with values ``y_i`` (their Q values), the
interpolated value at ``x`` uses the ``k`` nearest centres (thesis: 15 of 30)::

    G(x)  = Σ_i w_i(x) y_i                              (eq. 5.8)
    σ²(x) = (κ / k) Σ_i |x_i − x|²                      (eq. 5.9, κ = kernel variance factor)
    w_i   = C exp(−|x − x_i|² / (2 σ²)),  Σ_i w_i = 1   (eq. 5.10)

The kernel width follows the local sparseness, so the surface is smooth where the
centres are sparse and sharp where they are dense; a larger κ flattens it.

Notes on exactness (documented choice)
--------------------------------------
Eqs. 5.8–5.10 define a normalised kernel *smoother*: at a centre ``x_j`` the other
centres keep a positive weight, so ``G(x_j)`` equals ``y_j`` only in the limit κ → 0
(the error decays like ``exp(−1/(2κ))``), or when the neighbours' values agree. This is
kept on purpose: any smooth convex-combination scheme that interpolated exactly would
need every ``w_i`` (i ≠ j) to have a minimum, hence a zero gradient, at ``x_j``, so
``∇G`` would vanish at every micro-cluster and the conjugate-gradient search started
from one would never move. The tests check the limit and the dominance of the
coincident centre instead.

The gradient is analytic for a fixed neighbour set (the set changes only on the
measure-zero boundaries of the k-NN cells). With ``s_i = |x − x_i|²``,
``ln e_i = −s_i / (2σ²)`` and ``∇σ² = 2κ(x − x̄)`` (``x̄`` the neighbours' mean)::

    ∇G = Σ_i w_i (y_i − G) ∇ln e_i,   ∇ln e_i = −(x − x_i)/σ² + s_i κ (x − x̄)/σ⁴
"""

from __future__ import annotations

import numpy as np

__all__ = ["dski", "dski_weights"]

_sum = np.add.reduce


def _neighbours(x: np.ndarray, points: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Indices and squared distances of the ``k`` nearest rows of ``points`` to ``x``."""
    diff = points - x
    sq = np.einsum("ij,ij->i", diff, diff)
    n = sq.shape[0]
    if k >= n:
        return np.arange(n), sq
    index = np.argpartition(sq, k - 1)[:k]
    return index, sq[index]


def dski_weights(x: np.ndarray, points: np.ndarray, neighbours: int = 15,
                 kernel_factor: float = 1.0) -> tuple[np.ndarray, np.ndarray, float]:
    """The DSKI weights at ``x`` (d,) over ``points`` (n, d): ``(indices, weights, σ²)``.

    ``weights`` (k,) are eq. 5.10's, summing to 1, for the rows ``indices`` of
    ``points`` (the ``min(neighbours, n)`` nearest); ``σ²`` is eq. 5.9's local
    sparseness. If every neighbour coincides with ``x`` (σ² = 0) they share the weight equally.
    """
    x = np.asarray(x, dtype=np.float64)
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[0] == 0 or points.shape[1] != x.shape[-1]:
        raise ValueError(f"points must be (n >= 1, {x.shape[-1]}), got {points.shape}")
    if neighbours < 1 or not kernel_factor > 0:
        raise ValueError(f"need neighbours >= 1 and kernel_factor > 0, got {neighbours!r}, {kernel_factor!r}")
    index, sq = _neighbours(x, points, int(neighbours))
    sigma2 = kernel_factor * float(sq.mean())  # eq. 5.9
    if sigma2 <= 0.0:
        return index, np.full(index.size, 1.0 / index.size), 0.0
    logits = -sq / (2.0 * sigma2)  # eq. 5.10 (before C)
    w = np.exp(logits - logits.max())
    return index, w / w.sum(), sigma2


def dski(x: np.ndarray, points: np.ndarray, values: np.ndarray, neighbours: int = 15, kernel_factor: float = 1.0,
         gradient: bool = False) -> float | tuple[float, np.ndarray]:
    """The DSKI interpolation ``G(x)`` of eq. 5.8, and optionally its gradient.

    Parameters
    ----------
    x : (d,) float64, where to evaluate
    points : (n, d) float64, the micro-cluster centres (n >= 1)
    values : (n,) float64, their values y_i (Q values)
    neighbours : int >= 1, k of the k-nearest centres used (thesis: 15)
    kernel_factor : float > 0, κ of eq. 5.9
    gradient : bool, also return ∇G (d,)

    Returns
    -------
    ``G`` (float), or ``(G, ∇G)`` when ``gradient`` is true.
    """
    x = np.asarray(x, dtype=np.float64)
    points = np.asarray(points, dtype=np.float64)
    values = np.asarray(values, dtype=np.float64)
    if points.ndim != 2 or points.shape[0] == 0 or points.shape[1] != x.shape[-1] or values.shape != points.shape[:1]:
        raise ValueError(f"need points (n >= 1, {x.shape[-1]}) and values (n,), got {points.shape}, {values.shape}")
    if neighbours < 1 or not kernel_factor > 0:
        raise ValueError(f"need neighbours >= 1 and kernel_factor > 0, got {neighbours!r}, {kernel_factor!r}")
    g, grad = dski_value_gradient(x, points, values, int(neighbours), float(kernel_factor))
    return (g, grad) if gradient else g


def dski_value_gradient(x: np.ndarray, points: np.ndarray, values: np.ndarray, neighbours: int,
                        kernel_factor: float) -> tuple[float, np.ndarray]:
    """Guts of :func:`dski`: ``(G(x), ∇G(x))``; no input validation (float64 arrays assumed).

    This is the inner loop of HCGS's conjugate-gradient search, so it avoids every
    avoidable numpy call.
    """
    diff = x - points  # (n, d)
    sq = np.einsum("ij,ij->i", diff, diff)
    k = sq.shape[0]
    if neighbours < k:
        index = np.argpartition(sq, neighbours - 1)[:neighbours]
        diff, sq, values, k = diff[index], sq[index], values[index], neighbours
    # np.add.reduce is what ndarray.sum calls, without its Python wrapper (the same sums, to the bit).
    sigma2 = kernel_factor * float(_sum(sq)) / k  # eq. 5.9
    if sigma2 <= 0.0:
        return float(_sum(values)) / k, np.zeros_like(x)
    # eq. 5.10 up to C. sq / σ² <= k / κ, so without a shift exp cannot underflow to 0 when k/κ < 1000;
    # only a very narrow kernel needs the (costlier) shift by the nearest distance.
    w = np.exp(sq * (-0.5 / sigma2)) if k < 1000.0 * kernel_factor else np.exp((sq.min() - sq) * (0.5 / sigma2))
    w /= _sum(w)
    g = float(w @ values)  # eq. 5.8
    a = w * (values - g)
    grad = (float(a @ sq) * kernel_factor / (sigma2 * sigma2 * k)) * _sum(diff, axis=0) - (a @ diff) / sigma2
    return g, grad
