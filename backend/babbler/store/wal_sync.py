"""When a commit reaches the disk: every acknowledged reward is durable, at one disk sync for many.

(SQLite only; PostgreSQL's equivalent is in :mod:`babbler.store.backends`.) The store runs SQLite in WAL mode: a commit appends the transaction's pages to the
``<database>-wal`` file, and a transaction is *durable* (survives a power loss or an OS
crash, not only a killed server) once that file has been synced to the disk after it.
Because the WAL only grows between checkpoints, one sync makes every transaction committed
before it durable.

:func:`~babbler.store.open_store`'s ``durability`` (the server's :attr:`Settings.durability
<babbler.server.settings.Settings.durability>`) chooses how:

- ``"rewards"`` (the default): the database is opened with ``synchronous=NORMAL``, so a tick's
  commit does not wait for the disk, and before a reward (or an undo) is acknowledged
  :meth:`Store.make_durable <babbler.store.Store.make_durable>` syncs the WAL (:meth:`WalSync.sync`). A killed server loses nothing committed either way
  (committed pages are in the WAL, which the next open replays); a power loss can lose only
  the newest ticks that no acknowledged reward followed. Thirty robots no longer queue behind
  sixty disk syncs a second: concurrent rewards share one sync (:class:`WalSync` starts a new
  sync only when none is running, and each caller waits for the first sync that *started*
  after its commit);
- ``"full"``: ``synchronous=FULL``, every commit waits for the disk (ticks too);
  :meth:`WalSync.sync` does nothing more.
"""

from __future__ import annotations

import os
import threading
from pathlib import Path

__all__ = ["WalSync"]


class WalSync:
    """Syncs the database's WAL file to the disk on demand, one sync for all concurrent callers.

    Args:
        db_path: the SQLite database file (its WAL is ``<db_path>-wal``).
        enabled: False makes :meth:`sync` a no-op (``durability="full"``: SQLite already synced).
    """

    def __init__(self, db_path: str | Path, enabled: bool = True) -> None:
        self.db_path = Path(db_path)
        self.wal_path = Path(f"{self.db_path}-wal")
        self.enabled = enabled
        self.syncs = 0  # disk syncs done
        self._cond = threading.Condition()
        self._started = 0  # generation of the newest sync started
        self._completed = 0  # generation of the newest sync finished
        self._running = False
        self._error: OSError | None = None
        self._fd: int | None = None
        self._inode: int | None = None

    def sync(self) -> None:
        """Return once everything committed before this call is on the disk (blocking; a worker thread).

        Raises:
            OSError: the sync failed (the commit may not be durable: do not acknowledge it).
        """
        if not self.enabled:
            return
        with self._cond:
            needed = self._started + 1  # a sync that starts after this call
            while self._completed < needed:
                if self._running:
                    self._cond.wait()
                    continue
                self._running = True
                self._started += 1
                mine = self._started
                self._cond.release()
                error: OSError | None = None
                try:
                    self._sync_files()
                except OSError as failure:
                    error = failure
                finally:
                    self._cond.acquire()
                    self._running = False
                    self._completed = mine
                    self._error = error
                    self._cond.notify_all()
                if error is not None:
                    raise error
            if self._error is not None and self._completed == needed:
                raise self._error

    def _sync_files(self) -> None:
        try:
            stat = os.stat(self.wal_path)
        except FileNotFoundError:  # no WAL (yet, or after a clean close): the database file holds it all
            self._close_fd()
            self._fsync_path(self.db_path)
            return
        if self._fd is None or self._inode != stat.st_ino:
            self._close_fd()
            self._fd = os.open(self.wal_path, os.O_RDONLY)
            self._inode = stat.st_ino
            self._fsync_path(self.wal_path.parent)  # the WAL's directory entry, once per WAL file
        os.fsync(self._fd)
        self.syncs += 1

    @staticmethod
    def _fsync_path(path: Path) -> None:
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)

    def _close_fd(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = self._inode = None

    def close(self) -> None:
        """Release the WAL's file descriptor."""
        with self._cond:
            self._close_fd()
