"""Robots: create, list, read, delete; their brain as a file (export and import); new tokens.

Access (see :mod:`babbler.server.access`): creating is open to anyone who reaches the page
(unless reserved to the host); listing every robot, importing a brain and issuing a new
token need the host token; everything about one robot needs its token or the host token.
On a loopback server, requests without a token pass.
"""

from __future__ import annotations

import asyncio
import dataclasses
import io
import re
import secrets
import tempfile
import threading
import zipfile
from pathlib import Path

from fastapi import APIRouter, Query, Request, Response, status
from fastapi.concurrency import run_in_threadpool

from babbler import learners, serialization, validation
from babbler.brain.brain import Brain, BrainConfig
from babbler.errors import Conflict, InvalidInput, TooLarge
from babbler.mouth.voices import VOICE_NAMES
from babbler.server.access import Access, join_path
from babbler.server.brain_import import check_importable, import_limits
from babbler.server.deps import (
    AccessDep,
    CreateAccess,
    HostAccess,
    HubDep,
    MetricsDep,
    RobotAccess,
    RobotId,
    SettingsDep,
    StoreDep,
)
from babbler.brain.checkpoint import checkpoint_tree
from babbler.server.failures import UnsupportedMediaType
from babbler.server.live.hub import LiveHub
from babbler.server.metrics import Metrics
from babbler.server.names import friendly_name, name_taken
from babbler.server.security import media_type
from babbler.server.models import (
    ClassCreate,
    ClassCreated,
    RobotCreate,
    RobotCreated,
    RobotPublic,
    RobotsPublic,
    TokenIssued,
)
from babbler.server.settings import Settings
from babbler.store import BrainFileError, Robot, Store
from babbler.store.brain_file import read_brain_file

router = APIRouter(prefix="/api/robots", tags=["robots"])

BRAIN_MEDIA_TYPE = "application/octet-stream"
_ACCESS_RESPONSES: dict[int | str, dict] = {
    401: {"description": "no token, and this server requires one"},
    403: {"description": "the token does not open this robot"},
}
_creating = threading.Lock()  # the robot count and the new robot, checked and made together


def public(robot: Robot, hub: LiveHub) -> RobotPublic:
    return RobotPublic(id=robot.id, name=robot.name, learner=robot.learner, voice=robot.voice,
                       created_at=robot.created_at, ticks=robot.ticks, contexts=robot.contexts,
                       live=hub.is_live(robot.id))


def created(robot: Robot, hub: LiveHub, token: str) -> RobotCreated:
    return RobotCreated(**public(robot, hub).model_dump(), token=token, join_path=join_path(robot.id, token))


def _room_for_one_more(store: Store, settings: Settings, metrics: Metrics) -> None:
    count = store.count_robots()
    if count >= settings.max_robots:
        metrics.limit("robots", f"{count} robots exist, the maximum is {settings.max_robots}")
        raise Conflict(f"this server already holds its maximum of {settings.max_robots} robots; delete one first "
                       "(or start the server with a higher BABBLER_MAX_ROBOTS)")


def _free_name(store: Store, name: str | None) -> str:
    """``name``, or a friendly free one when None; :class:`Conflict` when another robot has it (case aside)."""
    taken = store.robot_names()
    if name is None:
        return friendly_name(taken)
    if name_taken(name, taken):
        raise Conflict(f"a robot named {name!r} exists already: choose another name")
    return name


@router.post("", status_code=status.HTTP_201_CREATED, responses={
    400: {"description": "the body is not JSON"},
    409: {"description": "the server holds its maximum number of robots, or the name is taken"},
    **_ACCESS_RESPONSES},
    # No token is needed unless creation is reserved to the host: the empty requirement says so.
    openapi_extra={"security": [{}, {"token": []}, {"token_query": []}]})
def create_robot(body: RobotCreate, store: StoreDep, hub: HubDep, access: AccessDep, settings: SettingsDep,
                 metrics: MetricsDep, _: CreateAccess) -> RobotCreated:
    """Create a newborn robot (its first checkpoint is the empty brain) and its token.

    The answer holds the token and the join link: shown once, only their hash is kept.
    """
    with _creating:
        _room_for_one_more(store, settings, metrics)
        robot_id, token = _newborn(store, access, _free_name(store, body.name), body.learner, body.voice, body.seed)
    return created(store.get_robot(robot_id), hub, token)


