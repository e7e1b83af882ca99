"""Who may act on which robot: robot tokens, the host token, and what a loopback server relaxes.

**Robot tokens.** Creating a robot (``POST /api/robots``) or importing one returns its token,
once: :func:`new_token`, 32 random bytes as URL-safe base64 (43 characters). The database keeps
only its hash, ``sha256$<salt>$<digest>`` (:func:`hash_token`: a 16-byte random salt and the
SHA-256 of salt + token; a random 256-bit token needs no slow hash, and the salt keeps equal
tokens from having equal hashes). Checks compare digests with :func:`hmac.compare_digest`. The
host can issue a robot a new token (``POST /api/robots/{id}/token``), which voids the old one.

**The host token** is the teacher's: it opens the host view (every robot, ``/api/host/*`` and
``/ws/host``), the robot list, brain import, and any single robot (to help a student, or to
delete a robot). It is :attr:`Settings.host_token <babbler.server.settings.Settings.host_token>`
(``BABBLER_HOST_TOKEN``) or, when unset, a fresh random token each start, which ``babbler
serve`` prints. It is never stored.

**Presenting a token.** REST: ``Authorization: Bearer <token>``, or ``?token=<token>`` on the
URL (for links that cannot send headers: a download, an ``<audio>`` source; the server's access
log shows it as ``token=…``). WebSocket: the ``token`` field of the first message,
:class:`~babbler.server.protocol.Hello` (never in the socket's URL).

**The rule** (:meth:`Access.robot`, :meth:`Access.host`), the same for every route and socket:

1. a token that is presented is always checked: the host token opens everything; a robot's
   token opens that robot only; any other token is refused (403), also on loopback;
2. no token: refused (401) when tokens are required; allowed when they are not.

Tokens are required unless the server is bound to a loopback address (127.0.0.1, ::1,
localhost) — one person at home, whom nobody else can reach — or ``BABBLER_REQUIRE_TOKENS``
says otherwise. On loopback, *only* rule 2 is relaxed: requests without a token act as the
host would.

**Creating a robot** needs no token where tokens are not required. Where they are, it needs the
host token or the **class token** (:attr:`Access.class_token`), which the host hands out as the
class join link ``/#token=<class token>`` (``babbler serve`` prints it; ``GET
/api/host/class-link``): a student opening it creates their robot and gets its own token. The
class token opens nothing else — no robot, no host route. It is derived from the host token
(HMAC-SHA-256), so it changes with it and is never stored.
:attr:`~babbler.server.settings.Settings.open_creation` overrides either default.
"""

from __future__ import annotations

import base64
import hashlib
import hmac
import secrets
import threading
from dataclasses import dataclass
from typing import Literal

from babbler.errors import Forbidden, Unauthorized
from babbler.server.settings import Settings
from babbler.store import NotFoundError, Store

__all__ = ["MAX_TOKEN_CHARS", "Access", "Decision", "class_token", "hash_token", "join_path", "new_token",
           "token_matches"]

MAX_TOKEN_CHARS = 256
_SALT_BYTES = 16
_SCHEME = "sha256"
_CLASS_PURPOSE = b"babbler class join link"

Grant = Literal["host", "robot", "class", "open"]


def new_token() -> str:
    """A fresh secret: 32 random bytes, URL-safe base64 without padding (43 characters)."""
    return secrets.token_urlsafe(32)


def hash_token(token: str) -> str:
    """``sha256$<salt hex>$<digest hex>`` of ``token`` with a new random salt."""
    salt = secrets.token_bytes(_SALT_BYTES)
    digest = hashlib.sha256(salt + token.encode("utf-8")).hexdigest()
    return f"{_SCHEME}${salt.hex()}${digest}"


def token_matches(token: str, stored: str | None) -> bool:
    """Whether ``token`` is the one ``stored`` (a :func:`hash_token` value) was made from.

    False for a malformed or missing hash; the digests are compared in constant time.
    """
    if not stored or len(token) > MAX_TOKEN_CHARS:
        return False
    parts = stored.split("$")
    if len(parts) != 3 or parts[0] != _SCHEME:
        return False
    try:
        salt = bytes.fromhex(parts[1])
    except ValueError:
        return False
    digest = hashlib.sha256(salt + token.encode("utf-8")).hexdigest()
    return hmac.compare_digest(digest.encode("ascii"), parts[2].encode("ascii", "replace"))


def class_token(host_token: str) -> str:
    """The class token of ``host_token``: HMAC-SHA-256 of a fixed purpose, URL-safe base64 (43 characters)."""
    digest = hmac.new(host_token.encode("utf-8"), _CLASS_PURPOSE, hashlib.sha256).digest()
    return base64.urlsafe_b64encode(digest).rstrip(b"=").decode("ascii")


