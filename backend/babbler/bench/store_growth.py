"""``babbler bench store --growth``: how many bytes a robot's log takes per hour of teaching.

Runs one robot under a synthetic teacher (``stage1``: every utterance judged, so every tick
has a reward — the most a log keeps) on a virtual clock at 1 s ticks for ``minutes`` simulated
minutes, checkpointing as the live server does, and measures the database's bytes in use
before and after: SQLite's used pages (``page_count - freelist_count``, so freed pages that new
rows reuse do not count twice), PostgreSQL's ``pg_total_relation_size`` of every table (heap,
indexes and TOAST). The goal of the security review is at most 1 MB per robot-hour.
"""

from __future__ import annotations

import time
from typing import Any

from sqlalchemy import create_engine, text

from babbler.store.opening import open_store

__all__ = ["GOAL_BYTES_PER_HOUR", "measure_growth"]

GOAL_BYTES_PER_HOUR = 1_000_000
_SQL_BYTES = {
    "sqlite": "SELECT (SELECT page_count FROM pragma_page_count()) - (SELECT freelist_count FROM "
              "pragma_freelist_count())",
    "postgresql": "SELECT COALESCE(SUM(pg_total_relation_size(relid)), 0) FROM pg_stat_user_tables",
}
_SQL_PAGE = "SELECT page_size FROM pragma_page_size()"


def _bytes_in_use(url: str) -> int:
    """The database's bytes in use, read over a connection of its own (committed state only)."""
    engine = create_engine(url if "://" in url else f"sqlite:///{url}")
    try:
        with engine.connect() as connection:
            dialect = engine.dialect.name
            used = int(connection.execute(text(_SQL_BYTES[dialect])).scalar_one())
            if dialect == "sqlite":
                used *= int(connection.execute(text(_SQL_PAGE)).scalar_one())
            return used
    finally:
        engine.dispose()


def measure_growth(url: str, minutes: float, checkpoint_every: int = 25, teacher: str = "stage1") -> dict[str, Any]:
    """Teach a new robot for ``minutes`` simulated minutes at 1 s ticks; its log's growth.

    Returns:
        ticks, rewards, sessions and checkpoints kept, bytes before and after, bytes per tick and
        per robot-hour, the goal and whether it is met, and the wall seconds the run took.
    """
    from babbler.brain.training import TrainingRequest, open_session

    ticks = max(1, round(minutes * 60))
    with open_store(url, durability="rewards") as store:
        request = TrainingRequest(teacher=teacher, tick_seconds=1.0, max_ticks=ticks, seed=0, name="growth")
        session = open_session(request, store)
        session.checkpoint_every = checkpoint_every
        robot = session.robot_id
        before, start = _bytes_in_use(url), time.perf_counter()
        while session.brain.tick_count < ticks:
            session.step()
        session.checkpoint()
        store.make_durable()
        after = _bytes_in_use(url)
        rewards = sum(1 for event in store.events_after(robot, 0) if type(event).__name__ == "RewardRow")
        sessions = len(store.list_sessions(robot))
    per_tick = (after - before) / ticks
    per_hour = per_tick * 3600.0
    return {"db": url.split("@")[-1].split("://")[0], "minutes": minutes, "ticks": ticks, "rewards": rewards,
            "sessions": sessions, "bytes_before": before, "bytes_after": after, "bytes_per_tick": round(per_tick, 1),
            "bytes_per_robot_hour": round(per_hour), "goal_bytes_per_robot_hour": GOAL_BYTES_PER_HOUR,
            "goal_met": per_hour <= GOAL_BYTES_PER_HOUR, "seconds": round(time.perf_counter() - start, 1)}
