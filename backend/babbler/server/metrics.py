"""What the server measures about itself: tick timings, reward commits, limits hit, refusals.

Timings (all in milliseconds, kept for the newest :data:`SAMPLES_KEPT` events of each kind):

- **tick**: from the moment a robot's tick was due (its clock reached the scheduled time,
  or a reward woke it in turn-taking) to the moment the tick's results were handed to its
  pages' send queues: the utterance frame for a speaking tick. It covers waiting for the
  robot's lock and a worker thread, the brain, the synthesis and the commit of the tick's
  log row — everything that delays what a student hears;
- **state**: from the same moment to the tick's :class:`~babbler.server.protocol.TickState`
  handed to the send queues (adds the formants, spectrum and PCA shown on the page);
- **reward**: from a RewardMessage read off the socket to its RewardAck handed to the send
  queue (the commit included).

Every limit hit goes through :meth:`Metrics.limit`: one WARNING line on the logger
``babbler.server`` naming the limit and the setting that raises it, and a counter.
"""

from __future__ import annotations

import logging
import time
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["SAMPLES_KEPT", "Metrics", "rss_mb"]

log = logging.getLogger("babbler.server")

SAMPLES_KEPT = 36_000  # per kind: twenty minutes of thirty robots ticking each second

# The setting (environment variable) that raises each limit, for the log line.
LIMIT_SETTINGS = {
    "message_size": "BABBLER_MAX_MESSAGE_BYTES",
    "message_rate": "BABBLER_MAX_MESSAGES_PER_SECOND",
    "flood": "BABBLER_FLOOD_DISCONNECT_AFTER",
    "robots": "BABBLER_MAX_ROBOTS",
    "brain_file": "BABBLER_MAX_BRAIN_FILE_BYTES",
    "brain_unpacked": "BABBLER_MAX_BRAIN_UNPACKED_BYTES",
    "connections": "BABBLER_MAX_CONNECTIONS",
    "connections_per_robot": "BABBLER_MAX_CONNECTIONS_PER_ROBOT",
    "connections_per_address": "BABBLER_MAX_CONNECTIONS_PER_ADDRESS",
    "waiting": "BABBLER_MAX_WAITING_SOCKETS",
    "audio_rate": "BABBLER_MAX_AUDIO_SECONDS_PER_SECOND",
    "waiting_per_address": "BABBLER_MAX_WAITING_PER_ADDRESS",
}


def rss_mb(pid: int | str = "self") -> float | None:
    """Resident memory of process ``pid`` in MiB (``VmRSS`` of /proc/PID/status), None if unknown."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return round(int(line.split()[1]) / 1024.0, 1)
    except (OSError, ValueError, IndexError):
        return None
    return None


class _Samples:
    """The newest :data:`SAMPLES_KEPT` (time, milliseconds) samples, in two preallocated ring arrays.

    The arrays are written through when made (so their pages are resident from the start): the
    server's memory does not creep while they fill (a deque of tuples grew by ~0.1 KB a sample,
    about 0.6 MB a minute with thirty robots, for twenty minutes).
    """

    def __init__(self, kept: int = SAMPLES_KEPT) -> None:
        self._at = np.full(kept, -np.inf)
        self._ms = np.full(kept, np.nan)
        self._next = 0
        self._count = 0

    def add(self, seconds: float) -> None:
        self._at[self._next] = time.monotonic()
        self._ms[self._next] = seconds * 1000.0
        self._next = (self._next + 1) % len(self._at)
        self._count = min(self._count + 1, len(self._at))

    def summary(self, window: float | None) -> dict[str, Any]:
        since = -np.inf if window is None else time.monotonic() - window
        at, ms = self._at[:self._count], self._ms[:self._count]
        values = ms[at >= since]
        if values.size == 0:
            return {"count": 0, "p50_ms": None, "p99_ms": None, "max_ms": None}
        return {"count": int(values.size), "p50_ms": round(float(np.percentile(values, 50)), 2),
                "p99_ms": round(float(np.percentile(values, 99)), 2), "max_ms": round(float(values.max()), 2)}


class Metrics:
    """Counters and timings of one server (methods are cheap; call them from the event loop)."""

    def __init__(self) -> None:
        self.started = time.monotonic()
        self.ticks = _Samples()
        self.states = _Samples()
        self.rewards = _Samples()
        self.limits: Counter[str] = Counter()
        self.refusals: Counter[str] = Counter()

    def limit(self, name: str, detail: str) -> None:
        """A limit was hit: log it (logger ``babbler.server``) and count it."""
        self.limits[name] += 1
        log.warning("limit %s hit: %s (raise it with %s)", name, detail, LIMIT_SETTINGS.get(name, "its setting"))

    def refused(self, what: str, detail: str) -> None:
        """An access check refused a request or a socket: log it and count it."""
        self.refusals[what] += 1
        log.warning("access refused (%s): %s", what, detail)

    def summary(self, window: float | None = None) -> dict[str, Any]:
        """Timings over the last ``window`` seconds (all kept samples when None), counters since start."""
        return {
            "uptime_s": round(time.monotonic() - self.started, 1),
            "window_s": window,
            "tick": self.ticks.summary(window),
            "state": self.states.summary(window),
            "reward": self.rewards.summary(window),
            "limits": dict(self.limits),
            "refusals": dict(self.refusals),
            "rss_mb": rss_mb(),
        }
