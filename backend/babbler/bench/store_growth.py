"""``babbler bench store --growth``: how many bytes a robot's log takes per hour of teaching.

Runs one robot under a synthetic teacher (``stage1``: every utterance judged, so every tick
has a reward — the most a log keeps) on a virtual clock at 1 s ticks for ``minutes`` simulated
minutes, checkpointing as the live server does, and measures the database's bytes in use
before and after: SQLite's used pages (``page_count - freelist_count``, so freed pages that new
rows reuse do not count twice), PostgreSQL's ``pg_total_relation_size`` of every table (heap,
indexes and TOAST). The goal of the security review is at most 1 MB per robot-hour.

The bytes are also split by table (a table with its indexes). Checkpoints (the newest three
brains) and ``tick_contexts`` (the contexts a kept checkpoint may replay) are bounded per robot:
they are replaced, not added to, as teaching goes on. The rest — ticks, rewards, sessions — is
the log, which grows with every tick; ``log_bytes_per_robot_hour`` is its growth alone, what an
hour adds to a robot that has been taught for long.

On PostgreSQL a deleted row's space is reused only once ``VACUUM`` has run; a served database
has autovacuum do it about once a minute (``autovacuum_naptime``), but a simulated half hour
takes seconds, so the bench runs ``VACUUM`` itself once per simulated minute.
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
_SQL_BY_TABLE = {
    "sqlite": "SELECT m.tbl_name, SUM(d.pgsize) FROM dbstat d JOIN sqlite_schema m ON m.name = d.name"
              " GROUP BY m.tbl_name",
    "postgresql": "SELECT relname, pg_total_relation_size(relid) FROM pg_stat_user_tables",
}
BOUNDED_TABLES = ("checkpoints", "tick_contexts")
"""Tables whose size per robot does not grow with teaching time (see the module's docstring)."""


def _bytes_in_use(url: str) -> tuple[int, dict[str, int]]:
    """The database's bytes in use, and by table, read over a connection of its own (committed state only)."""
    engine = create_engine(url if "://" in url else f"sqlite:///{url}")
    try:
        with engine.connect() as connection:
            dialect = engine.dialect.name
            used = int(connection.execute(text(_SQL_BYTES[dialect])).scalar_one())
            if dialect == "sqlite":
                used *= int(connection.execute(text(_SQL_PAGE)).scalar_one())
            tables = {str(name): int(size) for name, size in connection.execute(text(_SQL_BY_TABLE[dialect]))}
            return used, tables
    finally:
        engine.dispose()


_VACUUM_TICKS = 60  # one simulated minute at 1 s ticks


def _vacuum(url: str) -> None:
    """``VACUUM`` a PostgreSQL database, as its autovacuum would (nothing for SQLite, which reuses freed pages)."""
    if not url.startswith("postgresql"):
        return
    engine = create_engine(url, isolation_level="AUTOCOMMIT")
    try:
        with engine.connect() as connection:
            connection.execute(text("VACUUM"))
    finally:
        engine.dispose()


def measure_growth(url: str, minutes: float, checkpoint_every: int = 25, teacher: str = "stage1") -> dict[str, Any]:
    """Teach a new robot for ``minutes`` simulated minutes at 1 s ticks; its log's growth.

    Returns:
        ticks, rewards, sessions and checkpoints kept, bytes before and after, bytes per tick and
        per robot-hour, the goal and whether it is met, the bytes each table grew by, the log's
        growth alone per robot-hour and whether that meets the goal, and the wall seconds the run took.
    """
    from babbler.brain.training import TrainingRequest, open_session

    ticks = max(1, round(minutes * 60))
    with open_store(url, durability="rewards") as store:
        request = TrainingRequest(teacher=teacher, tick_seconds=1.0, max_ticks=ticks, seed=0, name="growth")
        session = open_session(request, store)
        session.checkpoint_every = checkpoint_every
        robot = session.robot_id
        (before, tables_before), start = _bytes_in_use(url), time.perf_counter()
        while session.brain.tick_count < ticks:
            session.step()
            if session.brain.tick_count % _VACUUM_TICKS == 0:
                _vacuum(url)
        session.checkpoint()
        store.make_durable()
        after, tables_after = _bytes_in_use(url)
        rewards = sum(1 for event in store.events_after(robot, 0) if type(event).__name__ == "RewardRow")
        sessions = len(store.list_sessions(robot))
    per_tick = (after - before) / ticks
    per_hour = per_tick * 3600.0
    grown = {name: size - tables_before.get(name, 0) for name, size in sorted(tables_after.items())}
    log_per_hour = sum(size for name, size in grown.items() if name not in BOUNDED_TABLES) / ticks * 3600.0
    return {"db": url.split("@")[-1].split("://")[0], "minutes": minutes, "ticks": ticks, "rewards": rewards,
            "sessions": sessions, "bytes_before": before, "bytes_after": after, "bytes_per_tick": round(per_tick, 1),
            "bytes_per_robot_hour": round(per_hour), "goal_bytes_per_robot_hour": GOAL_BYTES_PER_HOUR,
            "goal_met": per_hour <= GOAL_BYTES_PER_HOUR, "bytes_grown_by_table": grown,
            "log_bytes_per_robot_hour": round(log_per_hour), "log_goal_met": log_per_hour <= GOAL_BYTES_PER_HOUR,
            "seconds": round(time.perf_counter() - start, 1)}
