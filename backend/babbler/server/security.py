"""Security headers on every HTTP response, the host and cross-site checks of every request, and
tokens kept out of the access log.

:class:`RequestGuard` (a plain ASGI middleware, inside :class:`SecurityHeaders` so that its
refusals carry the headers too) checks every request and socket before any route sees it:

- ``Host`` must name this server (:class:`~babbler.server.hosts.HostPolicy`): otherwise 421
  (a socket is closed with code 1008 before it is accepted, which a browser sees as a failed
  handshake). This defeats DNS rebinding;
- a state-changing request (``POST``, ``PUT``, ``PATCH``, ``DELETE``) must not come from
  another site: a ``Sec-Fetch-Site`` other than ``same-origin`` or ``none`` (typed in the
  address bar), or an ``Origin`` the policy refuses, gets 403. A request without either
  header is not from a browser, and passes;
- a state-changing request may not carry a form or plain text (the body types a cross-site
  ``<form>`` or a preflight-free ``fetch`` can send): 415. No route takes them; each route
  checks for the one type it reads (JSON, or a brain file's ``application/octet-stream``);
- any other body of a state-changing request is read here, at most :data:`MAX_JSON_BODY_BYTES`
  (a larger one, declared or sent, gets 413 before a route parses it): the largest JSON a route
  takes, a class of 100 names of 100 characters, is some 120 KB even with every character
  escaped. A brain file's body is bounded by its route (``max_brain_file_bytes``).

:class:`SecurityHeaders` (a plain ASGI middleware) sets, on every response of the app:

- ``Content-Security-Policy``: :data:`PAGE_POLICY` — scripts only from the server's own
  origin (no inline script, no eval), so an injected ``<script>`` never runs; sockets to
  ``ws:``/``wss:``; audio and workers from ``blob:`` (the page's generated sounds);
  ``frame-ancestors 'none'`` (no framing) and ``base-uri 'none'``. ``style-src`` also allows
  inline styles, and only styles: plotly applies inline styles when it draws a chart, which
  ``style-src 'self'`` blocks (checked in Chromium: "Applying inline style violates the
  following Content Security Policy directive", from plotly.min.js, and the end-to-end tests
  fail on it). The page's worklet module comes from ``/assets`` (``script-src 'self'``).
  The API reference ``/docs`` (:mod:`babbler.server.api_docs`) runs no script and gets the
  same policy;
- ``X-Content-Type-Options: nosniff``, ``Referrer-Policy: no-referrer`` (a join link's token
  never leaks in a Referer), ``X-Frame-Options: DENY``;

and answers an unhandled error with a JSON 500 that carries them too (then lets the error
reach the server's log).

:func:`redact_access_log` rewrites ``token=<secret>`` in uvicorn's access log lines as
``token=…`` (a token may ride on a URL, see :mod:`babbler.server.access`), whatever the case
or percent-encoding of the parameter's name (``?%74oken=`` is ``?token=`` to the server).
"""

from __future__ import annotations

import json
import logging
import re
from typing import Any
from urllib.parse import unquote_plus

from starlette.datastructures import Headers, MutableHeaders
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from babbler.server.hosts import HostPolicy

__all__ = ["MAX_JSON_BODY_BYTES", "PAGE_POLICY", "RequestGuard", "SecurityHeaders", "media_type",
           "redact_access_log"]

PAGE_POLICY = ("default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; "
               "connect-src 'self' ws: wss:; img-src 'self' data: blob:; media-src 'self' blob:; "
               "worker-src 'self' blob:; frame-ancestors 'none'; base-uri 'none'")
_FIXED = {
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
    "X-Frame-Options": "DENY",
}
_QUERY = re.compile(r"\?[^#\s\"]*")


