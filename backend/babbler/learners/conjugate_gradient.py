"""Nonlinear conjugate gradient (Polak–Ribière) with the modified secant line search
(Joshi 2003, §5.2.3–5.2.4, eqs. 5.11–5.18).

Reusable on any smooth function known only through evaluations of its value and
gradient, ``objective(x) -> (f, ∇f)``. In HCGS the function is the DSKI-interpolated
surface of −Q over the action micro-clusters, so the search runs on the learner's
*model*, never on the teacher.

The algorithm (§5.2.4)::

    d0 = r0 = −f'(x0)
    α_i   = argmin_α f(x_i + α d_i)                      (line search, below)
    x_i+1 = x_i + α_i d_i
    r_i+1 = −f'(x_i+1)
    β_i+1 = r_i+1ᵀ (r_i+1 − r_i) / (r_iᵀ r_i)           (Polak–Ribière)
    d_i+1 = r_i+1 + β_i+1 d_i

Modified secant line search (eqs. 5.15–5.18, and the two modifications of §5.2.4): the
second derivative along ``d`` is replaced by a difference of first derivatives, which
gives (eq. 5.18, from the line origin and a trial step σ)::

    α = −σ · f'(x)ᵀd / (f'(x + σd)ᵀd − f'(x)ᵀd)

and the secant recursion continues from the last two points. Because the secant step
heads for the nearest stationary point, maximum or minimum alike, (1) the value in the
*opposite* direction ``f(x − αd)`` is compared with ``f(x + αd)`` and the lower side
is taken; and (2) the values at consecutive secant iterates are compared, and as soon
as one is not lower than the previous the search *diverges* and stops at the previous
point.

Choices (the thesis does not fix them):

- β is clipped at 0 ("PR+", with a restart to steepest descent when ``d`` is not a
  descent direction and every ``restart`` iterations, default ``dim``) — the standard
  safeguard of the thesis's CG reference (Shewchuk); with an exact line search on the
  quadratic of eq. 5.11 PR, PR+ and Fletcher–Reeves coincide with linear CG, which
  converges in at most ``dim`` iterations.
- The opposite-direction check is made at every secant iteration, for the step it
  suggests from the current point: in a concave stretch (where the secant aims at a
  maximum) the mirrored step keeps going downhill, so the search crosses the concave
  region instead of stopping in it. The secant pair is (previous point, current point).
- When the very first secant iterate already fails to lower ``f``, the trial point
  ``σ`` is returned if it is lower than the origin, else the origin (no move).
- ``max_step`` bounds ``|α d|``; ``bounds`` (lo, hi) projects each new iterate onto a
  box (HCGS: the current search region).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

__all__ = ["CGResult", "LineSearchResult", "Objective", "modified_secant", "polak_ribiere"]

Objective = Callable[[np.ndarray], tuple[float, np.ndarray]]


def _norm(v: np.ndarray) -> float:
    """``np.linalg.norm`` of a real vector (d,) as it computes it, ``sqrt(v·v)``, without its dispatch."""
    return math.sqrt(float(v.dot(v)))


def _clip(v: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``np.clip(v, lo, hi)`` (the same values, NaN included) by two ufuncs, without its dispatch."""
    return np.minimum(np.maximum(v, lo), hi)


@dataclass
class LineSearchResult:
    """Outcome of :func:`modified_secant`.

    Attributes
    ----------
    alpha : float, the step along ``d`` (the point is ``x + alpha·d``)
    f : float, the value there;  grad : (d,) the gradient there
    evaluations : int, objective calls;  flipped : bool, the opposite direction was taken
    reason : "converged" | "diverged" | "flat" | "max_iter"
    """

    alpha: float
    f: float
    grad: np.ndarray
    evaluations: int
    flipped: bool
    reason: str


