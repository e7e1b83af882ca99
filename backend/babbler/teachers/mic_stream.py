"""Takes streamed into a robot brain as the page's microphone sends them, on the brain's own ticks.

The stream is what a microphone in a quiet room records: a noise floor
(:data:`NOISE_DBFS`), and each take after a pause of ``gap`` seconds plus its onset shift.
It is cut into the page's capture blocks (1024 samples at 11025 Hz) and, in voice mode,
passed through :class:`VoiceGate` — the page's voice-activity gate with its default
settings (frontend/src/teaching/micgate.ts: on at -40 dBFS, off below -46 dBFS, 400 ms
hangover, two blocks of pre-roll) — into a :class:`~babbler.teachers.human.HumanTeacher`.
The brain ticks once a second from a random phase, so the takes do not line up with the
ticks, and each tick reads the teacher's prompt as the live loop does.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from babbler.brain.brain import Brain
from babbler.ear.resample import TARGET_RATE
from babbler.teachers.human import HumanTeacher

__all__ = ["BLOCK", "NOISE_DBFS", "Hearing", "VoiceGate", "hear_take", "stream_takes"]

BLOCK = 1024
NOISE_DBFS = -60.0
VOICE_RMS = 0.01  # the server's default voice threshold (-40 dBFS)
TICK_SECONDS = 1.0


def _dbfs(block: np.ndarray) -> float:
    rms = float(np.sqrt(np.mean(block * block)))
    return 20.0 * np.log10(max(rms, 1e-12))


class VoiceGate:
    """The page's voice-activity gate: which capture blocks are sent (see the module docstring)."""

    def __init__(self, on_db: float = -40.0, off_db: float = -46.0, hangover_s: float = 0.4,
                 preroll_blocks: int = 2) -> None:
        self.on_db, self.off_db = on_db, off_db
        self.hangover_blocks = hangover_s * TARGET_RATE / BLOCK
        self._preroll: deque[np.ndarray] = deque(maxlen=preroll_blocks)
        self._open = False
        self._quiet = 0

    def step(self, block: np.ndarray) -> list[np.ndarray]:
        """The blocks to send now, oldest first, given the next captured ``block``."""
        level = _dbfs(block)
        if not self._open:
            if level < self.on_db:
                self._preroll.append(block)
                return []
            self._open, self._quiet = True, 0
            sent = [*self._preroll, block]
            self._preroll.clear()
            return sent
        self._quiet = 0 if level >= self.off_db else self._quiet + 1
        if self._quiet > self.hangover_blocks:
            self._open = False
            self._preroll.append(block)
            return []
        return [block]


@dataclass
class Hearing:
    """What the brain made of one take: the context of the last tick after it, and the contexts made
    while and after it was heard (before the next take began)."""

    context_id: int | None
    new_contexts: list[int] = field(default_factory=list)
    ticks: int = 0


def _layout(takes: Sequence[tuple[np.ndarray, float]], gap: float, rng: np.random.Generator
            ) -> tuple[np.ndarray, list[tuple[float, float]]]:
    pieces, spans, now = [], [], 0.0
    for audio, shift in takes:
        pause = np.zeros(round((gap + shift) * TARGET_RATE))
        pieces += [pause, np.asarray(audio, dtype=np.float64)]
        start = now + pause.size / TARGET_RATE
        now = start + audio.size / TARGET_RATE
        spans.append((start, now))
    pieces.append(np.zeros(round(gap * TARGET_RATE)))
    signal = np.concatenate(pieces)
    signal += rng.normal(0.0, 10.0 ** (NOISE_DBFS / 20.0), signal.size)
    return signal, spans


def _send(teacher: HumanTeacher, gate: VoiceGate | None, block: np.ndarray) -> None:
    for sent in (gate.step(block) if gate is not None else [block]):
        teacher.listen(sent, TARGET_RATE)


def hear_take(audio: np.ndarray, onset_shift: float, silence: np.ndarray, rng: np.random.Generator,
              gap: float = 1.2, voice_mode: bool = True) -> np.ndarray:
    """(715,) the ear vector a tick reads once one take has been streamed alone (room noise, gate).

    ``silence`` is the ear vector of silence (the body's ``silence_features``); ``rng`` draws the
    noise floor. The take starts ``gap + onset_shift`` seconds into the stream.
    """
    signal, _ = _layout([(audio, onset_shift)], gap, rng)
    teacher = HumanTeacher(silence, VOICE_RMS)
    gate = VoiceGate() if voice_mode else None
    for start in range(0, signal.size, BLOCK):
        _send(teacher, gate, signal[start : start + BLOCK])
    return np.asarray(teacher.prompt(0.0).cue, dtype=np.float64)


def stream_takes(brain: Brain, takes: Sequence[tuple[np.ndarray, float]], rng: np.random.Generator,
                 gap: float = 1.2, voice_mode: bool = True) -> list[Hearing]:
    """Stream ``takes`` ((audio (n,) at 11025 Hz, onset shift s) each) into ``brain``, ticking it.

    Parameters
    ----------
    brain : Brain
        Ticked once a second on the stream's clock, from a random phase in [0, 1) s.
    takes : sequence of (np.ndarray, float)
    rng : np.random.Generator
        Draws the noise floor and the tick phase.
    gap : float
        Seconds of room noise before each take (plus its shift) and after the last; above
        1.15 s at least one tick falls between a take and the next.
    voice_mode : bool
        Send only what the page's voice gate passes (else every block: push-to-talk held).

    Returns
    -------
    list of Hearing
        One per take, in order.
    """
    signal, spans = _layout(takes, gap, rng)
    teacher = HumanTeacher(brain.body.silence_features, VOICE_RMS)
    gate = VoiceGate() if voice_mode else None
    hearings = [Hearing(None) for _ in takes]
    tick_at = float(rng.uniform(0.0, TICK_SECONDS))
    for start in range(0, signal.size, BLOCK):
        block = signal[start : start + BLOCK]
        block_end = (start + block.size) / TARGET_RATE
        # A tick hears the blocks that ended by its time, not the one being recorded.
        while tick_at < block_end:
            cue = np.asarray(teacher.prompt(tick_at).cue, dtype=np.float32).astype(np.float64)
            result = brain.tick(cue, tick_at)
            # A tick belongs to the last take that has begun by then.
            index = sum(1 for begun, _ in spans if begun <= tick_at) - 1
            if index >= 0:
                hearing = hearings[index]
                hearing.ticks += 1
                hearing.context_id = result.context_id
                if result.is_new_context and result.context_id is not None:
                    hearing.new_contexts.append(result.context_id)
            tick_at += TICK_SECONDS
        _send(teacher, gate, block)
    return hearings
