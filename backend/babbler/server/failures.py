"""Where the error family (:mod:`babbler.errors`) meets the clients: the one table of HTTP statuses, the
one table of WebSocket error codes and close codes, and the app's exception handlers.

A route or a socket raises the member that says what the caller did wrong and never picks a
status itself; :func:`http_status`, :func:`socket_code` and :func:`close_code` find the nearest
entry of the error's class (its own, else its closest base's). Every REST error answers
``{"detail": "<message>"}``, FastAPI's shape, with the security headers of every response
(:class:`~babbler.server.security.SecurityHeaders` wraps the handlers); a 401 or 403 also
names the ``Bearer`` scheme. The client reads the message and never a traceback: an
:class:`~babbler.errors.Internal` error is logged with its traceback here.
"""

from __future__ import annotations

import logging
from typing import TypeVar

from fastapi import FastAPI, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse

from babbler.errors import (
    BabblerError,
    Conflict,
    Forbidden,
    Internal,
    InvalidInput,
    NotFound,
    RateLimited,
    TooLarge,
    Unauthorized,
    Unavailable,
    UnsafeFile,
)
from babbler.server.protocol import AudioFrameError, ErrorMessage

__all__ = ["CLOSE_CODES", "HTTP_STATUS", "SOCKET_CODES", "UnsupportedMediaType", "close_code", "http_status",
           "install", "socket_code", "socket_message"]

log = logging.getLogger(__name__)
_V = TypeVar("_V")


class UnsupportedMediaType(InvalidInput):
    """A request body sent as another media type than the route reads."""


HTTP_STATUS: dict[type[BabblerError], int] = {
    BabblerError: 500,
    InvalidInput: 400,
    UnsafeFile: 400,
    TooLarge: 413,
    UnsupportedMediaType: 415,
    Unauthorized: 401,
    Forbidden: 403,
    NotFound: 404,
    Conflict: 409,
    RateLimited: 429,
    Unavailable: 503,
    Internal: 500,
}
"""The HTTP status of each member; a subclass takes its nearest base's."""

SOCKET_CODES: dict[type[BabblerError], str] = {
    BabblerError: "internal",
    InvalidInput: "bad_message",
    AudioFrameError: "bad_audio",
    TooLarge: "too_large",
    RateLimited: "rate_limited",
    Unauthorized: "refused",
    Forbidden: "refused",
    NotFound: "refused",
    Conflict: "refused",
    Unavailable: "internal",
    Internal: "internal",
}
"""The :class:`~babbler.server.protocol.ErrorMessage` code of each member."""

CLOSE_POLICY = 1008
CLOSE_PROTOCOL = 1002
CLOSE_FULL = 1013
CLOSE_SERVER_ERROR = 1011
CLOSE_NO_TOKEN = 4401
CLOSE_WRONG_TOKEN = 4403
CLOSE_UNKNOWN_ROBOT = 4404

CLOSE_CODES: dict[type[BabblerError], int | None] = {
    BabblerError: None,
    Unauthorized: CLOSE_NO_TOKEN,
    Forbidden: CLOSE_WRONG_TOKEN,
    NotFound: CLOSE_UNKNOWN_ROBOT,
    Conflict: CLOSE_FULL,  # a full or busy robot or server: try again later
    RateLimited: CLOSE_POLICY,
    Unavailable: CLOSE_SERVER_ERROR,
    Internal: CLOSE_SERVER_ERROR,
}
"""The close code of a socket refused for each member; None: the socket carries on (the error
is answered and the message dropped)."""


def _nearest(error: BaseException, table: dict[type[BabblerError], _V]) -> _V:
    for cls in type(error).__mro__:
        if cls in table:
            return table[cls]
    return table[BabblerError]


def http_status(error: BabblerError) -> int:
    """The HTTP status that answers ``error``."""
    return _nearest(error, HTTP_STATUS)


def socket_code(error: BabblerError) -> str:
    """The ``ErrorMessage.code`` that tells a page about ``error``."""
    return _nearest(error, SOCKET_CODES)


def close_code(error: BabblerError) -> int | None:
    """The close code of a socket refused with ``error`` (None: it is not closed)."""
    return _nearest(error, CLOSE_CODES)


def socket_message(error: BabblerError) -> ErrorMessage:
    """The WebSocket message that tells a page about ``error``."""
    return ErrorMessage(code=socket_code(error), message=_shown(error.message))  # type: ignore[arg-type]


async def _babbler_error(request: Request, error: Exception) -> JSONResponse:
    assert isinstance(error, BabblerError)
    status = http_status(error)
    if status >= 500:
        log.error("%s %s answered %d: %s", request.method, request.url.path, status, error,
                  exc_info=isinstance(error, Internal))
    headers = {"WWW-Authenticate": "Bearer"} if status in (401, 403) else None
    return JSONResponse({"detail": _shown(error.message)}, status_code=status, headers=headers)


async def _invalid_request(request: Request, error: Exception) -> JSONResponse:
    """FastAPI's 422 for a request that its models refuse, with text that JSON cannot carry (a lone
    surrogate the client sent) escaped."""
    assert isinstance(error, RequestValidationError)
    return JSONResponse({"detail": _encodable(jsonable_encoder(error.errors()))}, status_code=422)


def _shown(text: str) -> str:
    return text.encode("utf-8", "backslashreplace").decode("utf-8")


def _encodable(value: object) -> object:
    if isinstance(value, str):
        return _shown(value)
    if isinstance(value, list):
        return [_encodable(item) for item in value]
    if isinstance(value, dict):
        return {_encodable(key): _encodable(item) for key, item in value.items()}
    return value


def install(app: FastAPI) -> None:
    """Register the handlers on a FastAPI ``app``: the family's errors, and FastAPI's 422."""
    app.add_exception_handler(BabblerError, _babbler_error)
    app.add_exception_handler(RequestValidationError, _invalid_request)
