"""The WebSocket protocol between the teaching page and a robot session (version 1).

One WebSocket per robot session, ``/ws/robots/{robot_id}``: text frames carry the JSON messages
below (pydantic models, each with a ``type``), binary frames carry audio behind a 16-byte header
(:func:`encode_audio` / :func:`decode_audio`: magic ``b"BBA1"``, kind, utterance id, sample rate,
then int16 PCM). ``shared/protocol.schema.json`` is generated from the models
(``python -m babbler.server.protocol > shared/protocol.schema.json``, checked by a test) and the
frontend's types are checked against it. The frame layout, the order of frames and states, the
close codes and the host socket are described in ``docs/reference/protocol.md``.

Client -> server: :class:`Hello` (first), :class:`RewardMessage`, :class:`UndoMessage`,
:class:`ControlMessage`, :class:`TeacherMessage`, :class:`PacingMessage`. Server -> client:
:class:`Welcome`, :class:`TickState`, :class:`RewardAck`, :class:`UndoAck`, :class:`ErrorMessage`,
:class:`StatusMessage`.
"""

from __future__ import annotations

import json
import struct
import sys
from typing import Annotated, Literal, get_args

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, TypeAdapter

from babbler.errors import InvalidInput

PROTOCOL_VERSION = 1
AUDIO_MAGIC = b"BBA1"
AUDIO_HEADER = struct.Struct("<4sIII")
KIND_UTTERANCE, KIND_PROMPT, KIND_MICROPHONE = 0, 1, 2
MAX_SAMPLE_RATE = 384_000

Label = Literal["good", "none", "bad"]
Vowel = Literal["a", "e", "i", "ae", "u", "iy", "uw"]


TeacherMode = Literal["human", "stage2", "listening"]
"""Who may teach a live robot: the page (``human``) or a synthetic teacher. The one list of them."""
TEACHER_MODES: tuple[str, ...] = get_args(TeacherMode)


