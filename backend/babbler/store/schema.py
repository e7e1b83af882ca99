"""The database schema as an ordered list of migrations, and the code that applies them.

The tables are SQLAlchemy Core :class:`~sqlalchemy.Table` objects, so one definition gives
the DDL of both SQLite and PostgreSQL (64-bit ids, ``BLOB``/``BYTEA``, the partial unique
index of undos). A migration step is either an SQL statement or a function of an Alembic
:class:`~alembic.operations.Operations` bound to the open transaction (``op.add_column``,
``op.create_index``, …), which writes the dialect's own DDL.

A database records which migrations it has seen in ``schema_version`` (one row per
version; SQLite files written before the store had a seam use the same table, so they open
as they are). Opening a database applies the missing ones, in order, in a single
transaction: either the database reaches the newest version or it stays as it was (DDL is
transactional in both SQLite and PostgreSQL). A database at a version newer than this build
knows is refused (:class:`SchemaVersionError`) rather than written to by code that does not
understand it. Two processes opening one database at once migrate it once: the transaction
takes the database's write lock (SQLite) or an advisory lock (PostgreSQL) first.

To change the schema, append a :class:`Migration` with the next version number; never
edit one that has shipped (:data:`V1` included: it is what version 1 *was*).

Every learner-visible event of a robot (a tick, a reward, the undoing of a reward) takes
the next value of the robot's ``last_seq`` counter, stored in the event's ``seq`` column.
A checkpoint stores the counter's value when it was taken, so the events to replay after
it are exactly those with a larger ``seq``, in ``seq`` order.

From version 2, a tick's context (the 725 float32 of its ear and mouth, 2.9 KB, read only to
replay the tick) is a row of ``tick_contexts``, deleted once the tick is at or before every
kept checkpoint: no resume reads it again (the checkpoint holds what the brain learned from
it). Everything else of the tick stays (its action, HL values, target, distance, rewards).
A table of its own, so that deleting contexts frees whole pages that new ticks reuse.

From version 3, a tick row is compact: its action is 10 float32 (40 bytes, was 10 float64), its
HL values are not stored (they are a fixed linear map of the action, computed on reading:
:func:`babbler.store.records.hl_of`), and the index of ticks by session is gone (a session's
history is read through the robot's tick index, filtered by session).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from alembic.operations import Operations
from alembic.runtime.migration import MigrationContext
from sqlalchemy import (
    BigInteger,
    CheckConstraint,
    Column,
    Connection,
    Float,
    ForeignKey,
    Index,
    Integer,
    LargeBinary,
    MetaData,
    Table,
    Text,
    UniqueConstraint,
    inspect,
    text,
)
from sqlalchemy.exc import SQLAlchemyError

from babbler.errors import InvalidInput
from babbler.store.errors import SchemaVersionError, StoreError

Step = str | Callable[[Operations], None]


@dataclass(frozen=True)
class Migration:
    """One step of the schema.

    Attributes:
        version: the schema version the database has after this step (1, 2, …).
        statements: run in order inside the migration transaction; each is an SQL statement
            (text both dialects accept) or a function given an Alembic ``Operations``.
    """

    version: int
    statements: tuple[Step, ...]


# 64-bit ids: BIGSERIAL on PostgreSQL, INTEGER PRIMARY KEY AUTOINCREMENT (the rowid) on SQLite.
_ID = BigInteger().with_variant(Integer, "sqlite")

V1 = MetaData()
"""The tables of schema version 1 (frozen: later versions change them through migrations)."""

Table(
    "robots", V1,
    Column("id", _ID, primary_key=True),
    Column("name", Text, nullable=False),
    Column("learner", Text, nullable=False),
    Column("voice", Text, nullable=False),
    Column("config", Text, nullable=False),  # JSON object
    Column("created_at", Float, nullable=False),  # unix seconds
    Column("ticks", BigInteger, nullable=False, server_default="0"),  # ticks lived, as last reported
    Column("contexts", BigInteger, nullable=False, server_default="0"),  # contexts known, as last reported
    Column("last_seq", BigInteger, nullable=False, server_default="0"),  # newest event sequence number
    Column("token_hash", Text),  # secret: hash of the robot's access token, if any
    sqlite_autoincrement=True,
)
Table(
    "sessions", V1,
    Column("id", _ID, primary_key=True),
    Column("robot_id", BigInteger, ForeignKey("robots.id", ondelete="CASCADE"), nullable=False),
    Column("teacher", Text, nullable=False),
    Column("config", Text, nullable=False),  # JSON object
    Column("started_at", Float, nullable=False),  # unix seconds
    Column("ended_at", Float),  # unix seconds; NULL while running
    Index("sessions_by_robot", "robot_id"),
    sqlite_autoincrement=True,
)
Table(
    "utterances", V1,
    Column("id", _ID, primary_key=True),
    Column("session_id", BigInteger, ForeignKey("sessions.id", ondelete="CASCADE"), nullable=False),
    Column("robot_id", BigInteger, ForeignKey("robots.id", ondelete="CASCADE"), nullable=False),
    Column("tick", BigInteger, nullable=False),
    Column("seq", BigInteger, nullable=False),
    Column("context_id", BigInteger),
    Column("is_new_context", Integer, CheckConstraint("is_new_context IN (0, 1)"), nullable=False),
    Column("context", LargeBinary, nullable=False),  # 725 little-endian float32
    Column("action", LargeBinary),  # 10 little-endian float64 in [0, 1]; NULL = silence
    Column("hl", Text),  # JSON object of the 10 HL values (physical units)
    Column("teacher", Text, nullable=False),
    Column("target", Text),  # vowel the teacher wanted, when known
    Column("distance", Float),  # distance to the target, when known
    Column("created_at", Float, nullable=False),  # seconds
    UniqueConstraint("robot_id", "tick"),
    UniqueConstraint("robot_id", "seq"),
    Index("utterances_by_session", "session_id", "tick"),
    sqlite_autoincrement=True,
)
_UNDONE = text("undo_seq IS NOT NULL")
Table(
    "rewards", V1,
    Column("id", _ID, primary_key=True),
    Column("robot_id", BigInteger, ForeignKey("robots.id", ondelete="CASCADE"), nullable=False),
    Column("utterance_id", BigInteger, ForeignKey("utterances.id", ondelete="CASCADE")),  # NULL: unknown
    Column("raw_utterance_id", BigInteger, nullable=False),  # the id the reward named, as received
    Column("seq", BigInteger, nullable=False),
    Column("label", Text, CheckConstraint("label IN ('good', 'none', 'bad')"), nullable=False),
    Column("source", Text, nullable=False),
    Column("received_at", Float, nullable=False),  # seconds
    Column("applied", Integer, CheckConstraint("applied IN (0, 1)"), nullable=False),
    Column("note", Text),  # why not applied: "duplicate", "late", …
    Column("undone_at", Float),  # seconds; NULL unless undone
    Column("undo_seq", BigInteger),  # event sequence number of the undo
    UniqueConstraint("robot_id", "seq"),
    Index("rewards_by_utterance", "utterance_id", "id"),
    Index("rewards_by_undo", "robot_id", "undo_seq", unique=True, sqlite_where=_UNDONE, postgresql_where=_UNDONE),
    sqlite_autoincrement=True,
)
Table(
    "checkpoints", V1,
    Column("id", _ID, primary_key=True),
    Column("robot_id", BigInteger, ForeignKey("robots.id", ondelete="CASCADE"), nullable=False),
    Column("tick", BigInteger, nullable=False),  # the caller's tick counter when saved
    Column("seq", BigInteger, nullable=False),  # robots.last_seq when saved
    Column("created_at", Float, nullable=False),  # unix seconds
    Column("brain", LargeBinary, nullable=False),  # a Babbler safe file, kind "brain"
    Index("checkpoints_by_robot", "robot_id", "id"),
    sqlite_autoincrement=True,
)


def _create_v1(op: Operations) -> None:
    V1.create_all(op.get_bind())


def _contexts_apart(op: Operations) -> None:
    """Version 2: ticks' contexts move to ``tick_contexts``; those no kept checkpoint replays are dropped."""
    op.create_table(
        "tick_contexts",
        Column("utterance_id", BigInteger, ForeignKey("utterances.id", ondelete="CASCADE"), primary_key=True,
               autoincrement=False),
        Column("robot_id", BigInteger, ForeignKey("robots.id", ondelete="CASCADE"), nullable=False),
        Column("seq", BigInteger, nullable=False),  # the tick's seq, to drop a robot's old ones by range
        Column("context", LargeBinary, nullable=False),  # 725 little-endian float32
    )
    op.create_index("tick_contexts_by_seq", "tick_contexts", ["robot_id", "seq"])
    op.execute(
        "INSERT INTO tick_contexts (utterance_id, robot_id, seq, context) SELECT u.id, u.robot_id, u.seq, u.context"
        " FROM utterances u WHERE u.seq > COALESCE((SELECT MIN(c.seq) FROM checkpoints c"
        " WHERE c.robot_id = u.robot_id), -1)"
    )
    # Both dialects drop a plain column in place (SQLite >= 3.35): no table copy, no cascade.
    op.execute("ALTER TABLE utterances DROP COLUMN context")