class SecurityHeaders:
    """ASGI middleware: the security headers above on every HTTP response."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        started = False

        async def send_with_headers(message: Message) -> None:
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
                headers = MutableHeaders(scope=message)
                headers["Content-Security-Policy"] = PAGE_POLICY
                for name, value in _FIXED.items():
                    headers[name] = value
            await send(message)

        try:
            await self.app(scope, receive, send_with_headers)
        except Exception:
            # The server's own error page would go out without the headers: answer first, then let
            # the error reach the server's log.
            if not started:
                await _answer(send_with_headers, 500, "the server failed to handle this request")
            raise


UNSAFE_METHODS = frozenset({"POST", "PUT", "PATCH", "DELETE"})
FORM_TYPES = frozenset({"application/x-www-form-urlencoded", "multipart/form-data", "text/plain"})
SAME_SITE_FETCHES = frozenset({"same-origin", "none"})
CLOSE_POLICY = 1008
MAX_JSON_BODY_BYTES = 256 * 1024
BRAIN_FILE_TYPE = "application/octet-stream"


def media_type(content_type: str | None) -> str | None:
    """The media type of a ``Content-Type`` header, lower case without parameters (None: no header)."""
    if content_type is None:
        return None
    return content_type.split(";", 1)[0].strip().lower()


class RequestGuard:
    """ASGI middleware: the host, cross-site and form checks above on every request and socket.

    Args:
        app: the application it guards.
        policy: the names and origins of this server.
    """

    def __init__(self, app: ASGIApp, policy: HostPolicy) -> None:
        self.app = app
        self.policy = policy

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        headers = Headers(scope=scope)
        refusal = self._refusal(scope, headers)
        if refusal is None and _bounded(scope, headers):
            replay = await _read_body(receive, headers)
            if replay is None:
                refusal = 413, f"a request body may have at most {MAX_JSON_BODY_BYTES} bytes"
            else:
                receive = replay
        if refusal is None:
            await self.app(scope, receive, send)
        elif scope["type"] == "websocket":
            await send({"type": "websocket.close", "code": CLOSE_POLICY, "reason": refusal[1]})
        else:
            await _answer(send, *refusal)

    def _refusal(self, scope: Scope, headers: Headers) -> tuple[int, str] | None:
        """(status, reason) when the request is refused, else None."""
        if not self.policy.host_allowed(headers.get("host")):
            return 421, "this server does not answer to that host name (see BABBLER_PUBLIC_NAMES)"
        if scope["type"] != "http" or scope.get("method") not in UNSAFE_METHODS:
            return None
        fetch_site = headers.get("sec-fetch-site")
        if fetch_site is not None and fetch_site.strip().lower() not in SAME_SITE_FETCHES:
            return 403, f"a {fetch_site} request may not change anything here"
        if not self.policy.origin_allowed(headers.get("origin")):
            return 403, "requests from that origin may not change anything here"
        if media_type(headers.get("content-type")) in FORM_TYPES:
            return 415, "this server takes no forms or plain text: send JSON or a brain file"
        return None


def _bounded(scope: Scope, headers: Headers) -> bool:
    """Whether the request's body is read (and bounded) here: a state-changing request's, unless it is a brain file."""
    return (scope["type"] == "http" and scope.get("method") in UNSAFE_METHODS
            and media_type(headers.get("content-type")) != BRAIN_FILE_TYPE)


async def _read_body(receive: Receive, headers: Headers) -> Receive | None:
    """A ``receive`` that replays the whole body, read now; None when it is over :data:`MAX_JSON_BODY_BYTES`
    (a declared ``Content-Length`` over it is refused unread)."""
    declared = headers.get("content-length", "")
    if declared.strip().isdigit() and int(declared) > MAX_JSON_BODY_BYTES:
        return None
    chunks: list[bytes] = []
    size, more = 0, True
    while more:
        message = await receive()
        if message["type"] != "http.request":  # the client left: the app sees that
            return _replaying(message, receive)
        chunk = message.get("body", b"")
        size += len(chunk)
        if size > MAX_JSON_BODY_BYTES:
            return None
        chunks.append(chunk)
        more = message.get("more_body", False)
    return _replaying({"type": "http.request", "body": b"".join(chunks), "more_body": False}, receive)


def _replaying(first: Message, receive: Receive) -> Receive:
    """A ``receive`` that answers ``first`` once, then what ``receive`` answers."""
    pending = [first]

    async def replay() -> Message:
        return pending.pop() if pending else await receive()
    return replay


async def _answer(send: Send, status: int, reason: str) -> None:
    body = json.dumps({"detail": reason}).encode()
    await send({"type": "http.response.start", "status": status,
                "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode())]})
    await send({"type": "http.response.body", "body": body})


class _RedactTokens(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        if isinstance(record.args, tuple):
            record.args = tuple(_redact(arg) for arg in record.args)
        elif isinstance(record.msg, str):
            record.msg = _redact(record.msg)
        return True


def _redact(value: Any) -> Any:
    return _QUERY.sub(_redact_query, value) if isinstance(value, str) else value


def _redact_query(match: re.Match[str]) -> str:
    """The query with the value of every parameter named ``token`` once decoded (``%74oken``, ``TOKEN``) as …"""
    pairs = match.group(0)[1:].split("&")
    for index, pair in enumerate(pairs):
        key, equals, _ = pair.partition("=")
        if equals and unquote_plus(key).strip().lower() == "token":
            pairs[index] = f"{key}=…"
    return "?" + "&".join(pairs)


def redact_access_log() -> None:
    """Install the token-redacting filter on uvicorn's access logger (once)."""
    access = logging.getLogger("uvicorn.access")
    if not any(isinstance(f, _RedactTokens) for f in access.filters):
        access.addFilter(_RedactTokens())
