"""Where the server's CPU goes: one ``cProfile`` per thread, on CPU time, merged at shutdown.

Enabled by :attr:`Settings.profile_to <babbler.server.settings.Settings.profile_to>`
(``BABBLER_PROFILE_TO=path``; ``babbler bench serve --profile``). The event loop's thread and
every worker thread get a profiler timed by :func:`time.thread_time`, so a function's time
is the CPU its thread spent in it (not the time it waited for the GIL, a lock or the disk).
At shutdown the profiles are merged and written to ``path`` (``pstats`` format) and
``path.txt`` (the functions with the most cumulative and own time). Profiling slows the
server; compare shares, not absolute times, with an unprofiled run.
"""

from __future__ import annotations

import cProfile
import io
import pstats
import threading
import time
from pathlib import Path

TOP = 40


class ThreadProfiles:
    """The profilers of the threads that called :meth:`enable_here`."""

    def __init__(self) -> None:
        self._profiles: list[cProfile.Profile] = []
        self._lock = threading.Lock()

    def enable_here(self) -> None:
        """Profile the calling thread from now on (a worker pool's ``initializer``)."""
        profile = cProfile.Profile(time.thread_time)
        with self._lock:
            self._profiles.append(profile)
        profile.enable()

    def dump(self, path: Path) -> None:
        """Merge every thread's profile into ``path`` (pstats) and ``path.txt`` (a summary)."""
        with self._lock:
            profiles = list(self._profiles)
        merged: pstats.Stats | None = None
        for profile in profiles:
            profile.create_stats()
            if not getattr(profile, "stats", None):
                continue
            merged = pstats.Stats(profile) if merged is None else merged.add(profile)
        if merged is None:
            return
        path.parent.mkdir(parents=True, exist_ok=True)
        merged.dump_stats(path)
        text = io.StringIO()
        merged.stream = text
        print(f"{len(profiles)} threads, CPU seconds (time.thread_time)", file=text)
        merged.sort_stats("cumulative").print_stats(TOP)
        merged.sort_stats("tottime").print_stats(TOP)
        Path(f"{path}.txt").write_text(text.getvalue())
