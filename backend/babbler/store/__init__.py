"""``babbler.store``: the durable memory of robots (SQLite embedded, or PostgreSQL for several instances).

- :class:`Store` (:mod:`.port`): the protocol callers hold — robots, sessions, every tick and
  reward, brain checkpoints, brain file export/import, replay of the events after a checkpoint,
  durability and which process serves a live robot;
- :func:`open_store` (:mod:`.opening`): ``sqlite:///path`` or ``postgresql://…``, the one place a
  store is built; :mod:`.database` is its SQL (SQLAlchemy Core), :mod:`.backends` what differs
  between the two databases, :mod:`.wal_sync` SQLite's shared disk sync;
- :mod:`.schema`: the versioned schema and its migrations;
- :mod:`.records`: the dataclasses that go in and come out;
- :mod:`.brain_file`: the brain file format (a safe file of kind ``"brain"``);
- :mod:`.history`: the utterance history as CSV.

The app's database is :data:`babbler.paths.DEFAULT_DB` (``data/babbler.sqlite3``).
"""

from babbler.store.brain_file import BRAIN_FILE_KIND, BRAIN_FILE_VERSION
from babbler.store.database import CHECKPOINTS_KEPT
from babbler.store.errors import BrainFileError, NotFoundError, SchemaVersionError, StoreError
from babbler.store.opening import open_store
from babbler.store.port import LogEvent, Store
from babbler.store.records import Checkpoint, RewardRow, RewardTally, RewardUndo, Robot, Session, TickRecord, TickRow
from babbler.store.schema import LATEST_VERSION, MIGRATIONS, Migration

__all__ = [
    "BRAIN_FILE_KIND",
    "BRAIN_FILE_VERSION",
    "CHECKPOINTS_KEPT",
    "LATEST_VERSION",
    "MIGRATIONS",
    "BrainFileError",
    "Checkpoint",
    "LogEvent",
    "Migration",
    "NotFoundError",
    "RewardRow",
    "RewardTally",
    "RewardUndo",
    "Robot",
    "SchemaVersionError",
    "Session",
    "Store",
    "StoreError",
    "TickRecord",
    "TickRow",
    "open_store",
]
