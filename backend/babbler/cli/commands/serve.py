"""``babbler serve``: start the web app.

At start it prints where it listens, what access it demands and the host token:

- bound to a loopback address (the default, 127.0.0.1): one person at home; tokens are
  optional (a request without one passes; a token that is sent is still checked);
- bound to any other address (``--host 0.0.0.0``, ``make run HOST=0.0.0.0``): a classroom;
  tokens are mandatory — each robot opens with its own token (its join link), the host
  view with the host token (the printed link ``/?view=host#token=…`` opens the host page).

The host token is ``BABBLER_HOST_TOKEN`` when set (it then survives restarts), else a new
random one each start. ``BABBLER_REQUIRE_TOKENS=true|false`` overrides the choice above.
"""

from __future__ import annotations

import argparse
import logging
import secrets
import socket
import sys
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from babbler.server.settings import Settings


def register(commands: argparse._SubParsersAction) -> None:
    parser = commands.add_parser("serve", help="start the web app (binds 127.0.0.1:8000 by default)")
    parser.add_argument("--host", default=None, help="interface to bind (default 127.0.0.1; any other address "
                        "makes tokens mandatory)")
    parser.add_argument("--port", type=int, default=None, help="TCP port (default 8000)")
    parser.add_argument("--db", default=None, help="SQLite database file (default data/babbler.sqlite3), or a "
                        "postgresql://user:password@host/database URL shared by several instances "
                        "(docs/deployment.md)")
    parser.set_defaults(func=run)


def _lan_address() -> str | None:
    """This machine's address on its local network, as students would type it (None if unknown)."""
    try:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
            probe.connect(("10.255.255.255", 1))  # no packet is sent: this only picks the outgoing interface
            return str(probe.getsockname()[0])
    except OSError:
        return None


def limit_malloc_arenas(arenas: int) -> bool:
    """Ask glibc's malloc for at most ``arenas`` arenas (``mallopt(M_ARENA_MAX, n)``), before the server's
    threads start; False where there is no glibc (or ``arenas`` is 0) and nothing was changed."""
    if arenas <= 0 or not sys.platform.startswith("linux"):
        return False
    import ctypes

    try:
        libc = ctypes.CDLL("libc.so.6")
        return bool(libc.mallopt(ctypes.c_int(-8), ctypes.c_int(arenas)))  # -8 is M_ARENA_MAX in <malloc.h>
    except (OSError, AttributeError):
        return False


def access_lines(settings: Settings, host_token: str, token_from_env: bool) -> list[str]:
    """What ``babbler serve`` prints about access."""
    from babbler.server.access import class_token

    host, port = settings.host, settings.port
    lines = []
    if settings.tokens_required:
        where = "a loopback address" if settings.loopback else "reachable from other machines"
        lines.append(f"Access: TOKENS REQUIRED ({host} is {where}): each robot opens only with its own token "
                     "(its join link /?robot=ID&token=...); the host view, the robot list and import need the "
                     "host token.")
        lan = _lan_address() if host in ("0.0.0.0", "::") else None
        page = f"http://{lan or host}:{port}/"
        if settings.creation_open:
            if lan:
                lines.append(f"Students open {page}")
        else:
            lines.append(f"Students create their robots from the class join link: {page}#token={class_token(host_token)}")
    elif settings.loopback:
        lines.append(f"Access: loopback only ({host}): tokens are optional here (a request without a token "
                     "acts as the host; a token that is sent is still checked). Bind another address "
                     "(--host 0.0.0.0) for a classroom: tokens then become mandatory.")
    else:
        lines.append(f"WARNING: tokens are NOT required although {host} is reachable from other machines "
                     "(BABBLER_REQUIRE_TOKENS=false): anyone on the network can act on any robot.")
    kept = "from BABBLER_HOST_TOKEN" if token_from_env else "new this start; set BABBLER_HOST_TOKEN to keep one"
    lines.append(f"Host token: {host_token}  ({kept})")
    shown = (_lan_address() or "127.0.0.1") if host in ("0.0.0.0", "::") else host
    lines.append(f"Host page (the projector): http://{shown}:{port}/?view=host#token={host_token}")
    lines.append(f"Host view API: GET http://{host}:{port}/api/host/robots and the socket /ws/host "
                 "(Authorization: Bearer <host token>)")
    return lines


def bind_socket(host: str, port: int) -> socket.socket:
    """A listening TCP socket on ``host:port`` (what uvicorn would bind), before anything is printed.

    Raises:
        OSError: the port is taken, or the address is not this machine's.
    """
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind((host, port))
        sock.listen(2048)
    except OSError:
        sock.close()
        raise
    sock.set_inheritable(True)
    return sock


def bind_error_text(host: str, port: int, error: OSError) -> str:
    """What ``babbler serve`` says when it cannot listen on ``host:port``."""
    import errno

    if error.errno == errno.EADDRINUSE:
        return (f"babbler serve: port {port} on {host} is already in use (another babbler serve, or another "
                f"program). Stop it, or choose another port: babbler serve --port {port + 1}")
    return f"babbler serve: cannot listen on {host}:{port}: {error.strerror or error}"


def run(args: argparse.Namespace) -> int:
    import uvicorn
    from sqlalchemy.engine import make_url

    from babbler.server.app import create_app
    from babbler.server.settings import Settings

    database = {"database_url": args.db} if args.db and "://" in args.db else {"db_path": args.db}
    settings = Settings.from_env(host=args.host, port=args.port, **database)
    token_from_env = settings.host_token is not None
    if settings.host_token is None:
        settings = settings.model_copy(update={"host_token": secrets.token_urlsafe(32)})
    limit_malloc_arenas(settings.malloc_arenas)
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(levelname)s:     %(name)s: %(message)s"))
    babbler_log = logging.getLogger("babbler")
    babbler_log.addHandler(handler)
    babbler_log.setLevel(logging.INFO)
    babbler_log.propagate = False
    try:
        listening = bind_socket(settings.host, settings.port)
    except OSError as error:
        print(bind_error_text(settings.host, settings.port, error), file=sys.stderr, flush=True)
        return 2
    # The banner only once the port is ours.
    shown = settings.db_path if settings.database_url is None else make_url(settings.database_url).render_as_string()
    print(f"Babbler on http://{settings.host}:{settings.port}  (database {shown})", flush=True)
    for line in access_lines(settings, settings.host_token or "", token_from_env):
        print(line, flush=True)
    # No per-message deflate: the frames are mostly PCM audio, which deflate barely shrinks at a real CPU cost
    # (with thirty pages it was a sixth of the server's time). A message over ws_max_size closes the socket (1009).
    config = uvicorn.Config(create_app(settings), host=settings.host, port=settings.port, log_level="info",
                            ws_max_size=max(1024 * 1024, 4 * settings.max_message_bytes),
                            ws_per_message_deflate=False)
    uvicorn.Server(config).run(sockets=[listening])
    return 0
