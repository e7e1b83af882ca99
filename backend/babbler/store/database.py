"""The durable memory: robots, sessions, every tick and reward, and brain checkpoints in SQLite.

Durability. The database runs in WAL mode. Each :meth:`Store.record_tick`,
:meth:`Store.record_reward` and :meth:`Store.undo_reward` is one transaction, committed
before the method returns; with ``synchronous=FULL`` (the default) the commit also waits
for the disk. A killed process (``kill -9``) loses only the transaction in flight: a
committed transaction is in the WAL file whatever the synchronous mode, and the next open
replays it. ``FULL`` adds the same guarantee for a power loss or an OS crash.

Resuming a robot: take :meth:`Store.latest_checkpoint`, rebuild the brain from its tree,
then feed it :meth:`Store.events_after` the checkpoint's ``seq``: every tick, reward and
undo logged after the checkpoint, in the order they happened (a reward that arrived
after the checkpoint for an utterance before it is in there too).

Threads. One connection is shared (``check_same_thread=False``); every method holds an
internal lock while it uses it, reads included, because a read on a connection that
another thread is writing through would see that thread's uncommitted rows. Calls are
therefore serialised: use one ``Store`` per process, from as many threads (or an asyncio
app's executor) as you like. Other processes may open the same file; SQLite's own locking
and ``busy_timeout`` arbitrate.
"""

from __future__ import annotations

import json
import sqlite3
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from babbler import serialization
from babbler.store import brain_file
from babbler.store.errors import BrainFileError, NotFoundError, StoreError
from babbler.store.history import history_csv
from babbler.store.records import (
    Checkpoint,
    RewardRow,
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
)
from babbler.store.schema import MIGRATIONS, Migration, migrate

CHECKPOINTS_KEPT = 3
BUSY_TIMEOUT_MS = 5000
SYNCHRONOUS_MODES = ("FULL", "NORMAL")
_PAGE = 256  # rows fetched per query while iterating, so the lock is never held across a yield

LogEvent = TickRow | RewardRow | RewardUndo