def _newborn(store: Store, access: Access, name: str, learner: str, voice: str, seed: int | None) -> tuple[int, str]:
    """A newborn robot (its first checkpoint is the empty brain) and its token; call under ``_creating``."""
    seed = secrets.randbelow(2**31) if seed is None else seed
    config = BrainConfig(learner=learner, voice=voice, seed=seed)
    brain = Brain.create(config)
    robot_id = store.create_robot(name, learner=config.learner, voice=voice, config=config.to_dict())
    try:
        store.save_checkpoint(robot_id, 0, checkpoint_tree(brain.state_dict()))
        token = access.issue(robot_id)
    except Exception:
        store.delete_robot(robot_id)
        raise
    return robot_id, token


@router.post("/class", status_code=status.HTTP_201_CREATED, responses={
    400: {"description": "the body is not JSON"},
    409: {"description": "a name is taken (or given twice), or the class would pass the server's maximum"},
    **_ACCESS_RESPONSES})
def create_class(body: ClassCreate, store: StoreDep, hub: HubDep, access: AccessDep, settings: SettingsDep,
                 _: HostAccess) -> ClassCreated:
    """A class in one step (host token): robots named ``names``, then friendly names up to ``count``.

    All or nothing: a taken or repeated name, or a class that would pass the server's maximum of
    robots, makes none. The answer has each robot's token and join link, once: print them now.
    """
    with _creating:
        taken = store.robot_names()  # names only: creating never reads a robot's configuration
        if len(taken) + max(body.count, len(body.names)) > settings.max_robots:
            raise Conflict(f"the class would pass this server's maximum of {settings.max_robots} robots "
                           f"({len(taken)} exist already)")
        for name in body.names:
            if name_taken(name, taken):
                raise Conflict(f"a robot named {name!r} exists already (or is given twice): choose another name")
            taken.append(name)
        names = list(body.names)
        while len(names) < body.count:
            names.append(friendly_name(taken + names))
        made = [_newborn(store, access, name, body.learner, body.voice, None) for name in names]
    return ClassCreated(robots=[created(store.get_robot(rid), hub, token) for rid, token in made])


@router.get("", responses=_ACCESS_RESPONSES)
def list_robots(store: StoreDep, hub: HubDep, _: HostAccess) -> RobotsPublic:
    """Every robot, oldest first (the host token; a student's page knows its own robot's id)."""
    robots = [public(robot, hub) for robot in store.list_robots()]
    return RobotsPublic(data=robots, count=len(robots))


@router.get("/{robot_id:int}", responses={404: {"description": "no such robot"}, **_ACCESS_RESPONSES})
def get_robot(robot_id: RobotId, store: StoreDep, hub: HubDep, _: RobotAccess) -> RobotPublic:
    """One robot."""
    return public(store.get_robot(robot_id), hub)


@router.delete("/{robot_id:int}", status_code=status.HTTP_204_NO_CONTENT,
               responses={404: {"description": "no such robot"}, **_ACCESS_RESPONSES})
async def delete_robot(robot_id: RobotId, store: StoreDep, hub: HubDep, access: AccessDep,
                       _: RobotAccess) -> Response:
    """Delete a robot with its whole history; its pages are disconnected (code 4404)."""
    await run_in_threadpool(store.get_robot, robot_id)
    await hub.evict(robot_id, reason=f"robot {robot_id} was deleted")
    try:
        await run_in_threadpool(store.delete_robot, robot_id)
    finally:
        access.forget(robot_id)
    return Response(status_code=status.HTTP_204_NO_CONTENT)


@router.post("/{robot_id:int}/token", status_code=status.HTTP_201_CREATED,
             responses={404: {"description": "no such robot"}, **_ACCESS_RESPONSES})
def new_robot_token(robot_id: RobotId, store: StoreDep, access: AccessDep, _: HostAccess) -> TokenIssued:
    """Give the robot a new token and join link (host token); its old token stops working.

    Pages already connected stay connected; a page that reconnects needs the new token.
    """
    store.get_robot(robot_id)
    token = access.issue(robot_id)
    return TokenIssued(robot_id=robot_id, token=token, join_path=join_path(robot_id, token))


@router.get("/{robot_id:int}/brain", response_class=Response, responses={
    200: {"content": {BRAIN_MEDIA_TYPE: {}}, "description": "the brain file"},
    404: {"description": "no such robot"}, **_ACCESS_RESPONSES})
