"""The one family of Babbler's errors, sorted by what the caller did wrong.

Every error that Babbler raises on purpose derives from :class:`BabblerError` and carries a
message in plain words, written for the teacher or student who will read it (never a
traceback). The family is small; a module that needs its own name subclasses a member
(``store.NotFoundError`` is a :class:`NotFound`), so callers catch by meaning:

================  ==========================================================================
member            the caller …
================  ==========================================================================
InvalidInput      sent a bad value: wrong type, shape, range, NaN, unknown name (a ValueError)
  WrongType       … of the wrong type (also a TypeError)
  TooLarge        … too big: bytes, samples, items
  UnsafeFile      … a file that is corrupt, hostile or of the wrong kind
NotFound          asked for something that does not exist (also a LookupError)
Conflict          asked for something the current state forbids: a name taken, a robot full or busy
Unauthorized      sent no token where one is needed
Forbidden         sent a token that does not open what was asked
RateLimited       sent too much too fast
Unavailable       asked while a part is not there: the database, shared data, a stopped server
Internal          nothing wrong: Babbler broke its own contract (a bug)
================  ==========================================================================

Which HTTP status and WebSocket message each member becomes is decided in one place, the
server's :mod:`babbler.server.failures`; the command line prints the message
(:func:`babbler.cli.main`). Why this split: ``docs/decisions/errors.md``.
"""

from __future__ import annotations

__all__ = [
    "BabblerError",
    "Conflict",
    "Forbidden",
    "Internal",
    "InvalidInput",
    "NotFound",
    "RateLimited",
    "TooLarge",
    "Unauthorized",
    "Unavailable",
    "UnsafeFile",
    "WrongType",
]


class BabblerError(Exception):
    """Something Babbler refuses or cannot do, said in plain words.

    Parameters
    ----------
    message
        what went wrong and, where it helps, what to do instead; shown as written.
    """

    def __init__(self, message: str, *args: object) -> None:
        super().__init__(message, *args)

    @property
    def message(self) -> str:
        """The plain-words message (the first argument)."""
        return str(self.args[0])

    def __str__(self) -> str:
        return self.message


class InvalidInput(BabblerError, ValueError):
    """A value that is not acceptable: wrong range, shape, NaN, unknown name, bad text."""


class WrongType(InvalidInput, TypeError):
    """A value of the wrong type (a string where a number belongs)."""


class TooLarge(InvalidInput):
    """A value over a size limit: a message, a file, a list, an audio frame."""


class UnsafeFile(InvalidInput):
    """A file that is corrupt, hostile, or not of the kind or version expected."""


class NotFound(BabblerError, LookupError):
    """A robot, session, context, vowel or file that does not exist."""


class Conflict(BabblerError):
    """The request is well formed but the current state forbids it: a name taken, the robot limit
    reached, a robot with all its pages or live elsewhere, a brain that cannot answer."""


class Unauthorized(BabblerError):
    """No token where this server requires one."""


class Forbidden(BabblerError):
    """A token that does not open what was asked."""


class RateLimited(BabblerError):
    """More messages, audio or requests per second than allowed."""


class Unavailable(BabblerError):
    """A part the request needs is not there now: the database, the shared data, a started server."""


class Internal(BabblerError):
    """Babbler broke its own contract (a bug, not the caller's fault)."""
