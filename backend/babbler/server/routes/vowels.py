"""The shared vowel data: targets per voice, Peterson & Barney's tokens, and each target as sound."""

from __future__ import annotations

import functools
import io
import json
from typing import Any, Literal

import soundfile
from fastapi import APIRouter, Query, Response
from fastapi.concurrency import run_in_threadpool

from babbler.body import Body
from babbler.errors import NotFound, Unavailable
from babbler.mouth.vowels import VOWEL_KEYS
from babbler.paths import SHARED_DIR

router = APIRouter(prefix="/api/vowels", tags=["vowels"])


@functools.cache
def _document(name: str) -> dict[str, Any]:
    return json.loads((SHARED_DIR / name).read_text(encoding="utf-8"))


def _shared(name: str) -> dict[str, Any]:
    try:
        return _document(name)
    except FileNotFoundError:
        raise Unavailable(f"shared/{name} is missing") from None


@router.get("")
def vowel_targets() -> dict[str, Any]:
    """``shared/vowels.json``: vowel targets and default HL settings per voice, with units and sources."""
    return _shared("vowels.json")


@router.get("/pb")
def peterson_barney_tokens() -> dict[str, Any]:
    """``shared/pb_tokens.json``: per-token F1/F2 of Peterson & Barney (1952) for the F1-F2 chart."""
    return _shared("pb_tokens.json")


@functools.lru_cache(maxsize=64)
def _target_wav(vowel: str, voice: str) -> bytes:
    """16-bit WAV of ``vowel``'s target said by the robot's mouth in ``voice`` (seed 0: always the same)."""
    body = Body(voice)
    audio = body.utter(body.target_action(vowel), seed=0)
    buffer = io.BytesIO()
    soundfile.write(buffer, audio, body.sample_rate, format="WAV", subtype="PCM_16")
    return buffer.getvalue()


@router.get("/{vowel}/audio.wav", response_class=Response, responses={
    200: {"content": {"audio/wav": {}}, "description": "16-bit mono WAV at 11025 Hz, 1 s"},
    404: {"description": "no such vowel"}})
async def target_audio(vowel: str, voice: Literal["man", "woman", "child"] = Query("child")) -> Response:
    """The vowel a robot is taught, said by a robot's own mouth in ``voice``: "Hear the target"."""
    if vowel not in VOWEL_KEYS:
        raise NotFound(f"no vowel {vowel!r}; vowels are {', '.join(VOWEL_KEYS)}")
    return Response(await run_in_threadpool(_target_wav, vowel, voice), media_type="audio/wav",
                    headers={"Cache-Control": "public, max-age=86400"})