async def export_brain(robot_id: RobotId, store: StoreDep, hub: HubDep, _: RobotAccess) -> Response:
    """Download the robot's brain as a safe brain file (a live robot is checkpointed first)."""
    robot = await run_in_threadpool(store.get_robot, robot_id)
    await hub.checkpoint(robot_id)
    data = await asyncio.to_thread(_export_bytes, store, robot_id)
    slug = re.sub(r"[^A-Za-z0-9_-]+", "-", robot.name).strip("-")[:40] or "robot"
    return Response(data, media_type=BRAIN_MEDIA_TYPE,
                    headers={"Content-Disposition": f'attachment; filename="{slug}-{robot_id}.brain"'})


def _export_bytes(store: Store, robot_id: int) -> bytes:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "robot.brain"
        store.export_brain(robot_id, path)
        return path.read_bytes()


@router.post("/import", status_code=status.HTTP_201_CREATED, openapi_extra={"requestBody": {
    "required": True, "content": {BRAIN_MEDIA_TYPE: {"schema": {"type": "string", "format": "binary"}}}}},
    responses={400: {"description": "not a valid brain file"},
               409: {"description": "too many robots, or a robot has that name: give ?name="},
               413: {"description": "the file is too large, or expands too much"},
               415: {"description": "the body is sent as another type than application/octet-stream"}, **_ACCESS_RESPONSES})
async def import_robot(request: Request, store: StoreDep, hub: HubDep, settings: SettingsDep, access: AccessDep,
                       metrics: MetricsDep, _: HostAccess,
                       name: str | None = Query(None, min_length=1, max_length=validation.MAX_NAME_CHARS)) -> RobotCreated:
    """Create a robot from an uploaded brain file (raw body; host token), with a new token.

    Its name is ``?name=`` or the file's; a name another robot has is refused (409): a re-import
    of the same file asks for a new name.

    The file is read as hostile and never unpickled: its size, its expanded size (no
    decompression bombs), its member names (no paths), format, kind, version and every field
    are checked, and the brain is rebuilt before anything is stored. On any failure the
    database is left untouched.
    """
    if media_type(request.headers.get("content-type")) not in (BRAIN_MEDIA_TYPE, None):
        raise UnsupportedMediaType(f"send the brain file's bytes as {BRAIN_MEDIA_TYPE}")
    limit = settings.max_brain_file_bytes
    declared = request.headers.get("content-length")
    if declared is not None and declared.isdigit() and int(declared) > limit:
        metrics.limit("brain_file", f"an upload declared {declared} bytes, the limit is {limit}")
        raise TooLarge(f"a brain file may have at most {limit} bytes")
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > limit:
            metrics.limit("brain_file", f"an upload passed {limit} bytes")
            raise TooLarge(f"a brain file may have at most {limit} bytes")
        chunks.append(chunk)
    data = b"".join(chunks)
    if not data:
        raise InvalidInput("the request body is empty: send the brain file's bytes")
    if name is not None:
        name = validation.name_text(name.strip(" "), "the name")
    expanded = _expanded_size(data)
    if expanded is not None and expanded > settings.max_brain_unpacked_bytes:
        metrics.limit("brain_unpacked", f"an upload expands to {expanded} bytes, the limit is "
                      f"{settings.max_brain_unpacked_bytes}")
        raise TooLarge(f"this brain file expands to {expanded} bytes, over the limit of "
                       f"{settings.max_brain_unpacked_bytes}")
    limits = import_limits(settings)
    robot_id, token = await run_in_threadpool(_import, store, access, settings, metrics, data, name, limits)
    return created(await run_in_threadpool(store.get_robot, robot_id), hub, token)


def _expanded_size(data: bytes) -> int | None:
    """The sum of the declared uncompressed sizes of a zip's members (None: not a zip)."""
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            return sum(info.file_size for info in archive.infolist())
    except (zipfile.BadZipFile, OSError, ValueError, EOFError):
        return None


def _import(store: Store, access: Access, settings: Settings, metrics: Metrics, data: bytes, name: str | None,
            limits: serialization.Limits) -> tuple[int, str]:
    content = read_brain_file(data, limits)  # raises BrainFileError
    if content.voice not in VOICE_NAMES:
        raise BrainFileError(f"not a valid brain file: robot.voice {content.voice!r} is not one of {VOICE_NAMES}")
    if not learners.is_known(content.learner):
        raise BrainFileError(f"not a valid brain file: robot.learner {content.learner!r} is not a known learner")
    content = dataclasses.replace(content, config=check_importable(content))  # a bad file is a 400 whatever its name
    with _creating:
        _room_for_one_more(store, settings, metrics)
        name = _free_name(store, content.name if name is None else name)
        robot_id = store.import_brain(content, name=name)
        try:
            token = access.issue(robot_id)
        except Exception:
            store.delete_robot(robot_id)
            raise
    return robot_id, token
