"""Dependencies of the routes, as typed aliases (``StoreDep``, ``HubDep``, ``SettingsDep``, ``RobotId``,
and the access checks ``RobotAccess``, ``HostAccess``, ``CreateAccess``; see :mod:`babbler.server.access`)."""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Path, Request
from fastapi.security import APIKeyQuery, HTTPAuthorizationCredentials, HTTPBearer

from babbler.errors import Unavailable
from babbler.server.access import Access, Decision
from babbler.server.live import LiveHub
from babbler.server.metrics import Metrics
from babbler.server.settings import Settings
from babbler.store import Store

SQLITE_MAX_ID = 2**63 - 1

RobotId = Annotated[int, Path(ge=0, le=SQLITE_MAX_ID, description="the robot's id")]

_bearer = HTTPBearer(auto_error=False, scheme_name="token", description=(
    "A robot's token (for that robot) or the host token (for everything). Optional when the server "
    "is bound to a loopback address (see GET /api/access)."))
_query = APIKeyQuery(name="token", auto_error=False, scheme_name="token_query", description=(
    "The same token as a query parameter, for links that cannot send headers (downloads, <audio>)."))


def get_settings(request: Request) -> Settings:
    return request.app.state.settings


def get_store(request: Request) -> Store:
    """The app's store, opened by the lifespan (503 when the app was built but not started)."""
    store = getattr(request.app.state, "store", None)
    if store is None:
        raise Unavailable("the database is not open: the app has not started")
    return store


def get_hub(request: Request) -> LiveHub:
    hub = getattr(request.app.state, "hub", None)
    if hub is None:
        raise Unavailable("the live robots are not running: the app has not started")
    return hub


def get_access(request: Request) -> Access:
    access = getattr(request.app.state, "access", None)
    if access is None:
        raise Unavailable("the server has not started")
    return access


def get_metrics(request: Request) -> Metrics:
    return request.app.state.metrics


def presented_token(bearer: Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)],
                    query: Annotated[str | None, Depends(_query)]) -> str | None:
    """The token of the request: ``Authorization: Bearer``, else ``?token=``, else None."""
    if bearer is not None and bearer.credentials:
        return bearer.credentials
    return query or None


TokenDep = Annotated[str | None, Depends(presented_token)]
AccessDep = Annotated[Access, Depends(get_access)]
MetricsDep = Annotated[Metrics, Depends(get_metrics)]


def _enforce(decision: Decision, metrics: Metrics, what: str, request: Request) -> str:
    if decision.grant is None:
        client = request.client.host if request.client else "?"
        metrics.refused(what, f"{request.method} {request.url.path} from {client}: {decision.reason}")
        raise decision.error()
    return decision.grant


def robot_access(robot_id: RobotId, token: TokenDep, access: AccessDep, metrics: MetricsDep,
                 request: Request) -> str:
    """The request may act on robot ``robot_id`` (its token, the host token, or no token on loopback)."""
    return _enforce(access.robot(robot_id, token), metrics, "robot", request)


def host_access(token: TokenDep, access: AccessDep, metrics: MetricsDep, request: Request) -> str:
    """The request carries the host token (or no token on loopback)."""
    return _enforce(access.host(token), metrics, "host", request)


def create_access(token: TokenDep, access: AccessDep, metrics: MetricsDep, request: Request) -> str:
    """The request may create a robot (anyone, unless creation is reserved to the host)."""
    return _enforce(access.create(token), metrics, "create", request)


SettingsDep = Annotated[Settings, Depends(get_settings)]
StoreDep = Annotated[Store, Depends(get_store)]
HubDep = Annotated[LiveHub, Depends(get_hub)]
RobotAccess = Annotated[str, Depends(robot_access)]
HostAccess = Annotated[str, Depends(host_access)]
CreateAccess = Annotated[str, Depends(create_access)]
