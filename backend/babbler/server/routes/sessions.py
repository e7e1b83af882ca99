"""A robot's teaching sessions and its utterance history (JSON and CSV)."""

from __future__ import annotations

from fastapi import APIRouter, Query, Response

from babbler.errors import NotFound
from babbler.server.deps import SQLITE_MAX_ID, RobotAccess, RobotId, StoreDep
from babbler.server.models import HistoryPublic, HistoryRow, SessionPublic
from babbler.store import Store

router = APIRouter(prefix="/api/robots", tags=["sessions"], responses={
    401: {"description": "no token, and this server requires one"},
    403: {"description": "the token does not open this robot"},
    404: {"description": "no such robot or session"}})

SessionId = Query(None, ge=0, le=SQLITE_MAX_ID, description="only this session's ticks")


def _require_session(store: Store, robot_id: int, session_id: int | None) -> None:
    if session_id is not None and all(s.id != session_id for s in store.list_sessions(robot_id)):
        raise NotFound(f"robot {robot_id} has no session {session_id}")


@router.get("/{robot_id:int}/sessions")
def list_sessions(robot_id: RobotId, store: StoreDep, _: RobotAccess) -> list[SessionPublic]:
    """The robot's teaching sessions, oldest first."""
    store.get_robot(robot_id)  # a 404 naming the robot
    return [SessionPublic(**vars(session)) for session in store.list_sessions(robot_id)]


@router.get("/{robot_id:int}/history")
def history(robot_id: RobotId, store: StoreDep, _: RobotAccess, session_id: int | None = SessionId,
            limit: int | None = Query(None, ge=1, le=100_000)) -> HistoryPublic:
    """Logged ticks in tick order (optionally one session's; ``limit`` keeps the newest)."""
    store.get_robot(robot_id)
    _require_session(store, robot_id, session_id)
    rows = [HistoryRow(**row) for row in store.utterance_history(robot_id, session_id=session_id, limit=limit)]
    return HistoryPublic(data=rows, count=len(rows))


@router.get("/{robot_id:int}/history.csv", response_class=Response,
            responses={200: {"content": {"text/csv": {}}, "description": "one row per logged tick"}})
def history_csv(robot_id: RobotId, store: StoreDep, _: RobotAccess, session_id: int | None = SessionId) -> Response:
    """The history as a CSV download (a spreadsheet opens it)."""
    store.get_robot(robot_id)
    _require_session(store, robot_id, session_id)
    suffix = "" if session_id is None else f"-session-{session_id}"
    return Response(store.utterance_csv(robot_id, session_id=session_id), media_type="text/csv",
                    headers={"Content-Disposition": f'attachment; filename="robot-{robot_id}{suffix}-history.csv"'})