def modified_secant(objective: Objective, x: np.ndarray, d: np.ndarray, *, sigma: float,
                    f0: float | None = None, g0: np.ndarray | None = None, max_iter: int = 8,
                    tol: float = 1e-10, max_step: float | None = None) -> LineSearchResult:
    """Minimise ``φ(α) = f(x + α d)`` by the modified secant method (eqs. 5.15–5.18).

    Parameters
    ----------
    objective : callable, ``x -> (f(x), ∇f(x))``
    x : (n,) float64, line origin;  d : (n,) float64, search direction (non-zero)
    sigma : float > 0, trial step σ of eq. 5.15 (in units of ``α``)
    f0, g0 : optional value and gradient at ``x`` (saves one evaluation)
    max_iter : int >= 1, secant iterations
    tol : float, stop when ``|φ'(α)| <= tol·max(1, |φ'(0)|)`` or α stops changing
    max_step : float > 0 or None, bound on ``|α|·|d|``
    """
    x = np.asarray(x, dtype=np.float64)
    d = np.asarray(d, dtype=np.float64)
    norm_d = _norm(d)
    if norm_d == 0.0 or not sigma > 0:
        raise ValueError("modified_secant needs a non-zero direction and sigma > 0")
    evaluations = 0
    if f0 is None or g0 is None:
        f0, g0 = objective(x)
        evaluations += 1
    limit = math.inf if max_step is None else float(max_step) / norm_d
    sigma = min(float(sigma), limit)

    def phi(alpha: float) -> tuple[float, np.ndarray, float]:
        nonlocal evaluations
        evaluations += 1
        f, g = objective(x + alpha * d)
        return float(f), g, float(g @ d)

    slope0 = float(g0 @ d)
    f_b, g_b, s_b, a_b = float(f0), np.asarray(g0, dtype=np.float64), slope0, 0.0  # current (best) point
    f_s, g_s, s_s = phi(sigma)
    a_prev, s_prev = sigma, s_s  # the other point of the secant pair
    flipped = False
    scale = max(1.0, abs(slope0))
    reason = "max_iter"
    for _ in range(max_iter):
        denom = s_b - s_prev
        if denom == 0.0 or not math.isfinite(denom):
            reason = "flat"
            break
        alpha = a_b - s_b * (a_b - a_prev) / denom  # secant step (eq. 5.18 on the first pass)
        step = alpha - a_b
        forward = min(max(a_b + step, -limit), limit)
        backward = min(max(a_b - step, -limit), limit)
        f_f, g_f, s_f = phi(forward)
        f_o, g_o, s_o = phi(backward)  # modification 1: the opposite direction
        if f_o < f_f:
            forward, f_f, g_f, s_f = backward, f_o, g_o, s_o
            flipped = True
        if not f_f < f_b:  # modification 2: diverging -> stop at the previous point
            if a_b == 0.0 and f_s < f_b:
                a_b, f_b, g_b = sigma, f_s, g_s
            reason = "diverged"
            break
        a_prev, s_prev = a_b, s_b
        a_b, f_b, g_b, s_b = forward, f_f, g_f, s_f
        if abs(s_b) <= tol * scale or abs(a_b - a_prev) <= tol * (1.0 + abs(a_b)):
            reason = "converged"
            break
    return LineSearchResult(a_b, f_b, g_b, evaluations, flipped, reason)


@dataclass
class CGResult:
    """Outcome of :func:`polak_ribiere`.

    Attributes
    ----------
    x : (n,) the final point;  f : float its value;  grad : (n,) its gradient
    iterations : int, CG iterations (line searches) made
    evaluations : int, objective calls
    reason : "gradient" (|∇f| <= tol) | "stalled" (no decrease) | "max_iter"
    path : list of (n,) arrays, the iterates from ``x0`` on
    """

    x: np.ndarray
    f: float
    grad: np.ndarray
    iterations: int
    evaluations: int
    reason: str
    path: list[np.ndarray] = field(default_factory=list)


def polak_ribiere(objective: Objective, x0: np.ndarray, *, sigma: float, max_iter: int | None = None,
                  tol: float = 1e-8, restart: int | None = None, line_iter: int = 8,
                  max_step: float | None = None, bounds: tuple[np.ndarray, np.ndarray] | None = None,
                  keep_path: bool = False) -> CGResult:
    """Minimise ``objective`` from ``x0`` by nonlinear CG (Polak–Ribière, §5.2.4).

    Parameters
    ----------
    objective : callable, ``x -> (f(x), ∇f(x))``
    x0 : (n,) float64, starting point
    sigma : float > 0, the secant trial *distance* (|σ d|) of every line search; HCGS
        sets it from the sample density at the start point (§5.2.4, last paragraph)
    max_iter : int >= 1, default ``n``;  restart : int >= 1, default ``n``
    tol : float, stop when ``|∇f| <= tol``
    line_iter : int, secant iterations per line search
    max_step : float or None, bound on each step's length
    bounds : optional (lo, hi) arrays (n,), box onto which every iterate is projected
    keep_path : bool, record the iterates in ``path``
    """
    x = np.array(x0, dtype=np.float64)
    n = x.size
    max_iter = n if max_iter is None else int(max_iter)
    restart = n if restart is None else int(restart)
    if bounds is not None:
        lo, hi = (np.asarray(b, dtype=np.float64) for b in bounds)
        x = _clip(x, lo, hi)
    f, g = objective(x)
    f = float(f)
    evaluations = 1
    r = -g
    d = r.copy()
    path = [x.copy()] if keep_path else []
    reason = "max_iter"
    iterations = 0
    for iterations in range(1, max_iter + 1):
        rr = float(r @ r)
        if math.sqrt(rr) <= tol:
            iterations -= 1
            reason = "gradient"
            break
        search = modified_secant(objective, x, d, sigma=sigma / _norm(d), f0=f, g0=g,
                                 max_iter=line_iter, max_step=max_step)
        evaluations += search.evaluations
        x_new = x + search.alpha * d
        f_new, g_new = search.f, search.grad
        if bounds is not None:
            clipped = _clip(x_new, lo, hi)
            if not np.array_equal(clipped, x_new):
                x_new = clipped
                f_new, g_new = objective(x_new)
                f_new = float(f_new)
                evaluations += 1
        if not f_new < f:
            reason = "stalled"
            break
        x, f, g = x_new, f_new, g_new
        if keep_path:
            path.append(x.copy())
        r_new = -g
        beta = max(0.0, float(r_new @ (r_new - r)) / rr)  # Polak–Ribière, clipped at 0 (PR+)
        if iterations % restart == 0:
            beta = 0.0
        d = r_new + beta * d
        if float(d @ r_new) <= 0.0:
            d = r_new.copy()
        r = r_new
    else:
        if math.sqrt(float(r @ r)) <= tol:
            reason = "gradient"
    return CGResult(x, f, g, iterations, evaluations, reason, path)