_REWRITE_PAGE = 512  # actions rewritten per statement by the version-3 migration


def _compact_ticks(op: Operations) -> None:
    """Version 3: actions as float32, no stored HL values, no index of ticks by session."""
    connection = op.get_bind()
    last = 0
    while True:
        rows = connection.execute(
            text("SELECT id, action FROM utterances WHERE id > :last AND action IS NOT NULL ORDER BY id LIMIT :n"),
            {"last": last, "n": _REWRITE_PAGE},
        ).all()
        if not rows:
            break
        rewritten = [{"id": row[0], "action": np.frombuffer(row[1], "<f8").astype("<f4").tobytes()}
                     for row in rows if len(row[1]) == 80]  # 10 float64, as versions 1 and 2 wrote them
        if rewritten:
            connection.execute(text("UPDATE utterances SET action = :action WHERE id = :id"), rewritten)
        last = rows[-1][0]
    op.drop_index("utterances_by_session", table_name="utterances")
    op.execute("ALTER TABLE utterances DROP COLUMN hl")


MIGRATIONS: tuple[Migration, ...] = (Migration(version=1, statements=(_create_v1,)),
                                     Migration(version=2, statements=(_contexts_apart,)),
                                     Migration(version=3, statements=(_compact_ticks,)))
LATEST_VERSION = MIGRATIONS[-1].version

