"""The host view's REST side (host token): every robot with its curve, and the server's metrics.

Its live side is the socket ``/ws/host`` (:mod:`babbler.server.ws_host`), which sends the same
:class:`~babbler.server.models.HostSnapshot` every second.
"""

from __future__ import annotations

from fastapi import APIRouter, Query

from babbler.server import board
from babbler.server.deps import AccessDep, HostAccess, HubDep, MetricsDep, SettingsDep, StoreDep
from babbler.server.models import ClassLink, HostSnapshot, ServerMetrics

router = APIRouter(prefix="/api/host", tags=["host"], responses={
    401: {"description": "no token, and this server requires the host token"},
    403: {"description": "the token is not the host token"}})


@router.get("/robots")
async def host_robots(store: StoreDep, hub: HubDep, settings: SettingsDep, _: HostAccess) -> HostSnapshot:
    """Every robot, oldest first: live or not, ticks, contexts, reward balance and counts, and its curve
    (reward balance and distance over its newest ticks, for a sparkline)."""
    return await board.snapshot(hub, store, settings.host_curve_points)


@router.get("/metrics")
def host_metrics(hub: HubDep, metrics: MetricsDep, _: HostAccess,
                 window: float | None = Query(None, gt=0, le=86_400, description="seconds of timings to summarise "
                                              "(default: every sample kept)")) -> ServerMetrics:
    """Tick, state and reward timings (p50/p99/max), limits hit, access refusals, memory."""
    return ServerMetrics(**metrics.summary(window), robots_live=sum(1 for s in hub.sessions.values() if s.peers),
                         connections=hub.connections)


@router.get("/class-link")
def class_link(access: AccessDep, _: HostAccess) -> ClassLink:
    """The class join link to hand out (where creating a robot needs a token, it is the students' way in).

    In the fragment (``#token=``), which the browser never sends, so no log keeps it.
    """
    return ClassLink(token=access.class_token, join_path=f"/#token={access.class_token}")