class _Message(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


# ------------------------------------------------------------------ client → server
class _ClientMessage(_Message):
    # Strict: a number is a JSON number ("1" and true are not 1), as the schema says.
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class Hello(_ClientMessage):
    """First message of a connection: the page's protocol version and its token."""

    type: Literal["hello"] = "hello"
    protocol: int = Field(PROTOCOL_VERSION, description="protocol version the page speaks")
    token: str | None = Field(None, max_length=256, description=(
        "the robot's token (from its creation or join link) or the host token; needed unless the server is "
        "bound to a loopback address (GET /api/access says)"))


class RewardMessage(_ClientMessage):
    """A reward for one utterance, named by its id (late rewards included)."""

    type: Literal["reward"] = "reward"
    utterance_id: int = Field(ge=1, le=2**32 - 1)
    label: Label
    request_id: int | None = Field(None, ge=0, le=2**53, description="echoed in the acknowledgement")


class UndoMessage(_ClientMessage):
    """Take back the last reward this connection gave (if the learner has not moved on)."""

    type: Literal["undo"] = "undo"
    request_id: int | None = Field(None, ge=0, le=2**53)


class ControlMessage(_ClientMessage):
    """Pause or resume the robot's ticks."""

    type: Literal["control"] = "control"
    action: Literal["pause", "resume"]


class TeacherMessage(_ClientMessage):
    """Who teaches: ``human`` (rewards from the page, context from the microphone) or a
    synthetic teacher (``stage2`` or ``listening``) running the classroom demo."""

    type: Literal["teacher"] = "teacher"
    mode: TeacherMode
    vowels: list[Vowel] = Field(default_factory=lambda: ["a", "e", "i", "ae", "u"], min_length=1, max_length=7)
    error_rate: float = Field(0.0, ge=0.0, le=1.0)
    abstain_rate: float = Field(0.0, ge=0.0, le=1.0)


class PacingMessage(_ClientMessage):
    """How ticks follow each other (see :class:`babbler.brain.session.Pacing`)."""

    type: Literal["pacing"] = "pacing"
    mode: Literal["continuous", "turn-taking"] = "continuous"
    tick_seconds: float = Field(1.0, ge=0.1, le=5.0)
    turn_timeout: float | None = Field(None, ge=1.0, le=120.0, description=(
        "turn-taking: longest wait (s) for the reward after an utterance; omitted: unchanged"))


ClientMessage = Annotated[
    Hello | RewardMessage | UndoMessage | ControlMessage | TeacherMessage | PacingMessage,
    Field(discriminator="type"),
]
client_message_adapter: TypeAdapter[ClientMessage] = TypeAdapter(ClientMessage)


# ------------------------------------------------------------------ server → client
class Welcome(_Message):
    """Answer to :class:`Hello`: what the robot is and how the session is set."""

    type: Literal["welcome"] = "welcome"
    protocol: int = PROTOCOL_VERSION
    robot_id: int
    name: str
    learner: str
    voice: str
    sample_rate: int = 11025
    tick_seconds: float
    pacing: Literal["continuous", "turn-taking"]
    teacher: TeacherMode
    paused: bool
    max_message_bytes: int
    turn_timeout: float | None = Field(None, description="turn-taking: longest wait (s) for a reward")
    reward_window: float | None = Field(None, description=(
        "a reward this soon (s) after an utterance is learned; a later one is recorded only (late)"))


class RewardRecord(_Message):
    """One reward in the state's recent history."""

    utterance_id: int
    label: Label
    status: Literal["applied", "late", "duplicate", "unknown", "undone"]


class TickState(_Message):
    """Sent once per tick.

    ``pca`` is the action's position in the robot's 2-D PCA of its actions so far (None
    until two distinct actions exist; refits keep old points where they were drawn,
    :class:`~babbler.server.live.views.ActionPCA`); ``target_pca`` the synthetic teacher's target
    and ``vowel_pca`` every core vowel's target in the same coordinates. ``distance`` is the distance to the target in the unit HL box, known
    only under a synthetic teacher; ``estimate_distance`` the same for the context's learner's
    best action after this tick (what it would say if asked now: a bisection learner's cut
    moves cross the target, so ``distance`` zigzags while this falls). ``formants`` are the
    utterance's F1–F3 (Hz, LPC). ``nearest_vowel`` … ``vowel_bark``: which of the five vowels the
    utterance sounds like and how far it is from each (:mod:`babbler.perceived_vowel`: measured
    F1-F3, Bark, identification against Peterson & Barney).
    """

    type: Literal["state"] = "state"
    tick: int
    time: float = Field(description="seconds since the session started")
    context_id: int | None
    is_new_context: bool
    reason: str = Field(description='"spoke", "new context", "own voice", "awaiting reward", "paused"')
    utterance_id: int | None
    action: list[float] | None = Field(None, description="10 unit-box values")
    hl: dict[str, float] | None = None
    pca: list[float] | None = None
    target_pca: list[float] | None = None
    vowel_pca: dict[str, list[float]] | None = Field(None, description=(
        "each core vowel's target action (in the robot's voice) in the PCA coordinates of pca"))
    target: Vowel | None = None
    distance: float | None = None
    estimate_distance: float | None = None
    formants: list[float | None] | None = None
    spectrum_db: list[float] | None = Field(None, description="log spectrum of the utterance, 0–5512 Hz in 128 bins")
    rewards: list[RewardRecord] = Field(default_factory=list, description="recent rewards, newest last")
    reward_balance: int = Field(0, description="good minus bad, all session")
    contexts: int = Field(0, description="contexts known")
    nearest_vowel: Vowel | None = Field(None, description=(
        "the core vowel the utterance sounds like in the robot's voice: the one it is identified as, else the "
        "nearest (babbler.perceived_vowel)"))
    nearest_bark: float | None = Field(None, description="its distance (Bark, mean over F1-F3) to that vowel's target")
    closeness: Literal["close", "near", "far"] | None = Field(None, description=(
        "in words: close (learned: <= 1 Bark and identified as it), near (<= 2 Bark), far"))
    vowel_bark: dict[str, float] | None = Field(None, description=(
        "distance (Bark, mean over F1-F3) to each core vowel's target"))


class RewardAck(_Message):
    """A reward was committed to the database (only then is it acknowledged)."""

    type: Literal["ack"] = "ack"
    utterance_id: int
    label: Label
    status: Literal["applied", "late", "duplicate", "unknown"]
    request_id: int | None = None
    context_id: int | None = None


class UndoAck(_Message):
    """The outcome of an :class:`UndoMessage`."""

    type: Literal["undo_ack"] = "undo_ack"
    utterance_id: int | None
    undone: bool
    reason: str
    request_id: int | None = None
    learner_affected: bool | None = Field(
        None, description="whether the learner had already learned from the reward (it keeps what it learned)")


class ErrorMessage(_Message):
    """Bad input or a refused action; the session carries on."""

    type: Literal["error"] = "error"
    code: Literal["bad_json", "bad_message", "bad_audio", "too_large", "rate_limited", "protocol", "refused",
                  "internal"]
    message: str


class StatusMessage(_Message):
    """Session-level news: paused/resumed, teacher or pacing changed."""

    type: Literal["status"] = "status"
    paused: bool
    teacher: TeacherMode
    pacing: Literal["continuous", "turn-taking"]
    tick_seconds: float
    message: str = ""
    turn_timeout: float | None = Field(None, description="turn-taking: longest wait (s) for a reward")


ServerMessage = Annotated[
    Welcome | TickState | RewardAck | UndoAck | ErrorMessage | StatusMessage, Field(discriminator="type")
]


# ------------------------------------------------------------------ binary audio frames
class AudioFrameError(InvalidInput):
    """A binary frame that is not valid audio (bad magic, kind, rate, length or samples)."""


def encode_audio(kind: int, utterance_id: int, sample_rate: int, samples: np.ndarray) -> bytes:
    """A binary frame: header + int16 PCM of ``samples`` (float in [-1, 1], shape (n,))."""
    samples = np.asarray(samples, dtype=np.float64)
    pcm = np.clip(np.round(samples * 32767.0), -32768, 32767).astype("<i2")
    return AUDIO_HEADER.pack(AUDIO_MAGIC, kind, utterance_id, sample_rate) + pcm.tobytes()


def audio_header(frame: bytes, max_samples: int) -> tuple[int, int, int, int]:
    """(kind, utterance id, sample rate, number of samples) of a binary frame, its samples not read.

    Raises:
        AudioFrameError: naming the problem.
    """
    if len(frame) < AUDIO_HEADER.size:
        raise AudioFrameError(f"audio frame of {len(frame)} bytes is shorter than its {AUDIO_HEADER.size}-byte header")
    magic, kind, utterance_id, sample_rate = AUDIO_HEADER.unpack_from(frame)
    if magic != AUDIO_MAGIC:
        raise AudioFrameError(f"audio frame must start with {AUDIO_MAGIC!r}, got {magic!r}")
    if kind not in (KIND_UTTERANCE, KIND_PROMPT, KIND_MICROPHONE):
        raise AudioFrameError(f"unknown audio frame kind {kind}")
    if not 1000 <= sample_rate <= MAX_SAMPLE_RATE:
        raise AudioFrameError(f"sample rate {sample_rate} Hz is outside 1000-{MAX_SAMPLE_RATE} Hz")
    body = memoryview(frame)[AUDIO_HEADER.size :]
    if len(body) % 2:
        raise AudioFrameError("audio frame has an odd number of PCM bytes (int16 samples expected)")
    if len(body) // 2 > max_samples:
        raise AudioFrameError(f"audio frame has {len(body) // 2} samples, more than {max_samples}")
    return kind, utterance_id, sample_rate, len(body) // 2


def decode_audio(frame: bytes, max_samples: int) -> tuple[int, int, int, np.ndarray]:
    """(kind, utterance id, sample rate, float32 samples (n,)) of a binary frame.

    Raises:
        AudioFrameError: naming the problem.
    """
    kind, utterance_id, sample_rate, _ = audio_header(frame, max_samples)
    samples = np.frombuffer(memoryview(frame)[AUDIO_HEADER.size :], dtype="<i2").astype(np.float32) / 32768.0
    return kind, utterance_id, sample_rate, samples


def json_schema() -> dict:
    """The protocol as one JSON Schema document (client and server messages, and the host socket's)."""
    from babbler.server.models import HostSnapshot  # the REST models import the learner registry

    client = TypeAdapter(ClientMessage).json_schema(ref_template="#/$defs/{model}")
    server = TypeAdapter(ServerMessage).json_schema(ref_template="#/$defs/{model}")
    host = TypeAdapter(HostSnapshot).json_schema(ref_template="#/$defs/{model}")
    definitions = {**client.pop("$defs", {}), **server.pop("$defs", {}), **host.pop("$defs", {}),
                   "HostSnapshot": host}
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "Babbler WebSocket protocol",
        "description": __doc__.split("\n\n")[0].strip(),
        "version": PROTOCOL_VERSION,
        "binary_audio_header": {"magic": AUDIO_MAGIC.decode(), "layout": "<4sIII", "bytes": AUDIO_HEADER.size,
                                "kinds": {"utterance": KIND_UTTERANCE, "prompt": KIND_PROMPT,
                                          "microphone": KIND_MICROPHONE},
                                "samples": "int16 little-endian, mono"},
        "$defs": definitions,
        "client_message": client,
        "server_message": server,
        # What the host socket /ws/host sends (the same JSON as GET /api/host/robots).
        "host_message": {"$ref": "#/$defs/HostSnapshot"},
    }


if __name__ == "__main__":
    json.dump(json_schema(), sys.stdout, indent=2, sort_keys=True)
    sys.stdout.write("\n")
