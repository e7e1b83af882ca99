"""The FastAPI application factory."""

from __future__ import annotations

import asyncio
import secrets
from collections.abc import AsyncIterator, Callable
from concurrent.futures import ThreadPoolExecutor
from contextlib import asynccontextmanager
from pathlib import Path

from fastapi import FastAPI
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse

from babbler import __version__
from babbler.server import failures, routes, ws
from babbler.server.api_docs import render_docs
from babbler.server.board import SharedSnapshot
from babbler.server.access import Access
from babbler.server.assets import HashedAssets
from babbler.server.doorway import Doorway
from babbler.server.hosts import HostPolicy
from babbler.server.live import LiveHub
from babbler.server.metrics import Metrics
from babbler.server.profiling import ThreadProfiles
from babbler.server.security import RequestGuard, SecurityHeaders, redact_access_log
from babbler.server.settings import Settings
from babbler.store import open_store


_DESCRIPTION = """A classroom of developmental robots learning vowels from Good / None / Bad rewards.

**Access.** Creating a robot returns its secret token (once) and its join link
`/?robot={id}&token={token}`. Every route about one robot needs that token or the host token
(`Authorization: Bearer <token>`, or `?token=` for links); the robot list, brain import, new
tokens and the host view (`/api/host/*`, socket `/ws/host`) need the host token, which
`babbler serve` prints at start. A server bound to a loopback address does not require tokens
(`GET /api/access` says which); a token that is sent is always checked. Robot sockets
(`/ws/robots/{id}`) take the token in their Hello message: see `shared/protocol.schema.json`.
"""


def create_app(settings: Settings | None = None) -> FastAPI:
    """Build the app: ``/api/*`` routes, the robots' WebSocket at ``/ws/robots/{id}``, the host view's at
    ``/ws/host``, the API reference at ``/docs`` (script-free: :mod:`babbler.server.api_docs`) and its
    schema at ``/openapi.json``, and the built page at ``/``.

    The database (``settings.store_url``) is opened when the app starts (its lifespan) and
    closed when it stops, after every live robot has been checkpointed. The host token is
    ``settings.host_token`` or, when unset, a random one made here (``app.state.host_token``).
    """
    settings = settings or Settings.from_env()
    host_token = settings.host_token or secrets.token_urlsafe(32)
    metrics = Metrics()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        profiles = ThreadProfiles() if settings.profile_to is not None else None
        if profiles is not None:
            profiles.enable_here()  # the event loop's thread
        workers = ThreadPoolExecutor(max_workers=settings.worker_threads, thread_name_prefix="babbler-worker",
                                     initializer=None if profiles is None else profiles.enable_here)
        asyncio.get_running_loop().set_default_executor(workers)
        store = await asyncio.to_thread(open_store, settings.store_url, durability=settings.durability)
        app.state.store = store
        app.state.hub = LiveHub(store, settings, metrics)
        app.state.board = SharedSnapshot(app.state.hub, store, settings.host_curve_points,
                                         settings.host_update_seconds)
        app.state.access = Access(store, settings, host_token)
        try:
            yield
        finally:
            await app.state.hub.close_all()
            store.close()
            app.state.hub = app.state.store = app.state.access = app.state.board = None
            workers.shutdown(wait=False, cancel_futures=True)
            if profiles is not None and settings.profile_to is not None:
                profiles.dump(settings.profile_to)

    # /docs is ours (api_docs): FastAPI's Swagger UI loads its scripts from a CDN.
    app = FastAPI(title="Babbler", version=__version__, description=_DESCRIPTION, docs_url=None,
                  redoc_url=None, lifespan=lifespan)
    app.state.settings = settings
    app.state.host_token = host_token
    app.state.metrics = metrics
    app.state.hosts = HostPolicy.from_settings(settings)
    app.state.doorway = Doorway(settings)
    app.state.store = app.state.hub = app.state.access = None
    app.add_middleware(RequestGuard, policy=app.state.hosts)
    app.add_middleware(SecurityHeaders)  # added last, so outermost: the guard's refusals get the headers
    redact_access_log()

    failures.install(app)  # the error family's statuses, in one place

    @app.get("/api/health", tags=["health"])
    def health() -> dict[str, str]:
        """Liveness: the server answers and knows its version."""
        return {"status": "ok", "version": __version__}

    @app.get("/docs", include_in_schema=False)
    def docs() -> HTMLResponse:
        return HTMLResponse(render_docs(app.openapi()))

    routes.include_all(app)
    app.include_router(ws.router)
    _serve_page(app, settings.frontend_dist)
    return app


def _serve_page(app: FastAPI, dist: Path) -> None:
    """Serve the built web page (``npm run build`` → ``frontend/dist``), or say that it is missing.

    - ``/`` → ``index.html`` (revalidated on every load, so a rebuilt page shows at once);
    - ``/assets/*`` → Vite's hashed bundles, the capture worklet included: cached for a year, gzip
      from the build's precompressed twins (:mod:`babbler.server.assets`);
    - ``/<name>`` → each other top-level file of ``dist`` (Vite copies ``frontend/public/`` there,
      e.g. ``favicon.svg``). The list is read once, when the app is built.
    """
    if not (dist / "index.html").is_file():

        @app.get("/", include_in_schema=False)
        def index_missing() -> JSONResponse:
            return JSONResponse(
                {"error": "the web page is not built; run `make install` (or `npm run build` in frontend/)"},
                status_code=503,
            )

        return

    @app.get("/", include_in_schema=False)
    def index() -> FileResponse:
        return FileResponse(dist / "index.html", headers={"Cache-Control": "no-cache"})

    app.mount("/assets", HashedAssets(directory=dist / "assets", check_dir=False), name="assets")
    for path in sorted(dist.iterdir()):
        if path.is_file() and path.name != "index.html":
            app.add_api_route(f"/{path.name}", _file_endpoint(path), methods=["GET", "HEAD"], include_in_schema=False)


def _file_endpoint(path: Path) -> Callable[[], FileResponse]:
    def serve() -> FileResponse:
        return FileResponse(path)

    return serve
