"""Which names this server answers to (the ``Host`` header) and which pages may call it (``Origin``).

A DNS-rebinding page is served from the attacker's name (``rebind.attacker.test``), which
then resolves to this machine: the browser counts the server as the page's own origin, and
every request it sends says ``Host: rebind.attacker.test``. Comparing the ``Origin`` with the
``Host`` therefore proves nothing; both are checked against one list instead, made once from
the settings (:class:`HostPolicy`):

- the loopback names, always: ``localhost``, ``127.0.0.1`` (any of 127.0.0.0/8) and ``[::1]``;
- :attr:`Settings.public_names <babbler.server.settings.Settings.public_names>`, the names a
  classroom reaches the server by (``BABBLER_PUBLIC_NAMES``, comma-separated);
- the bound address itself when it is a specific one, and any IP address when the server is
  bound to every interface (``0.0.0.0``, ``::``): the join links ``babbler serve`` prints use
  the machine's LAN address. An IP address cannot be rebound — a browser sends it as the Host
  only to the page that was served from that address.

An ``Origin`` passes when it is one of :attr:`Settings.allowed_origins` (exactly), or when it
is ``http``/``https`` with a host on the list and either the server's port or the scheme's
default one (a reverse proxy in front: ``https://babbler.school.example``). Another port on
the same machine is another site (a development server, another program's page): list it in
``allowed_origins`` to let it in (``BABBLER_ALLOWED_ORIGINS=http://127.0.0.1:5173`` for ``vite``).
"""

from __future__ import annotations

import ipaddress
from dataclasses import dataclass
from urllib.parse import urlsplit

from babbler.server.settings import Settings

__all__ = ["LOOPBACK_NAMES", "HostPolicy", "host_name"]

LOOPBACK_NAMES = ("localhost", "127.0.0.1", "::1")
_WILDCARDS = ("0.0.0.0", "::", "")
_DEFAULT_PORTS = {"http": 80, "https": 443}


def host_name(authority: str | None) -> str | None:
    """The host part of a ``Host`` header or URL authority, lower case, without brackets, port or
    trailing dot; None when it is missing or malformed (a bad port, user info)."""
    if not authority or "@" in authority or any(c.isspace() for c in authority):
        return None
    try:
        parsed = urlsplit(f"//{authority}")
        _ = parsed.port  # raises on a port that is not a number in range
    except ValueError:
        return None
    name = (parsed.hostname or "").rstrip(".")
    return name or None


def _ip(name: str) -> ipaddress.IPv4Address | ipaddress.IPv6Address | None:
    try:
        return ipaddress.ip_address(name)
    except ValueError:
        return None


@dataclass(frozen=True)
class HostPolicy:
    """The host allow-list and origin rule of one server (see the module docstring).

    Attributes:
        names: host names allowed in ``Host`` and ``Origin`` (lower case, no brackets).
        any_address: whether every IP address is allowed too (a server bound to all interfaces).
        origins: origins allowed besides those on a listed host (``scheme://host[:port]``).
        port: the server's own port (an origin on a listed host may use it or its scheme's default).
    """

    names: frozenset[str]
    any_address: bool
    origins: frozenset[str]
    port: int

    @classmethod
    def from_settings(cls, settings: Settings) -> "HostPolicy":
        bound = settings.host.strip().strip("[]").lower()
        names = set(LOOPBACK_NAMES) | {name for name in settings.public_names}
        if bound not in _WILDCARDS:
            names.add(bound)
        return cls(frozenset(names), bound in _WILDCARDS, frozenset(settings.allowed_origins), settings.port)

    def name_allowed(self, name: str | None) -> bool:
        """Whether ``name`` (a bare host name, see :func:`host_name`) is one of this server's."""
        if name is None:
            return False
        if name in self.names:
            return True
        address = _ip(name)
        return address is not None and (address.is_loopback or self.any_address)

    def host_allowed(self, host: str | None) -> bool:
        """Whether a request's ``Host`` header names this server."""
        return self.name_allowed(host_name(host))

    def origin_allowed(self, origin: str | None) -> bool:
        """Whether a browser page at ``origin`` may call this server; None (no header: not a browser) may."""
        if origin is None:
            return True
        origin = origin.strip().rstrip("/").lower()
        if origin in self.origins:
            return True
        scheme, _, authority = origin.partition("://")
        if scheme not in _DEFAULT_PORTS or "/" in authority or not self.name_allowed(host_name(authority)):
            return False
        port = urlsplit(f"//{authority}").port  # well-formed: host_name() checked it
        return port is None or port in (self.port, _DEFAULT_PORTS[scheme])
