"""``GET /api/access``: what this server asks of its clients (public)."""

from __future__ import annotations

from fastapi import APIRouter

from babbler.server.deps import SettingsDep, StoreDep
from babbler.server.models import AccessInfo, LimitsPublic
from babbler.server.settings import Settings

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
        limits=limits_public(settings),
    )


def limits_public(settings: Settings) -> LimitsPublic:
    """The server's public limits, from its settings."""
    return LimitsPublic(**{name: getattr(settings, name) for name in LimitsPublic.model_fields})
