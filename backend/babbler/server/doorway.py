"""How many sockets one client address may hold: waiting for their Hello, and open after it.

A socket that has not said Hello proves nothing about who opened it, so it may not hold one
of the server's :attr:`~babbler.server.settings.Settings.max_connections` slots: it waits in
the doorway, for at most :attr:`~babbler.server.settings.Settings.hello_timeout` seconds, and
the doorway holds at most :attr:`~babbler.server.settings.Settings.max_waiting_sockets` of
them, :attr:`~babbler.server.settings.Settings.max_waiting_per_address` per client address.
Past its Hello (and its token check) a socket takes a slot, and one address may hold
:attr:`~babbler.server.settings.Settings.max_connections_per_address` slots at most.

So a stranger on the classroom network, from one address, ties up a few waiting places for a
few seconds each and no slot at all, and a student with a class join link cannot fill the
server alone. Loopback clients are not limited per address: on a loopback server every page
is one, and a program on this machine can reach the server without a browser anyway. (Behind
a reverse proxy on this machine, every client is the proxy: start uvicorn with
``--proxy-headers`` so that the client's own address is used.)
"""

from __future__ import annotations

from collections import Counter
from typing import NamedTuple

from babbler.server.settings import Settings, is_loopback

__all__ = ["Doorway", "Refusal"]


class Refusal(NamedTuple):
    """Why a socket may not wait or open: the limit (a :data:`~babbler.server.metrics.LIMIT_SETTINGS` name)
    and what to tell the page."""

    limit: str
    reason: str


class Doorway:
    """Per-address counts of waiting and open sockets (see the module docstring). Not thread-safe:
    used from the event loop only."""

    def __init__(self, settings: Settings) -> None:
        self.max_waiting = settings.max_waiting_sockets
        self.max_waiting_per_address = settings.max_waiting_per_address
        self.max_open_per_address = settings.max_connections_per_address
        self.waiting: Counter[str] = Counter()
        self.open: Counter[str] = Counter()

    def enter(self, address: str) -> Refusal | None:
        """Let a new socket from ``address`` wait for its Hello; why not, when it may not."""
        if sum(self.waiting.values()) >= self.max_waiting:
            return Refusal("waiting", f"{self.max_waiting} connections are waiting for their hello; "
                           "try again in a few seconds")
        return _count(self.waiting, address, self.max_waiting_per_address, Refusal(
            "waiting_per_address", f"{self.max_waiting_per_address} connections from {address} are waiting for "
            "their hello"))

    def leave(self, address: str) -> None:
        """The socket from ``address`` said Hello, or was closed, or gave up."""
        _decrement(self.waiting, address)

    def admit(self, address: str) -> Refusal | None:
        """Count an open socket of ``address`` (past its Hello); why not, when it may not open."""
        return _count(self.open, address, self.max_open_per_address, Refusal(
            "connections_per_address", f"{address} has its maximum of {self.max_open_per_address} open connections"))

    def release(self, address: str) -> None:
        """An open socket of ``address`` closed."""
        _decrement(self.open, address)


def _count(counts: Counter[str], address: str, cap: int, refusal: Refusal) -> Refusal | None:
    """Count one more for ``address`` unless it has ``cap`` already (loopback has no cap): ``refusal`` then."""
    if not is_loopback(address) and counts[address] >= cap:
        return refusal
    counts[address] += 1
    return None


def _decrement(counts: Counter[str], address: str) -> None:
    counts[address] -= 1
    if counts[address] <= 0:
        del counts[address]
