"""REST routers, one small ``APIRouter`` per resource, gathered by :func:`include_all`."""

from __future__ import annotations

from fastapi import FastAPI

from babbler.server.routes import access, catalog, gallery, host, robots, sessions, vowels


def include_all(app: FastAPI) -> None:
    """Register every REST router on ``app`` (all under ``/api``)."""
    for module in (access, catalog, robots, sessions, gallery, vowels, host):
        app.include_router(module.router)
