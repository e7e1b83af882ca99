"""The errors the store raises, each with a message that says what went wrong (members of
:mod:`babbler.errors`)."""

from __future__ import annotations

from babbler.errors import NotFound, Unavailable, UnsafeFile


class StoreError(Unavailable, RuntimeError):
    """The database cannot be used (not a SQLite file, a failed migration, …)."""


class SchemaVersionError(StoreError):
    """The database was written by a newer Babbler whose schema this build does not know."""


class NotFoundError(NotFound):
    """A robot, session, utterance, reward or checkpoint that does not exist (a LookupError)."""


class BrainFileError(UnsafeFile):
    """A brain file that cannot be imported; the message gives the reason (a ValueError)."""
