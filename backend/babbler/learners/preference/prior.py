"""An optional prior over the target: most of its mass in a window around a reference point.

The preference learner's own default is uniform over the box (:mod:`.particles`). A body that
knows where its own controls usually sit (a vocal tract babbles near its rest posture,
:mod:`babbler.brain.babbling`) may give it a window prior instead:

    p(t) = mass * U(W) + (1 - mass) * U([0, 1]^dim),   W = [0, 1]^dim ∩ prod_i [c_i - w_i, c_i + w_i]

so the window is where the search starts and the rest of the box stays reachable.
"""

from __future__ import annotations

import numpy as np


class WindowPrior:
    """``mass`` uniform on the window of half-widths ``widths`` around ``centre``, the rest uniform on the box.

    Parameters
    ----------
    centre : ndarray, shape (dim,)
        The window's centre, in ``[0, 1]``.
    widths : ndarray, shape (dim,)
        Half-widths (box units), each in ``(0, 1]``.
    mass : float
        Probability of the window, in ``(0, 1)``.
    """

    def __init__(self, centre: np.ndarray, widths: np.ndarray, mass: float) -> None:
        centre, widths = np.asarray(centre, dtype=np.float64), np.asarray(widths, dtype=np.float64)
        if centre.shape != widths.shape or centre.ndim != 1:
            raise ValueError(f"prior widths must have one value per dimension ({centre.size}), got {widths.size}")
        if not (np.all(np.isfinite(widths)) and np.all(widths > 0) and np.all(widths <= 1)):
            raise ValueError(f"prior widths must be in (0, 1], got {widths.tolist()}")
        if not (isinstance(mass, (int, float)) and 0.0 < mass < 1.0):
            raise ValueError(f"prior mass must be in (0, 1), got {mass!r}")
        self.low = np.clip(centre - widths, 0.0, 1.0)
        self.high = np.clip(centre + widths, 0.0, 1.0)
        self.mass = float(mass)
        volume = float(np.prod(self.high - self.low))
        # Density inside the window (box volume 1) and outside it.
        self._log_inside = float(np.log(self.mass / volume + (1.0 - self.mass)))
        self._log_outside = float(np.log(1.0 - self.mass))

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """(n, dim) draws from the prior."""
        in_window = rng.random(n) < self.mass
        points = rng.random((n, self.low.size))
        points[in_window] = self.low + points[in_window] * (self.high - self.low)
        return points

    def log_density(self, points: np.ndarray) -> np.ndarray:
        """(n,) log prior density of points (n, dim) inside the box (outside it: not defined)."""
        inside = np.all((points >= self.low) & (points <= self.high), axis=1)
        return np.where(inside, self._log_inside, self._log_outside)