def join_path(robot_id: int, token: str) -> str:
    """The join link's path and query: the page opens robot ``robot_id`` with ``token``."""
    return f"/?robot={robot_id}&token={token}"


@dataclass(frozen=True)
class Decision:
    """The outcome of an access check.

    Attributes:
        grant: "host" (the host token), "robot" (that robot's token), "class" (the class token:
            creating only), "open" (no token on a server that does not require one), or None when
            refused.
        status: 401 (no token where one is required) or 403 (a wrong token) when refused.
        reason: what to tell the client when refused.
    """

    grant: Grant | None
    status: int = 200
    reason: str = ""

    @property
    def allowed(self) -> bool:
        return self.grant is not None

    def error(self) -> Unauthorized | Forbidden:
        """The refusal as an error of the family (:class:`Unauthorized` for 401, else :class:`Forbidden`)."""
        return Unauthorized(self.reason) if self.status == 401 else Forbidden(self.reason)


class Access:
    """The access checks of one server; robot token hashes are cached after their first read.

    Args:
        store: the database holding the robots' token hashes.
        settings: whether tokens are required (:attr:`Settings.tokens_required`).
        host_token: the host token in force.
    """

    def __init__(self, store: Store, settings: Settings, host_token: str) -> None:
        self.store = store
        self.required = settings.tokens_required
        self.open_creation = settings.creation_open
        self._host = host_token.encode("utf-8")
        self.class_token = class_token(host_token)
        self._class = self.class_token.encode("ascii")
        self._hashes: dict[int, str | None] = {}
        self._replaced: dict[int, set[str]] = {}  # hashes of tokens a newer one replaced (this run only)
        self._lock = threading.Lock()

    def is_host(self, token: str | None) -> bool:
        """Whether ``token`` is the host token (constant-time comparison)."""
        if token is None or len(token) > MAX_TOKEN_CHARS:
            return False
        return hmac.compare_digest(token.encode("utf-8"), self._host)

    def host(self, token: str | None) -> Decision:
        """May the bearer of ``token`` use the host view (and import, list every robot)?"""
        if self.is_host(token):
            return Decision("host")
        if token is not None:
            return Decision(None, 403, "this token is not the host token")
        if self.required:
            return Decision(None, 401, "the host token is required (babbler serve prints it at start)")
        return Decision("open")

    def create(self, token: str | None) -> Decision:
        """May the bearer of ``token`` create a robot? (The host token, the class token, or anyone where
        creation is open.)"""
        if self.open_creation:  # no token needed, so a token sent along (a robot's) is not checked
            return Decision("host" if self.is_host(token) else "open")
        if token is not None and len(token) <= MAX_TOKEN_CHARS and hmac.compare_digest(token.encode("utf-8"),
                                                                                      self._class):
            return Decision("class")
        decision = self.host(token)
        if decision.status == 401:
            return Decision(None, 401, "creating a robot here needs the class join link (the host has it)")
        return decision

    def robot(self, robot_id: int, token: str | None) -> Decision:
        """May the bearer of ``token`` act on robot ``robot_id``? (Blocking: may read the store.)

        A robot that does not exist opens to nobody but the host (and, without tokens, to
        everyone): the caller then answers "not found".
        """
        if self.is_host(token):
            return Decision("host")
        if token is None:
            if self.required:
                return Decision(None, 401, f"robot {robot_id} needs its token (from its join link)")
            return Decision("open")
        if token_matches(token, self._hash_of(robot_id)):
            return Decision("robot")
        with self._lock:
            replaced = list(self._replaced.get(robot_id, ()))
        if any(token_matches(token, old) for old in replaced):
            return Decision(None, 403, f"this join link for robot {robot_id} was replaced by a newer one: "
                                       "ask your teacher for the new link")
        return Decision(None, 403, f"this token does not open robot {robot_id}")

    def issue(self, robot_id: int) -> str:
        """A new token for the robot (its hash replaces any old one); returns the token itself."""
        token = new_token()
        hashed = hash_token(token)
        before = self._hash_of(robot_id)
        self.store.set_token_hash(robot_id, hashed)
        with self._lock:
            self._hashes[robot_id] = hashed
            if before is not None:  # its bearer is told that the link was replaced (until a restart)
                self._replaced.setdefault(robot_id, set()).add(before)
        return token

    def forget(self, robot_id: int) -> None:
        """Drop the cached hash (the robot was deleted)."""
        with self._lock:
            self._hashes.pop(robot_id, None)
            self._replaced.pop(robot_id, None)

    def _hash_of(self, robot_id: int) -> str | None:
        with self._lock:
            if robot_id in self._hashes:
                return self._hashes[robot_id]
        try:
            hashed = self.store.token_hash(robot_id)
        except NotFoundError:
            return None  # not cached: the robot may be created later
        with self._lock:
            self._hashes[robot_id] = hashed
        return hashed