_VERSIONS = Table(
    "schema_version", MetaData(),
    Column("version", Integer, primary_key=True, autoincrement=False),
    Column("applied_at", Float, nullable=False),
)


def current_version(connection: Connection) -> int:
    """The schema version of the database (0 for a database that has none yet)."""
    if not inspect(connection).has_table("schema_version"):
        return 0
    version = connection.execute(text("SELECT COALESCE(MAX(version), 0) FROM schema_version")).scalar_one()
    return int(version)


def migrate(connection: Connection, migrations: Sequence[Migration] = MIGRATIONS) -> int:
    """Bring the database up to the last of ``migrations``; the caller holds the transaction.

    Args:
        connection: an open connection inside a write transaction that also keeps other
            processes from migrating (``BEGIN IMMEDIATE`` on SQLite, an advisory lock on
            PostgreSQL); the caller commits, or rolls back on any exception.
        migrations: versions 1, 2, … in order (tests pass their own list).

    Returns:
        The schema version of the database afterwards.

    Raises:
        SchemaVersionError: the database is newer than the last migration.
        StoreError: a migration failed (the caller's rollback leaves the database at its version).
    """
    check_sequence(migrations)
    latest = migrations[-1].version
    _VERSIONS.create(connection, checkfirst=True)
    version = current_version(connection)
    if version > latest:
        raise SchemaVersionError(
            f"the database has schema version {version}, newer than this build of babbler knows "
            f"({latest}); upgrade babbler to open it"
        )
    op = Operations(MigrationContext.configure(connection=connection))
    for migration in migrations:
        if migration.version <= version:
            continue
        try:
            for step in migration.statements:
                if isinstance(step, str):
                    connection.exec_driver_sql(step)
                else:
                    step(op)
        except SQLAlchemyError as error:
            reason = getattr(error, "orig", None) or error
            raise StoreError(f"schema migration to version {migration.version} failed: {reason}") from error
        connection.execute(_VERSIONS.insert().values(version=migration.version, applied_at=time.time()))
    return latest


def check_sequence(migrations: Sequence[Migration]) -> None:
    """Raise ValueError unless the versions are 1, 2, … in order."""
    versions = [migration.version for migration in migrations]
    if versions != list(range(1, len(versions) + 1)):
        raise InvalidInput(f"migration versions must be 1, 2, … in order, got {versions}")
