"""The tick loop's one clock: virtual for headless runs, real for a live or ``--realtime`` robot.

Both count seconds and never go back. :meth:`wait_until` is how the loop waits for a tick
that is due: the virtual clock jumps there, the real one sleeps (the live server waits on
its own event loop and calls the loop only once a tick is due, so it never sleeps there).
"""

from __future__ import annotations

import time

__all__ = ["RealClock", "VirtualClock"]


class VirtualClock:
    """Time that jumps to each tick's due time: nothing waits (headless runs, tests, benches).

    Parameters
    ----------
    start : float
        The clock's first reading (s).
    """

    def __init__(self, start: float = 0.0) -> None:
        self.time = float(start)

    def now(self) -> float:
        """The current time (s)."""
        return self.time

    def wait_until(self, due: float) -> float:
        """Move to ``due`` (s) unless already later; returns the time."""
        self.time = max(self.time, float(due))
        return self.time


class RealClock:
    """Seconds moved forward by ``time.monotonic`` from ``start``: it never jumps back with the wall clock.

    Parameters
    ----------
    start : float
        The first reading (s): for a live robot the unix time at opening, kept after the
        newest time in its log (see :meth:`for_robot`).
    """

    def __init__(self, start: float = 0.0) -> None:
        self._base = float(start)
        self._origin = time.monotonic()

    @classmethod
    def for_robot(cls, floor: float = 0.0) -> "RealClock":
        """A robot's clock: unix-like, and never earlier than ``floor`` (its log's newest time, s)."""
        return cls(max(time.time(), float(floor) + 1e-3))

    def now(self) -> float:
        """The current time (s)."""
        return self._base + (time.monotonic() - self._origin)

    def wait_until(self, due: float) -> float:
        """Sleep until ``due`` (s); returns the time (at least ``due``)."""
        delay = float(due) - self.now()
        if delay > 0:
            time.sleep(delay)
        return max(self.now(), float(due))
