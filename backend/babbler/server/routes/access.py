"""``GET /api/access``: what this server asks of its clients (public)."""

from __future__ import annotations

from fastapi import APIRouter

from babbler.server.deps import SettingsDep, StoreDep
from babbler.server.models import AccessInfo, LimitsPublic

router = APIRouter(prefix="/api", tags=["access"])


@router.get("/access")
def access_info(settings: SettingsDep, store: StoreDep) -> AccessInfo:
    """Whether tokens are required, whether anyone may create a robot, and the server's limits.

    A page reads this first: where ``tokens_required`` is true it must have the robot's token
    (from the join link ``/?robot=ID&token=…``, or from creating the robot) and send it with
    every request about the robot and in its socket's Hello.
    """
    return AccessInfo(
        tokens_required=settings.tokens_required, open_creation=settings.creation_open,
        robots=store.count_robots(),
        limits=LimitsPublic(
            max_robots=settings.max_robots, max_connections=settings.max_connections,
            max_connections_per_robot=settings.max_connections_per_robot,
            max_message_bytes=settings.max_message_bytes, max_messages_per_second=settings.max_messages_per_second,
            max_brain_file_bytes=settings.max_brain_file_bytes, reconnect_grace=settings.reconnect_grace),
    )
