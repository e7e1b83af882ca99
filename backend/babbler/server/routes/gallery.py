"""The gallery: replay what each context has learned (its learner's best action, as sound)."""

from __future__ import annotations

import functools
import io

import numpy as np
import soundfile
from fastapi import APIRouter, Path, Response
from fastapi.concurrency import run_in_threadpool

from babbler.body import Body
from babbler.errors import Conflict, NotFound
from babbler.server.deps import SQLITE_MAX_ID, HubDep, RobotAccess, RobotId, StoreDep
from babbler.server.live.hub import LiveHub
from babbler.server.live.views import utterance_formants
from babbler.server.models import Gallery, GalleryEntry

router = APIRouter(prefix="/api/robots", tags=["gallery"], responses={
    401: {"description": "no token, and this server requires one"},
    403: {"description": "the token does not open this robot"},
    404: {"description": "no such robot or context"},
    409: {"description": "the robot's stored brain is corrupt (non-finite values)"}})

_AUDIO_SEED = 0  # every replay of a context's vowel is the same rendering


@functools.lru_cache(maxsize=4096)
def _measured(voice: str, action: bytes) -> tuple[float | None, ...]:
    body = _body(voice)
    audio = body.utter(np.frombuffer(action, dtype=np.float64), seed=_AUDIO_SEED)
    return tuple(utterance_formants(audio, body.sample_rate))


@functools.lru_cache(maxsize=256)  # 22 KB each: a classroom's gallery, rendered once per learned vowel
def rendered_wav(voice: str, action: bytes) -> bytes:
    """The WAV file (16-bit mono) of ``voice`` uttering ``action`` (the float64 bytes of a (10,) action)."""
    body = _body(voice)
    audio = body.utter(np.frombuffer(action, dtype=np.float64), seed=_AUDIO_SEED)
    buffer = io.BytesIO()
    soundfile.write(buffer, audio, body.sample_rate, format="WAV", subtype="PCM_16")
    return buffer.getvalue()


@functools.cache
def _body(voice: str) -> Body:
    return Body(voice)


async def _best_actions(hub: LiveHub, robot_id: int) -> dict[int, tuple[np.ndarray, int]]:
    """The robot's learned actions, or :class:`Conflict` naming why its stored brain cannot give them."""
    try:
        return await hub.best_actions(robot_id)
    except ValueError as error:  # a learner's check of its own (corrupt) state
        raise Conflict(f"robot {robot_id}'s brain cannot give its learned actions: {error}") from None


@router.get("/{robot_id:int}/gallery")
async def gallery(robot_id: RobotId, store: StoreDep, hub: HubDep, _: RobotAccess) -> Gallery:
    """Per context: its best action's HL values and formants, and the URL of its sound.

    Where tokens are required, ``audio_url`` needs the robot's token too: add ``?token=`` to it
    (an ``<audio>`` element cannot send a header), or fetch it with the header into a blob.
    """
    robot = await run_in_threadpool(store.get_robot, robot_id)
    best = await _best_actions(hub, robot_id)
    body = _body(robot.voice)

    def entries() -> list[GalleryEntry]:
        return [GalleryEntry(
            context_id=cid, steps=steps, action=[round(float(v), 6) for v in action],
            hl={k: round(float(v), 4) for k, v in body.hl_values(action).items()},
            formants=list(_measured(robot.voice, np.asarray(action, dtype=np.float64).tobytes())),
            audio_url=f"/api/robots/{robot_id}/contexts/{cid}/audio.wav",
        ) for cid, (action, steps) in best.items()]

    return Gallery(robot_id=robot_id, live=hub.is_live(robot_id), contexts=await run_in_threadpool(entries))


@router.get("/{robot_id:int}/contexts/{context_id:int}/audio.wav", response_class=Response,
            responses={200: {"content": {"audio/wav": {}}, "description": "16-bit mono WAV at 11025 Hz"}})
async def context_audio(robot_id: RobotId, store: StoreDep, hub: HubDep, _: RobotAccess,
                        context_id: int = Path(ge=0, le=SQLITE_MAX_ID)) -> Response:
    """The context's learned vowel (its learner's best action) as a WAV file."""
    robot = await run_in_threadpool(store.get_robot, robot_id)
    best = await _best_actions(hub, robot_id)
    if context_id not in best:
        raise NotFound(f"robot {robot_id} has no context {context_id}")

    action = np.asarray(best[context_id][0], dtype=np.float64).tobytes()
    return Response(await run_in_threadpool(rendered_wav, robot.voice, action), media_type="audio/wav",
                    headers={"Content-Disposition": f'inline; filename="robot-{robot_id}-context-{context_id}.wav"'})