class Store:
    """A Babbler database file.

    Args:
        path: the SQLite file; its parent directories are created. The app's default is
            :data:`babbler.paths.DEFAULT_DB`.
        synchronous: ``"FULL"`` (each commit waits for the disk) or ``"NORMAL"`` (a power
            loss may lose the last commits; a killed process loses nothing committed).
        migrations: the schema migrations to apply (tests inject their own).

    Raises:
        StoreError: the file is not a usable SQLite database, or a migration failed.
        SchemaVersionError: the database is newer than this build knows.
    """

    def __init__(
        self,
        path: str | Path,
        *,
        synchronous: str = "FULL",
        migrations: Sequence[Migration] = MIGRATIONS,
    ) -> None:
        if synchronous not in SYNCHRONOUS_MODES:
            raise ValueError(f"synchronous must be one of {SYNCHRONOUS_MODES}, got {synchronous!r}")
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._lock = threading.RLock()
        try:
            self._db = sqlite3.connect(
                self.path, isolation_level=None, check_same_thread=False, timeout=BUSY_TIMEOUT_MS / 1000
            )
        except sqlite3.Error as error:
            raise StoreError(f"cannot open {self.path}: {error}") from None
        try:
            self._db.row_factory = sqlite3.Row
            self._db.execute(f"PRAGMA busy_timeout = {BUSY_TIMEOUT_MS}")
            (mode,) = self._db.execute("PRAGMA journal_mode = WAL").fetchone()
            if mode.lower() != "wal":
                raise StoreError(f"{self.path}: cannot switch the database to WAL mode (got {mode!r})")
            self._db.execute(f"PRAGMA synchronous = {synchronous}")
            self._db.execute("PRAGMA foreign_keys = ON")
            self.schema_version = migrate(self._db, migrations)
        except sqlite3.DatabaseError as error:
            self._db.close()
            raise StoreError(f"{self.path} is not a usable Babbler database: {error}") from None
        except BaseException:
            self._db.close()
            raise

    # ------------------------------------------------------------ lifecycle
    def close(self) -> None:
        """Close the database (idempotent)."""
        with self._lock:
            self._db.close()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def integrity_check(self) -> str:
        """The result of ``PRAGMA integrity_check``: ``"ok"`` for a healthy database."""
        return "\n".join(row[0] for row in self._read("PRAGMA integrity_check"))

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

    def count_robots(self) -> int:
        """How many robots there are (no robot's row is read)."""
        return int(self._read("SELECT COUNT(*) FROM robots")[0][0])

    def delete_robot(self, robot_id: int) -> None:
        """Delete a robot with its sessions, utterances, rewards and checkpoints; raises :class:`NotFoundError`."""
        with self._transaction() as db:
            if db.execute("DELETE FROM robots WHERE id = ?", (robot_id,)).rowcount == 0:
                raise NotFoundError(f"robot {robot_id} does not exist")

    def update_robot_stats(self, robot_id: int, ticks: int, contexts: int) -> None:
        """Record how many ticks the robot has lived and how many contexts it knows."""
        check_count(ticks, "ticks")
        check_count(contexts, "contexts")
        with self._transaction() as db:
            updated = db.execute(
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
            cursor = db.execute(
                "INSERT INTO sessions (robot_id, teacher, config, started_at) VALUES (?, ?, ?, ?)",
                (robot_id, teacher, config_json, float(started_at)),
            )
            return int(cursor.lastrowid)

    def end_session(self, session_id: int, *, ended_at: float | None = None) -> None:
        """Mark a session ended at ``ended_at`` (unix seconds, default now); ending it again changes nothing."""
        ended_at = time.time() if ended_at is None else ended_at
        check_finite(ended_at, "ended_at")
        with self._transaction() as db:
            _require_session(db, session_id)
            db.execute(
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
            encode_context(record.context),
            encode_action(record.action),
            None if record.hl is None else encode_json(record.hl, "hl"),
            record.teacher,
            record.target,
            None if record.distance is None else float(record.distance),
            float(record.created_at),
        )
        with self._transaction() as db:
            session = _require_session(db, record.session_id)
            if session["robot_id"] != record.robot_id:
                raise ValueError(
                    f"session {record.session_id} belongs to robot {session['robot_id']}, not robot {record.robot_id}"
                )
            if session["ended_at"] is not None:
                raise ValueError(f"session {record.session_id} has ended; start a new one to log ticks")
            taken = db.execute(
                "SELECT 1 FROM utterances WHERE robot_id = ? AND tick = ?", (record.robot_id, int(record.tick))
            ).fetchone()
            if taken is not None:
                raise ValueError(f"robot {record.robot_id} already has tick {record.tick} logged")
            seq = _next_seq(db, record.robot_id)
            cursor = db.execute(
                "INSERT INTO utterances (session_id, robot_id, tick, context_id, is_new_context, context, action,"
                " hl, teacher, target, distance, created_at, seq) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (*values, seq),
            )
            return int(cursor.lastrowid)

    def ticks_after(self, robot_id: int, tick: int) -> Iterator[TickRow]:
        """The robot's logged ticks with index greater than ``tick``, in tick order.

        Each row carries its decoded context and action and the reward events naming it, in
        arrival order. To replay a brain, prefer :meth:`events_after`, which also has the
        rewards that arrived after a checkpoint for utterances before it.

        Raises:
            NotFoundError: the robot does not exist (raised by this call, not at the first item).
        """
        check_int(tick, "tick")
        with self._lock:
            _require_robot(self._db, robot_id)
        return self._ticks_after(robot_id, int(tick))

    def _ticks_after(self, robot_id: int, tick: int) -> Iterator[TickRow]:
        while True:
            rows = self._read(
                "SELECT * FROM utterances WHERE robot_id = ? AND tick > ? ORDER BY tick LIMIT ?",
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
        with self._lock:
            last = _require_robot(self._db, robot_id)["last_seq"]
        return self._events_between(robot_id, int(seq), last)

    def _events_between(self, robot_id: int, seq: int, last: int) -> Iterator[LogEvent]:
        # Sequence numbers are dense (1, 2, … per robot), so fixed-width windows make pages.
        while seq < last:
            top = min(seq + _PAGE, last)
            window = (robot_id, seq, top)
            events: list[LogEvent] = []
            for row in self._read("SELECT * FROM utterances WHERE robot_id = ? AND seq > ? AND seq <= ?", window):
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
            raise TypeError(f"applied must be a bool, got {type(applied).__name__}")
        if note is not None:
            check_text(note, "note")
        with self._transaction() as db:
            row = db.execute("SELECT robot_id FROM utterances WHERE id = ?", (int(utterance_id),)).fetchone()
            if row is not None and robot_id in (None, row["robot_id"]):
                linked, owner = int(utterance_id), row["robot_id"]
            elif robot_id is None:
                raise NotFoundError(
                    f"utterance {utterance_id} does not exist; pass robot_id to log a reward for an unknown utterance"
                )
            elif applied:
                raise ValueError(f"a reward for an unknown utterance ({utterance_id}) cannot have been applied")
            else:
                linked, owner = None, robot_id
            seq = _next_seq(db, owner)
            cursor = db.execute(
                "INSERT INTO rewards (robot_id, utterance_id, raw_utterance_id, seq, label, source, received_at,"
                " applied, note) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (owner, linked, int(utterance_id), seq, label, source, float(received_at), int(bool(applied)), note),
            )
            return int(cursor.lastrowid)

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
            row = db.execute("SELECT robot_id, applied, undone_at FROM rewards WHERE id = ?", (reward_id,)).fetchone()
            if row is None:
                raise NotFoundError(f"reward {reward_id} does not exist")
            if not row["applied"]:
                raise ValueError(f"reward {reward_id} was not applied, so there is nothing to undo")
            if row["undone_at"] is not None:
                raise ValueError(f"reward {reward_id} was already undone at {row['undone_at']}")
            seq = _next_seq(db, row["robot_id"])
            db.execute("UPDATE rewards SET undone_at = ?, undo_seq = ? WHERE id = ?", (float(at), seq, reward_id))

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
        None), ``action`` (10 floats or None) and ``hl`` (dict or None). Contexts are left out.
        """
        if limit is not None:
            check_count(limit, "limit")
        query = (
            "SELECT u.id, u.session_id, u.tick, u.created_at, u.teacher, u.target, u.distance, u.context_id,"
            " u.is_new_context, u.action, u.hl, (SELECT r.label FROM rewards r WHERE r.utterance_id = u.id"
            " AND r.applied = 1 AND r.undone_at IS NULL ORDER BY r.id DESC LIMIT 1) AS reward"
            " FROM utterances u WHERE u.robot_id = ?"
        )
        params: list[Any] = [robot_id]
        if session_id is not None:
            query += " AND u.session_id = ?"
            params.append(session_id)
        query += " ORDER BY u.tick DESC LIMIT ?"
        params.append(-1 if limit is None else int(limit))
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

    # ------------------------------------------------------------ internals
    @contextmanager
    def _transaction(self) -> Iterator[sqlite3.Connection]:
        """One write transaction, committed on success and rolled back on any exception."""
        with self._lock:
            self._db.execute("BEGIN IMMEDIATE")
            try:
                yield self._db
                self._db.execute("COMMIT")
            except BaseException:
                if self._db.in_transaction:
                    self._db.execute("ROLLBACK")
                raise

    def _read(self, query: str, params: tuple[Any, ...] = ()) -> list[sqlite3.Row]:
        with self._lock:
            return self._db.execute(query, params).fetchall()


def _config_json(config: Any) -> str:
    if not isinstance(config, dict):
        raise TypeError(f"config must be a dict, got {type(config).__name__}")
    return encode_json(config, "config")


def _insert_robot(
    db: sqlite3.Connection, name: str, learner: str, voice: str, config_json: str, *, ticks: int, contexts: int
) -> int:
    cursor = db.execute(
        "INSERT INTO robots (name, learner, voice, config, created_at, ticks, contexts) VALUES (?, ?, ?, ?, ?, ?, ?)",
        (name, learner, voice, config_json, time.time(), ticks, contexts),
    )
    return int(cursor.lastrowid)


def _insert_checkpoint(db: sqlite3.Connection, robot_id: int, tick: int, seq: int, blob: bytes) -> int:
    cursor = db.execute(
        "INSERT INTO checkpoints (robot_id, tick, seq, created_at, brain) VALUES (?, ?, ?, ?, ?)",
        (robot_id, tick, seq, time.time(), blob),
    )
    db.execute(
        "DELETE FROM checkpoints WHERE robot_id = ? AND id NOT IN"
        " (SELECT id FROM checkpoints WHERE robot_id = ? ORDER BY id DESC LIMIT ?)",
        (robot_id, robot_id, CHECKPOINTS_KEPT),
    )
    return int(cursor.lastrowid)


def _require_robot(db: sqlite3.Connection, robot_id: int) -> sqlite3.Row:
    row = db.execute("SELECT id, last_seq FROM robots WHERE id = ?", (robot_id,)).fetchone()
    if row is None:
        raise NotFoundError(f"robot {robot_id} does not exist")
    return row


def _require_session(db: sqlite3.Connection, session_id: int) -> sqlite3.Row:
    row = db.execute("SELECT robot_id, ended_at FROM sessions WHERE id = ?", (session_id,)).fetchone()
    if row is None:
        raise NotFoundError(f"session {session_id} does not exist")
    return row


def _next_seq(db: sqlite3.Connection, robot_id: int) -> int:
    row = db.execute(
        "UPDATE robots SET last_seq = last_seq + 1 WHERE id = ? RETURNING last_seq", (robot_id,)
    ).fetchone()
    if row is None:
        raise NotFoundError(f"robot {robot_id} does not exist")
    return int(row[0])


def _robot(row: sqlite3.Row) -> Robot:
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


def _session(row: sqlite3.Row) -> Session:
    return Session(
        id=row["id"],
        robot_id=row["robot_id"],
        teacher=row["teacher"],
        config=json.loads(row["config"]),
        started_at=row["started_at"],
        ended_at=row["ended_at"],
    )


def _reward(row: sqlite3.Row) -> RewardRow:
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


def _tick(row: sqlite3.Row, rewards: tuple[RewardRow, ...]) -> TickRow:
    return TickRow(
        id=row["id"],
        session_id=row["session_id"],
        robot_id=row["robot_id"],
        tick=row["tick"],
        seq=row["seq"],
        context_id=row["context_id"],
        is_new_context=bool(row["is_new_context"]),
        context=decode_context(row["context"]),
        action=decode_action(row["action"]),
        hl=None if row["hl"] is None else json.loads(row["hl"]),
        teacher=row["teacher"],
        target=row["target"],
        distance=row["distance"],
        created_at=row["created_at"],
        rewards=rewards,
    )


def _history_row(row: sqlite3.Row) -> dict[str, Any]:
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
        "hl": None if row["hl"] is None else json.loads(row["hl"]),
    }
