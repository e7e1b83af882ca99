"""Small helpers the benchmarks share: a free loopback port and millisecond percentiles."""

from __future__ import annotations

import socket
from collections.abc import Sequence

import numpy as np


def free_port() -> int:
    """A TCP port on 127.0.0.1 that is free now (the OS picks it)."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def percentiles_ms(seconds: Sequence[float]) -> tuple[float | None, float | None, float | None]:
    """(p50, p99, max) of durations given in seconds, in milliseconds rounded to 0.01; Nones if empty."""
    if len(seconds) == 0:
        return None, None, None
    ms = np.asarray(seconds, dtype=np.float64) * 1000.0
    return (round(float(np.percentile(ms, 50)), 2), round(float(np.percentile(ms, 99)), 2),
            round(float(ms.max()), 2))
