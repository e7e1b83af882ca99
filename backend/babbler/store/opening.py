"""``open_store(url)``: the one place a :class:`~babbler.store.port.Store` is built."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from babbler.store.backends import backend_for
from babbler.store.database import SqlStore
from babbler.store.port import Store
from babbler.store.schema import MIGRATIONS, Migration


def open_store(
    url: str | Path, *, durability: str = "full", migrations: Sequence[Migration] = MIGRATIONS
) -> Store:
    """Open (creating and migrating as needed) the database at ``url``.

    Parameters
    ----------
    url
        ``sqlite:///path/to/file.sqlite3`` (a plain path means the same; the app's default is
        :data:`babbler.paths.DEFAULT_DB`) or ``postgresql://user:password@host:port/database``.
    durability
        ``"full"``: every commit waits for the disk. ``"rewards"``: commits need not, and
        :meth:`~babbler.store.port.Store.make_durable` waits for everything committed so far
        (the server calls it before acknowledging a reward). See :mod:`babbler.store.backends`.
    migrations
        The schema migrations to apply (tests inject their own).

    Raises
    ------
    StoreError
        The database is not usable, or a migration failed.
    SchemaVersionError
        The database is newer than this build knows.
    ValueError
        An unknown URL scheme or durability mode.
    """
    return SqlStore(backend_for(url, durability), migrations)
