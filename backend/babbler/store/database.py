"""The durable memory: robots, sessions, every tick and reward, and brain checkpoints, in SQL.

:class:`SqlStore` is the one implementation of the :class:`~babbler.store.port.Store`
protocol, on SQLAlchemy Core; what differs between SQLite and PostgreSQL is in
:mod:`babbler.store.backends`. Open one with :func:`babbler.store.open_store`.

Durability. Each :meth:`SqlStore.record_tick`, :meth:`SqlStore.record_reward` and
:meth:`SqlStore.undo_reward` is one transaction, committed before the method returns. With
``durability="full"`` the commit also waits for the disk; with ``"rewards"`` it need not,
and :meth:`SqlStore.make_durable` waits until every commit made so far is on the disk (the
server calls it before acknowledging a reward). A killed process (``kill -9``) loses only
the transaction in flight either way: a committed transaction is in SQLite's WAL file or
PostgreSQL's WAL, and the next open replays it.

Resuming a robot: take :meth:`SqlStore.latest_checkpoint`, rebuild the brain from its tree,
then feed it :meth:`SqlStore.events_after` the checkpoint's ``seq``: every tick, reward and
undo logged after the checkpoint, in the order they happened (a reward that arrived
after the checkpoint for an utterance before it is in there too).

Threads. Call a store from as many threads (or an asyncio app's executor) as you like. On
SQLite the calls are serialised on one connection; on PostgreSQL each runs on a pooled
connection of its own. Several processes may open one database: SQLite's locking and
``busy_timeout``, or PostgreSQL's row locks, arbitrate; :meth:`SqlStore.claim_robot` says
which process serves a live robot.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
from sqlalchemy import Connection, CursorResult, RowMapping
from sqlalchemy.exc import DBAPIError, IntegrityError, SQLAlchemyError

from babbler import serialization
from babbler.errors import InvalidInput, WrongType
from babbler.store import brain_file
from babbler.store.backends import Backend
from babbler.store.errors import BrainFileError, NotFoundError, StoreError
from babbler.store.history import history_csv
from babbler.store.port import LogEvent
from babbler.store.records import (
    Checkpoint,
    RewardRow,
    RewardTally,
    RewardUndo,
    Robot,
    Session,
    TickRecord,
    TickRow,
    check_count,
    check_finite,
    check_int,
    check_label,
    check_text,
    check_tick_record,
    decode_action,
    decode_context,
    encode_action,
    encode_context,
    encode_json,
    hl_of,
)
from babbler.store.schema import MIGRATIONS, Migration, migrate

CHECKPOINTS_KEPT = 3

# A tick and a reward as one statement, where a round trip costs more than a statement (PostgreSQL:
# five round trips were most of a tick's database time). The event takes the robot's next sequence
# number only if the session is the robot's and running (a tick) or the utterance is known (a reward);
# otherwise the number is NULL, the NOT NULL constraint refuses the row and the whole statement, and
# the step-by-step transaction runs to raise the precise error (as it does for a tick already logged).
_TICK_AT_ONCE = (
    "WITH n AS (UPDATE robots SET last_seq = last_seq + 1 WHERE id = ? AND EXISTS (SELECT 1 FROM sessions"
    " WHERE id = ? AND robot_id = ? AND ended_at IS NULL) RETURNING last_seq)"
    ", u AS (INSERT INTO utterances (session_id, robot_id, tick, context_id, is_new_context, action, teacher,"
    " target, distance, created_at, seq) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, (SELECT last_seq FROM n))"
    " RETURNING id, robot_id, seq)"
    " INSERT INTO tick_contexts (utterance_id, robot_id, seq, context) SELECT id, robot_id, seq, ? FROM u"
    " RETURNING utterance_id AS id"
)
_TICK_ROWS = "SELECT u.*, c.context FROM utterances u LEFT JOIN tick_contexts c ON c.utterance_id = u.id"
_REWARD_AT_ONCE = {
    named: "WITH n AS (UPDATE robots SET last_seq = last_seq + 1 WHERE id = (SELECT robot_id FROM utterances"
    f" WHERE id = ?){' AND id = ?' if named else ''} RETURNING id, last_seq)"
    " INSERT INTO rewards (robot_id, utterance_id, raw_utterance_id, seq, label, source, received_at, applied, note)"
    " VALUES ((SELECT id FROM n), (SELECT ? FROM n), ?, (SELECT last_seq FROM n), ?, ?, ?, ?, ?) RETURNING id"
    for named in (False, True)
}
_PAGE = 256  # rows fetched per query while iterating, so no connection is held across a yield



class SqlStore:
    """A Babbler database behind a :class:`~babbler.store.backends.Backend` (use :func:`~babbler.store.open_store`).

    Args:
        backend: the database (it is closed with the store, also when opening fails).
        migrations: the schema migrations to apply (tests inject their own).

    Raises:
        StoreError: the database is not usable, or a migration failed.
        SchemaVersionError: the database is newer than this build knows.
    """

    def __init__(self, backend: Backend, migrations: Sequence[Migration] = MIGRATIONS) -> None:
        self._backend = backend
        self.where = backend.where
        self.path: Path | None = getattr(backend, "path", None)
        try:
            with backend.connection() as connection:
                backend.begin_migration(connection)
                try:
                    self.schema_version = migrate(connection, migrations)
                    connection.exec_driver_sql("COMMIT")
                except BaseException:
                    _rollback(connection)
                    raise
        except DBAPIError as error:
            backend.close()
            raise StoreError(f"{self.where} is not a usable Babbler database: {error.orig}") from None
        except BaseException:
            backend.close()
            raise

    # ------------------------------------------------------------ lifecycle
    def close(self) -> None:
        """Close the database (idempotent)."""
        self._backend.close()

    def __enter__(self) -> SqlStore:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def integrity_check(self) -> str:
        """``"ok"`` for a healthy database (SQLite: ``PRAGMA integrity_check``; PostgreSQL: it answers)."""
        with self._backend.connection() as connection:
            return self._backend.integrity_check(connection)

    def make_durable(self) -> None:
        """Return once everything committed so far is on the disk (blocking: call it from a worker thread).

        Raises:
            OSError: the disk sync failed (do not acknowledge what was committed).
        """
        self._backend.make_durable()

    def claim_robot(self, robot_id: int) -> bool:
        """Take the right to serve ``robot_id`` live from this process; False when another holds it.

        On PostgreSQL the claim is a session advisory lock: it lasts until :meth:`release_robot`,
        :meth:`close`, or the death of this process.
        """
        return self._backend.claim(robot_id)

    def release_robot(self, robot_id: int) -> None:
        """Give up :meth:`claim_robot` (nothing happens when it was not held)."""
        self._backend.release(robot_id)

    # --------------------------------------------------------------- robots
    def create_robot(self, name: str, learner: str, voice: str, config: dict[str, Any]) -> int:
        """Create a robot; returns its id. ``config`` is its brain configuration (plain JSON)."""
        for value, field_name in ((name, "name"), (learner, "learner"), (voice, "voice")):
            brain_file.check_name(value, field_name)
        config_json = _config_json(config)
        with self._transaction() as db:
            return _insert_robot(db, name, learner, voice, config_json, ticks=0, contexts=0)

    def get_robot(self, robot_id: int) -> Robot:
        """The robot ``robot_id``; raises :class:`NotFoundError`."""
        rows = self._read("SELECT * FROM robots WHERE id = ?", (robot_id,))
        if not rows:
            raise NotFoundError(f"robot {robot_id} does not exist")
        return _robot(rows[0])

    def list_robots(self) -> list[Robot]:
        """Every robot, oldest first."""
        return [_robot(row) for row in self._read("SELECT * FROM robots ORDER BY id")]

    def robot_names(self) -> list[str]:
        """Every robot's name, oldest first (no robot's configuration is read)."""
        return [str(row["name"]) for row in self._read("SELECT name FROM robots ORDER BY id")]

    def count_robots(self) -> int:
        """How many robots there are (no robot's row is read)."""
        return int(self._read("SELECT COUNT(*) AS n FROM robots")[0]["n"])

    def delete_robot(self, robot_id: int) -> None:
        """Delete a robot with its sessions, utterances, rewards and checkpoints; raises :class:`NotFoundError`."""
        with self._transaction() as db:
            if db.run("DELETE FROM robots WHERE id = ?", (robot_id,)).rowcount == 0:
                raise NotFoundError(f"robot {robot_id} does not exist")

    def update_robot_stats(self, robot_id: int, ticks: int, contexts: int) -> None:
        """Record how many ticks the robot has lived and how many contexts it knows."""
        check_count(ticks, "ticks")
        check_count(contexts, "contexts")
        with self._transaction() as db:
            updated = db.run(
                "UPDATE robots SET ticks = ?, contexts = ? WHERE id = ?", (int(ticks), int(contexts), robot_id)
            )
            if updated.rowcount == 0:
                raise NotFoundError(f"robot {robot_id} does not exist")

    # ------------------------------------------------------------- sessions
    def start_session(
        self, robot_id: int, teacher: str, config: dict[str, Any], *, started_at: float | None = None
    ) -> int:
        """Open a teaching session of ``robot_id`` with ``teacher``; returns its id.

        ``started_at`` is unix seconds (default: now); ``config`` is the session's settings (plain JSON).
        """
        check_text(teacher, "teacher")
        config_json = _config_json(config)
        started_at = time.time() if started_at is None else started_at
        check_finite(started_at, "started_at")
        with self._transaction() as db:
            _require_robot(db, robot_id)
            return db.new_id(
                "INSERT INTO sessions (robot_id, teacher, config, started_at) VALUES (?, ?, ?, ?)",
                (robot_id, teacher, config_json, float(started_at)),
            )

    def end_session(self, session_id: int, *, ended_at: float | None = None) -> None:
        """Mark a session ended at ``ended_at`` (unix seconds, default now); ending it again changes nothing."""
        ended_at = time.time() if ended_at is None else ended_at
        check_finite(ended_at, "ended_at")
        with self._transaction() as db:
            _require_session(db, session_id)
            db.run(
                "UPDATE sessions SET ended_at = ? WHERE id = ? AND ended_at IS NULL", (float(ended_at), session_id)
            )

    def list_sessions(self, robot_id: int) -> list[Session]:
        """The sessions of ``robot_id``, oldest first."""
        rows = self._read("SELECT * FROM sessions WHERE robot_id = ? ORDER BY id", (robot_id,))
        return [_session(row) for row in rows]

    # ---------------------------------------------------------------- ticks
    def record_tick(self, record: TickRecord) -> int:
        """Log one tick, committed before returning; returns the utterance id (a silent tick has one too).

        Raises:
            TypeError, ValueError: a field of ``record`` is invalid (the message names it), the
                session belongs to another robot or has ended, or the tick is already logged.
            NotFoundError: the session does not exist.
        """
        check_tick_record(record)
        values = (
            record.session_id,
            record.robot_id,
            int(record.tick),
            None if record.context_id is None else int(record.context_id),
            int(bool(record.is_new_context)),
            encode_action(record.action),
            record.teacher,
            record.target,
            None if record.distance is None else float(record.distance),
            float(record.created_at),
        )
        if self._backend.one_statement_writes:
            fast = self._write_at_once(_TICK_AT_ONCE, (record.robot_id, record.session_id, record.robot_id, *values,
                                                       encode_context(record.context)))
            if fast is not None:
                return fast
        with self._transaction() as db:
            session = _require_session(db, record.session_id)
            if session["robot_id"] != record.robot_id:
                raise InvalidInput(
                    f"session {record.session_id} belongs to robot {session['robot_id']}, not robot {record.robot_id}"
                )
            if session["ended_at"] is not None:
                raise InvalidInput(f"session {record.session_id} has ended; start a new one to log ticks")
            taken = db.row(
                "SELECT id FROM utterances WHERE robot_id = ? AND tick = ?", (record.robot_id, int(record.tick))
            )
            if taken is not None:
                raise InvalidInput(f"robot {record.robot_id} already has tick {record.tick} logged")
            seq = _next_seq(db, record.robot_id)
            utterance_id = db.new_id(
                "INSERT INTO utterances (session_id, robot_id, tick, context_id, is_new_context, action,"
                " teacher, target, distance, created_at, seq) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (*values, seq),
            )
            db.run("INSERT INTO tick_contexts (utterance_id, robot_id, seq, context) VALUES (?, ?, ?, ?)",
                   (utterance_id, record.robot_id, seq, encode_context(record.context)))
            return utterance_id

    def ticks_after(self, robot_id: int, tick: int) -> Iterator[TickRow]:
        """The robot's logged ticks with index greater than ``tick``, in tick order.

        Each row carries its decoded context and action and the reward events naming it, in
        arrival order. To replay a brain, prefer :meth:`events_after`, which also has the
        rewards that arrived after a checkpoint for utterances before it.

        Raises:
            NotFoundError: the robot does not exist (raised by this call, not at the first item).
        """
        check_int(tick, "tick")
        with self._backend.connection() as connection:
            _require_robot(_Db(connection, self._backend.mark), robot_id)
        return self._ticks_after(robot_id, int(tick))

    def _ticks_after(self, robot_id: int, tick: int) -> Iterator[TickRow]:
        while True:
            rows = self._read(
                _TICK_ROWS + " WHERE u.robot_id = ? AND u.tick > ? ORDER BY u.tick LIMIT ?",
                (robot_id, tick, _PAGE),
            )
            if not rows:
                return
            rewards = self._rewards_by_utterance([row["id"] for row in rows])
            for row in rows:
                yield _tick(row, tuple(rewards.get(row["id"], ())))
            tick = rows[-1]["tick"]

    def events_after(self, robot_id: int, seq: int) -> Iterator[LogEvent]:
        """Every event of the robot with a sequence number greater than ``seq``, in the order they happened.

        Events are :class:`TickRow` (with empty ``rewards``), :class:`RewardRow` and
        :class:`RewardUndo`. Events logged while the iterator runs are not included.

        Raises:
            NotFoundError: the robot does not exist (raised by this call, not at the first item).
        """
        check_int(seq, "seq")
        with self._backend.connection() as connection:
            last = _require_robot(_Db(connection, self._backend.mark), robot_id)["last_seq"]
        return self._events_between(robot_id, int(seq), last)

    def _events_between(self, robot_id: int, seq: int, last: int) -> Iterator[LogEvent]:
        # Sequence numbers are dense (1, 2, … per robot), so fixed-width windows make pages.
        while seq < last:
            top = min(seq + _PAGE, last)
            window = (robot_id, seq, top)
            events: list[LogEvent] = []
            for row in self._read(_TICK_ROWS + " WHERE u.robot_id = ? AND u.seq > ? AND u.seq <= ?", window):
                events.append(_tick(row, ()))
            for row in self._read("SELECT * FROM rewards WHERE robot_id = ? AND seq > ? AND seq <= ?", window):
                events.append(_reward(row))
            for row in self._read(
                "SELECT id, robot_id, undo_seq, undone_at FROM rewards WHERE robot_id = ? AND undo_seq > ?"
                " AND undo_seq <= ?",
                window,
            ):
                events.append(RewardUndo(row["id"], row["robot_id"], row["undo_seq"], row["undone_at"]))
            yield from sorted(events, key=lambda event: event.seq)
            seq = top

    # -------------------------------------------------------------- rewards
    def record_reward(
        self,
        utterance_id: int,
        label: str,
        source: str,
        received_at: float,
        applied: bool,
        note: str | None = None,
        robot_id: int | None = None,
    ) -> int:
        """Log one reward event, committed before returning; returns its id.

        Every event is kept, also those the learner did not use: pass ``applied=False``
        and a ``note`` ("duplicate", "late", "unknown utterance", …). A reward naming an
        utterance that does not exist (or that belongs to another robot than ``robot_id``)
        is stored with ``utterance_id`` None and the named id in ``raw_utterance_id``;
        that needs ``robot_id`` and ``applied=False``.

        Args:
            utterance_id: the utterance id the reward names, as received.
            label: "good", "none" or "bad".
            source: who gave it (teacher name, "web", …).
            received_at: arrival time (seconds).
            applied: whether the learner used it.
            note: why it was not applied, or None.
            robot_id: the robot it was addressed to (required for an unknown utterance).

        Raises:
            TypeError, ValueError: an invalid argument, or ``applied`` for an unknown utterance.
            NotFoundError: the utterance is unknown and no (existing) ``robot_id`` was given.
        """
        check_int(utterance_id, "utterance_id")
        check_label(label)
        check_text(source, "source")
        check_finite(received_at, "received_at")
        if not isinstance(applied, (bool, np.bool_)):
            raise WrongType(f"applied must be a bool, got {type(applied).__name__}")
        if note is not None:
            check_text(note, "note")
        if self._backend.one_statement_writes:
            named = () if robot_id is None else (robot_id,)
            fast = self._write_at_once(
                _REWARD_AT_ONCE[robot_id is not None],
                (int(utterance_id), *named, int(utterance_id), int(utterance_id), label, source, float(received_at),
                 int(bool(applied)), note),
            )
            if fast is not None:
                return fast
        with self._transaction() as db:
            row = db.row("SELECT robot_id FROM utterances WHERE id = ?", (int(utterance_id),))
            if row is not None and robot_id in (None, row["robot_id"]):
                linked, owner = int(utterance_id), row["robot_id"]
            elif robot_id is None:
                raise NotFoundError(
                    f"utterance {utterance_id} does not exist; pass robot_id to log a reward for an unknown utterance"
                )
            elif applied:
                raise InvalidInput(f"a reward for an unknown utterance ({utterance_id}) cannot have been applied")
            else:
                linked, owner = None, robot_id
            seq = _next_seq(db, owner)
            return db.new_id(
                "INSERT INTO rewards (robot_id, utterance_id, raw_utterance_id, seq, label, source, received_at,"
                " applied, note) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (owner, linked, int(utterance_id), seq, label, source, float(received_at), int(bool(applied)), note),
            )

    def rewards_for(self, utterance_id: int) -> list[RewardRow]:
        """The reward events naming utterance ``utterance_id``, in arrival order (undone ones included)."""
        return self._rewards_by_utterance([utterance_id]).get(utterance_id, [])

    def last_reward(self, robot_id: int) -> RewardRow | None:
        """The robot's newest reward that the learner used and that is not undone (what "undo" undoes)."""
        rows = self._read(
            "SELECT * FROM rewards WHERE robot_id = ? AND applied = 1 AND undone_at IS NULL ORDER BY id DESC LIMIT 1",
            (robot_id,),
        )
        return _reward(rows[0]) if rows else None

    def undo_reward(self, reward_id: int, at: float) -> None:
        """Mark an applied reward undone at ``at`` (seconds); the undo is an event of its own.

        Raises:
            NotFoundError: no such reward.
            ValueError: the reward was not applied, or is already undone.
        """
        check_finite(at, "at")
        with self._transaction() as db:
            row = db.row("SELECT robot_id, applied, undone_at FROM rewards WHERE id = ?", (reward_id,))
            if row is None:
                raise NotFoundError(f"reward {reward_id} does not exist")
            if not row["applied"]:
                raise InvalidInput(f"reward {reward_id} was not applied, so there is nothing to undo")
            if row["undone_at"] is not None:
                raise InvalidInput(f"reward {reward_id} was already undone at {row['undone_at']}")
            seq = _next_seq(db, row["robot_id"])
            db.run("UPDATE rewards SET undone_at = ?, undo_seq = ? WHERE id = ?", (float(at), seq, reward_id))

    def _rewards_by_utterance(self, utterance_ids: list[int]) -> dict[int, list[RewardRow]]:
        marks = ",".join("?" * len(utterance_ids))
        rows = self._read(f"SELECT * FROM rewards WHERE utterance_id IN ({marks}) ORDER BY id", tuple(utterance_ids))
        grouped: dict[int, list[RewardRow]] = {}
        for row in rows:
            grouped.setdefault(row["utterance_id"], []).append(_reward(row))
        return grouped

    # -------------------------------------------------------------- history
    def utterance_history(
        self, robot_id: int, session_id: int | None = None, limit: int | None = None
    ) -> list[dict[str, Any]]:
        """JSON-able rows of the robot's ticks (optionally one session's), in tick order.

        ``limit`` keeps the newest ``limit`` rows. Each row has ``id``, ``session_id``,
        ``tick``, ``created_at``, ``teacher``, ``target``, ``distance``, ``context_id``,
        ``is_new_context``, ``reward`` (label of the newest applied, not undone reward, or
        None), ``action`` (10 floats or None) and ``hl`` (dict or None, computed from the action). Contexts are
        left out.
        """
        if limit is not None:
            check_count(limit, "limit")
        query = (
            "SELECT u.id, u.session_id, u.tick, u.created_at, u.teacher, u.target, u.distance, u.context_id,"
            " u.is_new_context, u.action, (SELECT r.label FROM rewards r WHERE r.utterance_id = u.id"
            " AND r.applied = 1 AND r.undone_at IS NULL ORDER BY r.id DESC LIMIT 1) AS reward"
            " FROM utterances u WHERE u.robot_id = ?"
        )
        params: list[Any] = [robot_id]
        if session_id is not None:
            query += " AND u.session_id = ?"
            params.append(session_id)
        query += " ORDER BY u.tick DESC"
        if limit is not None:
            query += " LIMIT ?"
            params.append(int(limit))
        rows = self._read(query, tuple(params))
        return [_history_row(row) for row in reversed(rows)]

    def utterance_csv(self, robot_id: int, session_id: int | None = None) -> str:
        """The :meth:`utterance_history` rows as CSV text (see :func:`babbler.store.history.history_csv`)."""
        return history_csv(self.utterance_history(robot_id, session_id))

    # ---------------------------------------------------------- checkpoints
    def save_checkpoint(self, robot_id: int, tick: int, brain_tree: dict[str, Any]) -> int:
        """Save a brain state tree; returns the checkpoint id.

        The tree must hold every event logged so far (the checkpoint records the robot's
        current sequence number). Only the newest :data:`CHECKPOINTS_KEPT` checkpoints of
        the robot are kept; older ones are deleted in the same transaction.

        Raises:
            TypeError, ValueError: the tree holds values a safe file cannot store.
            NotFoundError: the robot does not exist.
        """
        check_count(tick, "tick")
        blob = brain_file.encode_brain(brain_tree)
        with self._transaction() as db:
            seq = _require_robot(db, robot_id)["last_seq"]
            return _insert_checkpoint(db, robot_id, int(tick), seq, blob)

    def latest_checkpoint(self, robot_id: int) -> Checkpoint | None:
        """The robot's newest checkpoint, its tree read back and checked, or None if it has none.

        Raises:
            StoreError: the stored checkpoint is unreadable.
        """
        rows = self._read("SELECT * FROM checkpoints WHERE robot_id = ? ORDER BY id DESC LIMIT 1", (robot_id,))
        if not rows:
            return None
        row = rows[0]
        try:
            tree = brain_file.decode_brain(row["brain"])
        except serialization.UnsafeFileError as error:
            raise StoreError(f"checkpoint {row['id']} of robot {robot_id} is unreadable: {error}") from None
        return Checkpoint(row["id"], row["robot_id"], row["tick"], row["seq"], row["created_at"], tree)

    # ---------------------------------------------------------- brain files
    def export_brain(self, robot_id: int, path: str | Path) -> None:
        """Write the robot's newest checkpoint and metadata to ``path`` as one brain file.

        Raises:
            NotFoundError: the robot does not exist or has no checkpoint yet.
        """
        robot = self.get_robot(robot_id)
        checkpoint = self.latest_checkpoint(robot_id)
        if checkpoint is None:
            raise NotFoundError(f"robot {robot_id} has no checkpoint yet: there is no brain to export")
        tree = brain_file.brain_file_tree(robot, checkpoint.tick, checkpoint.brain_tree)
        serialization.save(path, tree, kind=brain_file.BRAIN_FILE_KIND, version=brain_file.BRAIN_FILE_VERSION)

    def import_brain(
        self,
        source: str | Path | bytes | brain_file.BrainFile,
        *,
        name: str | None = None,
        validate: Callable[[dict[str, Any]], None] | None = None,
        limits: serialization.Limits = serialization.DEFAULT_LIMITS,
    ) -> int:
        """Create a new robot from a brain file (a path or its bytes); returns the new robot's id.

        The file is read as hostile (sizes within ``limits``, structure, kind, version,
        top-level keys and types), then ``validate(brain_tree)`` runs if given (it raises,
        typically ValueError, for a bad brain); only then are the robot and its first checkpoint
        created, in one transaction. On any failure the database is left untouched.

        Args:
            source: the file's path, or its bytes, or its content already read and checked.
            name: the new robot's name (default: the name in the file).
            validate: deep check of the brain state tree; any exception it raises rejects the file.
            limits: size bounds for reading the file.

        Raises:
            BrainFileError: the file or its brain is invalid; the message says why.
        """
        if name is not None:
            brain_file.check_name(name, "name")
        if isinstance(source, brain_file.BrainFile):
            content = source
        else:
            content = brain_file.read_brain_file(source, limits)
        if validate is not None:
            try:
                validate(content.brain_tree)
            except Exception as error:  # a hostile tree can trip any check (a lookup, an attribute): all mean invalid
                reason = str(error) or type(error).__name__
                raise BrainFileError(f"the brain in this file is not valid: {reason}") from error
        try:
            blob = brain_file.encode_brain(content.brain_tree)
            config_json = _config_json(content.config)
        except (TypeError, ValueError) as error:
            raise BrainFileError(f"not a valid brain file: {error}") from None
        with self._transaction() as db:
            robot_id = _insert_robot(
                db,
                content.name if name is None else name,
                content.learner,
                content.voice,
                config_json,
                ticks=content.ticks,
                contexts=content.contexts,
            )
            _insert_checkpoint(db, robot_id, content.tick, 0, blob)
            return robot_id

    # --------------------------------------------------------- access and tally
    def token_hash(self, robot_id: int) -> str | None:
        """The stored hash of the robot's access token (None when it has none); raises NotFoundError."""
        rows = self._read("SELECT token_hash FROM robots WHERE id = ?", (robot_id,))
        if not rows:
            raise NotFoundError(f"robot {robot_id} does not exist")
        value = rows[0]["token_hash"]
        return value if isinstance(value, str) else None

    def set_token_hash(self, robot_id: int, token_hash: str | None) -> None:
        """Replace the robot's token hash (committed before returning); raises NotFoundError."""
        with self._transaction() as db:
            if db.run("UPDATE robots SET token_hash = ? WHERE id = ?", (token_hash, robot_id)).rowcount == 0:
                raise NotFoundError(f"robot {robot_id} does not exist")

    def reward_tally(self, robot_id: int) -> RewardTally:
        """Counts of the robot's applied, not undone rewards per label (all its sessions)."""
        rows = self._read(
            "SELECT label, COUNT(*) AS n FROM rewards WHERE robot_id = ? AND applied = 1 AND undone_at IS NULL"
            " GROUP BY label",
            (robot_id,),
        )
        counts = {row["label"]: int(row["n"]) for row in rows}
        return RewardTally(good=counts.get("good", 0), none=counts.get("none", 0), bad=counts.get("bad", 0))

    # ------------------------------------------------------------ internals
    @contextmanager
    def _transaction(self) -> Iterator[_Db]:
        """One write transaction, committed on success and rolled back on any exception."""
        with self._backend.connection() as connection:
            self._backend.begin(connection)
            try:
                yield _Db(connection, self._backend.mark)
                connection.exec_driver_sql("COMMIT")
            except BaseException:
                _rollback(connection)
                raise

    def _write_at_once(self, statement: str, params: tuple[Any, ...]) -> int | None:
        """The id a one-statement write inserted (autocommit: the statement is its own transaction),
        or None when it inserted nothing; the caller's transaction then finds out why and says so."""
        try:
            with self._backend.connection() as connection:
                row = _Db(connection, self._backend.mark).row(statement, params)
        except IntegrityError:
            return None
        return None if row is None else int(row["id"])

    def _read(self, query: str, params: tuple[Any, ...] = ()) -> list[RowMapping]:
        with self._backend.connection() as connection:
            return _Db(connection, self._backend.mark).rows(query, params)


class _Db:
    """A connection that takes the store's ``?`` placeholders (one SQL text for both dialects).

    Statements go to the driver as they are (``exec_driver_sql``), with ``?`` turned into the
    driver's own mark once per query text: SQLAlchemy's statement compilation was most of a
    call's cost (docs/decisions/store.md).
    """

    def __init__(self, connection: Connection, mark: str) -> None:
        self.connection = connection
        self.mark = mark

    def run(self, query: str, params: tuple[Any, ...] = ()) -> CursorResult:
        return self.connection.exec_driver_sql(_statement(query, self.mark), params)

    def rows(self, query: str, params: tuple[Any, ...] = ()) -> list[RowMapping]:
        return list(self.run(query, params).mappings())

    def row(self, query: str, params: tuple[Any, ...] = ()) -> RowMapping | None:
        return self.run(query, params).mappings().first()

    def new_id(self, insert: str, params: tuple[Any, ...]) -> int:
        """Run an ``INSERT`` and return the new row's id."""
        return int(self.run(insert + " RETURNING id", params).scalar_one())


@lru_cache(maxsize=1024)
def _statement(query: str, mark: str) -> str:
    """``query`` with its ``?`` marks written as the driver's ``mark`` (``?`` or ``%s``)."""
    return query if mark == "?" else query.replace("%", "%%").replace("?", mark)


def _rollback(connection: Connection) -> None:
    try:
        connection.exec_driver_sql("ROLLBACK")
    except SQLAlchemyError:
        pass  # SQLite already rolled back (or no transaction had begun): nothing to undo


def _config_json(config: Any) -> str:
    if not isinstance(config, dict):
        raise WrongType(f"config must be a dict, got {type(config).__name__}")
    return encode_json(config, "config")


def _insert_robot(
    db: _Db, name: str, learner: str, voice: str, config_json: str, *, ticks: int, contexts: int
) -> int:
    return db.new_id(
        "INSERT INTO robots (name, learner, voice, config, created_at, ticks, contexts) VALUES (?, ?, ?, ?, ?, ?, ?)",
        (name, learner, voice, config_json, time.time(), ticks, contexts),
    )


def _insert_checkpoint(db: _Db, robot_id: int, tick: int, seq: int, blob: bytes) -> int:
    """Insert a checkpoint, delete those past :data:`CHECKPOINTS_KEPT` and the contexts no kept one replays."""
    oldest_before = _oldest_checkpoint_seq(db, robot_id)
    checkpoint_id = db.new_id(
        "INSERT INTO checkpoints (robot_id, tick, seq, created_at, brain) VALUES (?, ?, ?, ?, ?)",
        (robot_id, tick, seq, time.time(), blob),
    )
    db.run(
        "DELETE FROM checkpoints WHERE robot_id = ? AND id NOT IN"
        " (SELECT id FROM checkpoints WHERE robot_id = ? ORDER BY id DESC LIMIT ?)",
        (robot_id, robot_id, CHECKPOINTS_KEPT),
    )
    oldest = _oldest_checkpoint_seq(db, robot_id)
    if oldest is not None and (oldest_before is None or oldest > oldest_before):
        db.run("DELETE FROM tick_contexts WHERE robot_id = ? AND seq <= ?", (robot_id, oldest))
    return checkpoint_id


def _oldest_checkpoint_seq(db: _Db, robot_id: int) -> int | None:
    row = db.row("SELECT MIN(seq) AS seq FROM checkpoints WHERE robot_id = ?", (robot_id,))
    return None if row is None or row["seq"] is None else int(row["seq"])


def _require_robot(db: _Db, robot_id: int) -> RowMapping:
    row = db.row("SELECT id, last_seq FROM robots WHERE id = ?", (robot_id,))
    if row is None:
        raise NotFoundError(f"robot {robot_id} does not exist")
    return row


def _require_session(db: _Db, session_id: int) -> RowMapping:
    row = db.row("SELECT robot_id, ended_at FROM sessions WHERE id = ?", (session_id,))
    if row is None:
        raise NotFoundError(f"session {session_id} does not exist")
    return row


def _next_seq(db: _Db, robot_id: int) -> int:
    row = db.row("UPDATE robots SET last_seq = last_seq + 1 WHERE id = ? RETURNING last_seq", (robot_id,))
    if row is None:
        raise NotFoundError(f"robot {robot_id} does not exist")
    return int(row["last_seq"])


def _robot(row: RowMapping) -> Robot:
    return Robot(
        id=row["id"],
        name=row["name"],
        learner=row["learner"],
        voice=row["voice"],
        config=json.loads(row["config"]),
        created_at=row["created_at"],
        ticks=row["ticks"],
        contexts=row["contexts"],
    )


def _session(row: RowMapping) -> Session:
    return Session(
        id=row["id"],
        robot_id=row["robot_id"],
        teacher=row["teacher"],
        config=json.loads(row["config"]),
        started_at=row["started_at"],
        ended_at=row["ended_at"],
    )


def _reward(row: RowMapping) -> RewardRow:
    return RewardRow(
        id=row["id"],
        robot_id=row["robot_id"],
        utterance_id=row["utterance_id"],
        raw_utterance_id=row["raw_utterance_id"],
        seq=row["seq"],
        label=row["label"],
        source=row["source"],
        received_at=row["received_at"],
        applied=bool(row["applied"]),
        note=row["note"],
        undone_at=row["undone_at"],
    )


def _tick(row: RowMapping, rewards: tuple[RewardRow, ...]) -> TickRow:
    action = decode_action(row["action"])
    return TickRow(
        id=row["id"],
        session_id=row["session_id"],
        robot_id=row["robot_id"],
        tick=row["tick"],
        seq=row["seq"],
        context_id=row["context_id"],
        is_new_context=bool(row["is_new_context"]),
        context=decode_context(row["context"]),
        action=action,
        hl=hl_of(action),
        teacher=row["teacher"],
        target=row["target"],
        distance=row["distance"],
        created_at=row["created_at"],
        rewards=rewards,
    )


def _history_row(row: RowMapping) -> dict[str, Any]:
    action = decode_action(row["action"])
    return {
        "id": row["id"],
        "session_id": row["session_id"],
        "tick": row["tick"],
        "created_at": row["created_at"],
        "teacher": row["teacher"],
        "target": row["target"],
        "distance": row["distance"],
        "context_id": row["context_id"],
        "is_new_context": bool(row["is_new_context"]),
        "reward": row["reward"],
        "action": None if action is None else action.tolist(),
        "hl": hl_of(action),
    }
