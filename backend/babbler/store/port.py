"""The store's seam: the :class:`Store` protocol every caller is typed against.

Callers (the server, the tick loop in :mod:`babbler.brain`, the CLI, reports) hold a
``Store`` and never a connection: what is SQL, which database and how a commit reaches the
disk stay behind it. :func:`babbler.store.open_store` is the one place a store is built;
:class:`~babbler.store.database.SqlStore` is the implementation (its methods document the
errors they raise).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, Protocol

from babbler import serialization
from babbler.store.records import Checkpoint, RewardRow, RewardTally, RewardUndo, Robot, Session, TickRecord, TickRow

LogEvent = TickRow | RewardRow | RewardUndo


class Store(Protocol):
    """Robots, their sessions, every tick and reward, brain checkpoints; durable and shared by processes."""

    where: str
    """The database as people name it (a path, or a URL without its password)."""
    schema_version: int

    # lifecycle and durability
    def close(self) -> None:
        """Close the database (idempotent)."""

    def __enter__(self) -> Store: ...

    def __exit__(self, *exc_info: object) -> None: ...

    def integrity_check(self) -> str:
        """``"ok"`` for a healthy database."""

    def make_durable(self) -> None:
        """Return once everything committed so far is on the disk (blocking); raises OSError."""

    def claim_robot(self, robot_id: int) -> bool:
        """Take the right to serve ``robot_id`` live from this process; False when another process holds it."""

    def release_robot(self, robot_id: int) -> None:
        """Give up :meth:`claim_robot`."""

    # robots and sessions
    def create_robot(self, name: str, learner: str, voice: str, config: dict[str, Any]) -> int:
        """A new robot's id."""

    def get_robot(self, robot_id: int) -> Robot:
        """The robot; raises NotFoundError."""

    def list_robots(self) -> list[Robot]:
        """Every robot, oldest first."""

    def robot_names(self) -> list[str]:
        """Every robot's name, oldest first (no robot's configuration is read)."""

    def delete_robot(self, robot_id: int) -> None:
        """Delete a robot and everything of it; raises NotFoundError."""

    def update_robot_stats(self, robot_id: int, ticks: int, contexts: int) -> None:
        """Record how many ticks the robot lived and how many contexts it knows."""

    def start_session(
        self, robot_id: int, teacher: str, config: dict[str, Any], *, started_at: float | None = None
    ) -> int:
        """Open a teaching session; returns its id (``started_at`` in unix seconds)."""

    def end_session(self, session_id: int, *, ended_at: float | None = None) -> None:
        """Mark a session ended (unix seconds)."""

    def list_sessions(self, robot_id: int) -> list[Session]:
        """The robot's sessions, oldest first."""

    # the event log
    def record_tick(self, record: TickRecord) -> int:
        """Log one tick (committed before returning); returns the utterance id."""

    def record_reward(self, utterance_id: int, label: str, source: str, received_at: float, applied: bool,
                      note: str | None = None, robot_id: int | None = None) -> int:
        """Log one reward event (committed before returning); returns its id."""

    def undo_reward(self, reward_id: int, at: float) -> None:
        """Mark an applied reward undone at ``at`` seconds (an event of its own)."""

    def rewards_for(self, utterance_id: int) -> list[RewardRow]:
        """The reward events naming the utterance, in arrival order."""

    def last_reward(self, robot_id: int) -> RewardRow | None:
        """The robot's newest applied reward that is not undone."""

    def reward_tally(self, robot_id: int) -> RewardTally:
        """Counts of the robot's applied, not undone rewards per label."""

    def ticks_after(self, robot_id: int, tick: int) -> Iterator[TickRow]:
        """The robot's ticks after ``tick``, in tick order, each with its rewards."""

    def events_after(self, robot_id: int, seq: int) -> Iterator[LogEvent]:
        """The robot's events with a sequence number above ``seq``, in order (to replay a checkpoint)."""

    def utterance_history(
        self, robot_id: int, session_id: int | None = None, limit: int | None = None
    ) -> list[dict[str, Any]]:
        """JSON-able rows of the robot's ticks in tick order (the newest ``limit``)."""

    def utterance_csv(self, robot_id: int, session_id: int | None = None) -> str:
        """:meth:`utterance_history` as CSV text."""

    # brains
    def save_checkpoint(self, robot_id: int, tick: int, brain_tree: dict[str, Any]) -> int:
        """Save a brain state tree holding every event logged so far; returns the checkpoint id."""

    def latest_checkpoint(self, robot_id: int) -> Checkpoint | None:
        """The robot's newest checkpoint, or None."""

    def export_brain(self, robot_id: int, path: str | Path) -> None:
        """Write the robot's newest checkpoint and metadata as one brain file."""

    def import_brain(self, source: str | Path | bytes, *, name: str | None = None,
                     validate: Callable[[dict[str, Any]], None] | None = None,
                     limits: serialization.Limits = serialization.DEFAULT_LIMITS) -> int:
        """Create a robot from a brain file; returns its id (raises BrainFileError)."""

    # access
    def token_hash(self, robot_id: int) -> str | None:
        """The hash of the robot's access token, or None."""

    def set_token_hash(self, robot_id: int, token_hash: str | None) -> None:
        """Replace the robot's token hash."""
