"""The two databases behind the store: what differs between SQLite and PostgreSQL, and nothing else.

Both run SQLAlchemy Core connections in autocommit mode; the store opens its own write
transactions (:meth:`Backend.begin`), so a read is one statement with its own snapshot and a
write is one explicit transaction. What a backend decides:

- **connections.** SQLite: one connection shared by the process, serialised by a lock (a read
  on a connection another thread is writing through would see its uncommitted rows).
  PostgreSQL: a pool, one connection per concurrent caller, no lock in the process; the
  database's row locks serialise two writers of one robot.
- **durability** (``"full"`` or ``"rewards"``, see :mod:`babbler.store.wal_sync`). SQLite:
  ``synchronous=FULL``, or ``NORMAL`` plus :class:`~babbler.store.wal_sync.WalSync` for
  :meth:`Backend.make_durable`. PostgreSQL: ``synchronous_commit`` on, or off for the
  store's connections with :meth:`Backend.make_durable` committing one synchronous
  transaction, which waits until the WAL is flushed up to it, so every commit before it is
  on the disk too (PostgreSQL batches concurrent flushes itself).
- **which robots this process serves** (:meth:`Backend.claim`). PostgreSQL: a session
  advisory lock per robot, all held on one dedicated connection, so a second instance on the
  same database is refused the robot until this one releases it or dies (its connection
  closes and the server drops its locks). SQLite: a set in the process (one file is served by
  one process).
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import AbstractContextManager, contextmanager
from pathlib import Path

from sqlalchemy import Connection, Engine, create_engine, event, text
from sqlalchemy.engine import make_url
from sqlalchemy.exc import DBAPIError
from sqlalchemy.pool import StaticPool

from babbler.errors import InvalidInput
from babbler.store.errors import StoreError
from babbler.store.wal_sync import WalSync

DURABILITY_MODES = ("full", "rewards")
BUSY_TIMEOUT_MS = 5000
POOL_SIZE = 8
POOL_RECYCLE_S = 600  # a pooled PostgreSQL connection is replaced after this many seconds (no ping per checkout)
MIGRATION_LOCK = 0x6261_6262  # advisory lock key of a PostgreSQL migration ("babb")
ROBOT_LOCK_SPACE = 0x726F  # first key of a robot's advisory lock (the second is its id)


class Backend:
    """What the store needs from a database (see the module docstring); subclasses fill it in."""

    engine: Engine
    where: str  # the database as people name it: a path, or a URL without its password
    mark = "?"  # the driver's parameter placeholder
    one_statement_writes = False  # a tick or reward as one statement (database.py) when round trips cost

    def connection(self) -> AbstractContextManager[Connection]:
        """A connection for one call (held by this thread until the ``with`` ends)."""
        raise NotImplementedError

    def begin(self, connection: Connection) -> None:
        """Start a write transaction on ``connection``."""
        connection.exec_driver_sql("BEGIN")

    def begin_migration(self, connection: Connection) -> None:
        """Start the migration transaction, after which no other process migrates until it ends."""
        self.begin(connection)

    def integrity_check(self, connection: Connection) -> str:
        """``"ok"`` for a healthy database, else what is wrong."""
        raise NotImplementedError

    def make_durable(self) -> None:
        """Return once everything committed before the call is on the disk (blocking)."""

    def claim(self, robot_id: int) -> bool:
        """Take the right to serve ``robot_id`` live; False when another process holds it."""
        raise NotImplementedError

    def release(self, robot_id: int) -> None:
        """Give up :meth:`claim` (nothing happens when it was not held)."""
        raise NotImplementedError

    def close(self) -> None:
        self.engine.dispose()


class SqliteBackend(Backend):
    """One SQLite file in WAL mode (its parent directories are created).

    Args:
        path: the database file.
        durability: ``"full"`` (each commit waits for the disk) or ``"rewards"`` (see the module docstring).

    Raises:
        StoreError: the file cannot be opened or switched to WAL mode.
    """

    def __init__(self, path: str | Path, durability: str) -> None:
        self.path = Path(path)
        self.where = str(self.path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        synchronous = "FULL" if durability == "full" else "NORMAL"
        self.engine = create_engine(
            f"sqlite:///{self.path}", poolclass=StaticPool, isolation_level="AUTOCOMMIT",
            connect_args={"check_same_thread": False, "timeout": BUSY_TIMEOUT_MS / 1000},
        )
        event.listen(self.engine, "connect", lambda dbapi, _: _sqlite_pragmas(dbapi, synchronous))
        self.wal = WalSync(self.path, enabled=durability == "rewards")
        self._lock = threading.RLock()
        self._claimed: set[int] = set()
        try:
            self._shared = self.engine.connect()
        except DBAPIError as error:
            self.engine.dispose()
            raise StoreError(f"{self.path} is not a usable Babbler database: {error.orig}") from None

    @contextmanager
    def connection(self) -> Iterator[Connection]:
        with self._lock:
            yield self._shared

    def begin(self, connection: Connection) -> None:
        connection.exec_driver_sql("BEGIN IMMEDIATE")  # take the write lock first: no upgrade deadlock

    def integrity_check(self, connection: Connection) -> str:
        return "\n".join(row[0] for row in connection.exec_driver_sql("PRAGMA integrity_check"))

    def make_durable(self) -> None:
        self.wal.sync()

    def claim(self, robot_id: int) -> bool:
        with self._lock:
            if robot_id in self._claimed:
                return False
            self._claimed.add(robot_id)
            return True

    def release(self, robot_id: int) -> None:
        with self._lock:
            self._claimed.discard(robot_id)

    def close(self) -> None:
        with self._lock:
            self._shared.close()
            self.engine.dispose()
            self.wal.close()


def _sqlite_pragmas(dbapi_connection, synchronous: str) -> None:
    cursor = dbapi_connection.cursor()
    try:
        cursor.execute(f"PRAGMA busy_timeout = {BUSY_TIMEOUT_MS}")
        (mode,) = cursor.execute("PRAGMA journal_mode = WAL").fetchone()
        if mode.lower() != "wal":
            raise StoreError(f"cannot switch the database to WAL mode (got {mode!r})")
        cursor.execute(f"PRAGMA synchronous = {synchronous}")
        cursor.execute("PRAGMA foreign_keys = ON")
    finally:
        cursor.close()


class PostgresBackend(Backend):
    """A PostgreSQL database reached through psycopg 3.

    Args:
        url: ``postgresql://user:password@host:port/database`` (``postgresql+psycopg://`` too).
        durability: ``"full"`` or ``"rewards"`` (see the module docstring).
        pool_size: connections kept open for concurrent callers.
    """

    mark = "%s"
    one_statement_writes = True

    def __init__(self, url: str, durability: str, pool_size: int = POOL_SIZE) -> None:
        parsed = make_url(url).set(drivername="postgresql+psycopg")
        self.where = parsed.render_as_string(hide_password=True)
        options = "-c synchronous_commit=off" if durability == "rewards" else ""
        self.durable_commits = durability == "rewards"
        self.engine = create_engine(
            parsed, isolation_level="AUTOCOMMIT", pool_size=pool_size, max_overflow=pool_size,
            pool_recycle=POOL_RECYCLE_S, connect_args={"options": options} if options else {},
        )
        self._claims_lock = threading.Lock()
        self._claims: Connection | None = None
        self._claimed: set[int] = set()

    @contextmanager
    def connection(self) -> Iterator[Connection]:
        with self.engine.connect() as connection:
            yield connection

    def begin_migration(self, connection: Connection) -> None:
        self.begin(connection)
        connection.execute(text("SELECT pg_advisory_xact_lock(:key)"), {"key": MIGRATION_LOCK})

    def integrity_check(self, connection: Connection) -> str:
        # PostgreSQL checks its own pages as it reads them; what is left to check is that it answers.
        return "ok" if connection.exec_driver_sql("SELECT 1").scalar_one() == 1 else "no answer"

    def make_durable(self) -> None:
        if not self.durable_commits:
            return  # every commit already waited for the disk
        with self.engine.connect() as connection:
            connection.exec_driver_sql("BEGIN")
            connection.exec_driver_sql("SET LOCAL synchronous_commit = on")
            connection.exec_driver_sql("SELECT pg_current_xact_id()")  # a transaction id, so a commit record
            connection.exec_driver_sql("COMMIT")

    def claim(self, robot_id: int) -> bool:
        with self._claims_lock:
            if robot_id in self._claimed:
                return False
            if self._claims is None or self._claims.closed:
                self._claims = self.engine.connect()
            taken = self._claims.execute(
                text("SELECT pg_try_advisory_lock(:space, :robot)"), {"space": ROBOT_LOCK_SPACE, "robot": robot_id}
            ).scalar_one()
            if taken:
                self._claimed.add(robot_id)
            return bool(taken)

    def release(self, robot_id: int) -> None:
        with self._claims_lock:
            if robot_id not in self._claimed or self._claims is None:
                return
            self._claimed.discard(robot_id)
            self._claims.execute(
                text("SELECT pg_advisory_unlock(:space, :robot)"), {"space": ROBOT_LOCK_SPACE, "robot": robot_id}
            )

    def close(self) -> None:
        with self._claims_lock:
            if self._claims is not None:
                try:
                    self._claims.exec_driver_sql("SELECT pg_advisory_unlock_all()")  # at once, not when the
                finally:  # server notices the closed connection (which drops them too, after a crash)
                    self._claims.invalidate()
                    self._claims = None
            self._claimed.clear()
        self.engine.dispose()


def backend_for(url: str | Path, durability: str) -> Backend:
    """The backend of ``url``: ``sqlite:///path``, ``postgresql://…``, or a plain path (SQLite).

    Raises:
        ValueError: an unknown durability mode or URL scheme.
    """
    if durability not in DURABILITY_MODES:
        raise InvalidInput(f"durability must be one of {DURABILITY_MODES}, got {durability!r}")
    if isinstance(url, Path) or "://" not in url:
        return SqliteBackend(url, durability)
    scheme = url.split("://", 1)[0]
    if scheme == "sqlite":
        return SqliteBackend(url.removeprefix("sqlite:///"), durability)
    if scheme in ("postgresql", "postgresql+psycopg", "postgres"):
        return PostgresBackend(url.replace("postgres://", "postgresql://", 1), durability)
    raise InvalidInput(f"unknown database URL scheme {scheme!r}: use sqlite:///path or postgresql://…")
