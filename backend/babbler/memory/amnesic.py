"""Amnesic averages: running means and covariances that keep listening to new samples.

A plain running mean gives the n-th sample the weight 1/n, so after many samples the
estimate stops moving. The amnesic mean (Weng & Hwang, TNN 2007, §III; Joshi 2003,
eq. 5.6-5.7) gives it ``(1 + mu(n)) / n`` instead::

    mean_n = alpha * mean_{n-1} + beta * x_n,   alpha = (n - 1 - mu(n)) / n,  beta = (1 + mu(n)) / n

with the three-segment amnesic function ``mu`` of :class:`AmnesicSchedule`. ``mu = 0``
is the exact running mean. For large n, ``beta`` tends to ``1 / r``: exponential
forgetting with a time constant of about ``r`` samples.

The covariance uses the exact recursion of an exponentially weighted variance
(West, CACM 22(9) 1979; Finch, "Incremental calculation of weighted mean and
variance", 2009)::

    cov_n = alpha * (cov_{n-1} + beta * d d^T),   d = x_n - mean_{n-1}

With ``mu = 0`` this is exactly the population covariance (``np.cov(..., bias=True)``).
The papers write ``alpha * cov + beta * e e^T`` with ``e = x_n - mean_n``; since
``e = alpha * d`` that form is low by a factor ``alpha`` on the new term (about 1/n),
so it never reproduces the plain covariance. We use the exact form.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class AmnesicSchedule:
    """The three-segment amnesic function ``mu(n)`` (Weng & Hwang TNN 2007; Joshi 2003 eq. 5.6).

    ``mu(n) = 0`` for ``n <= t1``; ``c * (n - t1) / (t2 - t1)`` for ``t1 < n <= t2``;
    ``c + (n - t2) / r`` for ``n > t2``.

    ``AmnesicSchedule.off()`` (``c = 0``, ``r = inf``) gives ``mu = 0``: plain averages.

    Parameters
    ----------
    t1
        samples (count) before amnesia starts. Default 20 (Weng's lab, LCA/WWN papers).
    t2
        count at which ``mu`` reaches ``c``. Default 200 (same source; Joshi 2003 used
        2000 for the action micro-clusters, a different object).
    c
        ``mu`` at ``t2``; 2 means the newest sample counts three times. Default 2.
    r
        samples per unit of further growth of ``mu``; the forgetting time constant for
        very large n. Default 10000. ``math.inf`` stops the growth.
    """

    t1: float = 20.0
    t2: float = 200.0
    c: float = 2.0
    r: float = 10000.0

    def __post_init__(self) -> None:
        for name in ("t1", "t2", "c", "r"):
            value = getattr(self, name)
            if not isinstance(value, (int, float, np.integer, np.floating)) or isinstance(value, bool):
                raise TypeError(f"AmnesicSchedule.{name} must be a number, got {value!r}")
            if math.isnan(value):
                raise ValueError(f"AmnesicSchedule.{name} must not be NaN")
        if not (math.isfinite(self.t1) and self.t1 >= 1):
            raise ValueError(f"t1 must be a finite number >= 1, got {self.t1}")
        if not (math.isfinite(self.t2) and self.t2 > self.t1):
            raise ValueError(f"t2 must be finite and greater than t1 = {self.t1}, got {self.t2}")
        if not (math.isfinite(self.c) and self.c >= 0):
            raise ValueError(f"c must be a finite number >= 0, got {self.c}")
        if not self.r > 1:
            raise ValueError(f"r must be greater than 1 (or inf), got {self.r}")
        # alpha = (n - 1 - mu(n)) / n must stay positive for n >= 2. Both mu and n - 1 are
        # piecewise linear, so checking the segment ends (and the last slope, 1/r < 1) suffices.
        if not (self.c / (self.t2 - self.t1) < self.t1 and self.c < self.t2 - 1):
            raise ValueError(
                f"mu(n) must stay below n - 1: need c / (t2 - t1) < t1 and c < t2 - 1 "
                f"(got t1={self.t1}, t2={self.t2}, c={self.c})"
            )

    @classmethod
    def off(cls) -> AmnesicSchedule:
        """No amnesia: every estimate is the plain running mean / population covariance."""
        return cls(c=0.0, r=math.inf)

    def mu(self, n: int) -> float:
        """The amnesic parameter for the n-th sample (n >= 1 counts the sample itself)."""
        if n <= self.t1:
            return 0.0
        if n <= self.t2:
            return self.c * (n - self.t1) / (self.t2 - self.t1)
        return self.c + (n - self.t2) / self.r

    def weights(self, n: int) -> tuple[float, float]:
        """``(alpha, beta)``: the weights of the old estimate and of the n-th sample (sum 1).

        ``n = 1`` gives ``(0, 1)``: the first sample is the estimate.
        """
        if n <= 1:
            return 0.0, 1.0
        beta = (1.0 + self.mu(n)) / n
        return 1.0 - beta, beta

    def as_array(self) -> np.ndarray:
        """``[t1, t2, c, r]`` as float64 (``r`` may be inf), for storage."""
        return np.array([self.t1, self.t2, self.c, self.r], dtype=np.float64)

    @classmethod
    def from_array(cls, values: np.ndarray) -> AmnesicSchedule:
        """Inverse of :meth:`as_array`; raises ``ValueError`` on a wrong shape or values."""
        values = np.asarray(values)
        if values.shape != (4,) or values.dtype != np.float64:
            raise ValueError(f"amnesic schedule must be float64 of shape (4,), got {values.dtype} {values.shape}")
        return cls(*(float(v) for v in values))


def update_mean(mean: np.ndarray, x: np.ndarray, alpha: float, beta: float) -> None:
    """In place: ``mean <- alpha * mean + beta * x`` (any matching shapes)."""
    mean *= alpha
    mean += beta * x


def update_mean_and_covariance(
    mean: np.ndarray, cov: np.ndarray, x: np.ndarray, alpha: float, beta: float
) -> None:
    """In place: amnesic update of ``mean`` (d,) and ``cov`` (d, d) with sample ``x`` (d,).

    Uses the exact weighted recursion of the module docstring; with the weights of
    ``AmnesicSchedule.off()`` the results are the running mean and population covariance.
    """
    deviation = x - mean
    cov += beta * np.outer(deviation, deviation)
    cov *= alpha
    mean += beta * deviation
