"""Small helpers the benchmarks share: a free loopback port, millisecond percentiles, a process pool."""

from __future__ import annotations

import multiprocessing
import socket
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits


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


def _one_blas_thread() -> None:
    threadpool_limits(1)


def map_unordered(function: Callable[[Any], Any], tasks: Iterable[Any], jobs: int) -> Iterator[Any]:
    """``function(task)`` for every task, as they finish: in-process if ``jobs == 1``, else on ``jobs`` processes
    (forked where the platform can, so the workers start without re-importing).

    Each worker keeps BLAS to one thread: the episodes are the parallelism, and BLAS threads competing
    with the other workers for the same cores made small matrix products ten times slower.
    """
    if jobs == 1:
        with threadpool_limits(1):
            for task in tasks:
                yield function(task)
        return
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    with multiprocessing.get_context(method).Pool(jobs, initializer=_one_blas_thread) as pool:
        yield from pool.imap_unordered(function, tasks)
