"""Takes of a vowel by other speakers: who says it, and how it varies from one take to the next.

A *source* is a speaker that is not the robot: the synthesizer's man and woman
(:mod:`babbler.mouth.voices`) and the espeak-ng voices (:mod:`babbler.teachers.espeak`),
each with a sex, so that "a different speaker of the same sex" is a lookup
(:func:`same_sex`). A :class:`Take` is one saying of a vowel with the variations a person
makes when asked to say it again: onset within ±150 ms of where it was expected, pitch
within ±10 %, level within ±6 dB (:func:`draw_take`); the synthesizer's takes also vary in
length (0.35-0.6 s), espeak-ng's have its own.

Level: every source is first brought to :data:`SPEECH_DBFS` (the RMS of its active part,
the 20-ms frames within 20 dB of its loudest), a voice speaking up close to a laptop's
microphone, so that ±6 dB means the same for a quiet synthesizer and a loud espeak-ng.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from babbler.ear.resample import TARGET_RATE
from babbler.mouth import render, vowel_target
from babbler.teachers import espeak

__all__ = ["SOURCES", "Take", "active_dbfs", "draw_take", "render_take", "same_sex", "source_sex"]

ONSET_SHIFT_SECONDS = 0.15
PITCH_RANGE = 0.10
LEVEL_RANGE_DB = 6.0
SYNTH_SECONDS = (0.35, 0.6)
SPEECH_DBFS = -22.0
_ACTIVE_RANGE_DB = 20.0
_RAMP_SECONDS = 0.03  # the synthesizer's vowels start and stop at once; a voice rises and decays

_SYNTH_SEXES = {"man": "male", "woman": "female"}  # the child voice is the robot's own
SOURCES: dict[str, str] = {**_SYNTH_SEXES, **espeak.ESPEAK_VOICES}


def source_sex(source: str) -> str:
    """"male" or "female" for a name of :data:`SOURCES`; ``ValueError`` otherwise."""
    if source not in SOURCES:
        raise ValueError(f"unknown source {source!r}; sources are {', '.join(SOURCES)}")
    return SOURCES[source]


def same_sex(source: str) -> list[str]:
    """Every source of the sex of ``source``, ``source`` first."""
    sex = source_sex(source)
    return [source] + [other for other, s in SOURCES.items() if s == sex and other != source]


@dataclass(frozen=True)
class Take:
    """One saying of ``vowel`` by ``source``.

    ``onset_shift`` (s) moves it from its expected start, ``pitch`` scales f0, ``gain_db``
    scales the level, ``seconds`` is the synthesizer's vowel length (espeak-ng's: None).
    ``held`` sustains it for that many seconds instead.
    """

    source: str
    vowel: str
    onset_shift: float = 0.0
    pitch: float = 1.0
    gain_db: float = 0.0
    seconds: float | None = None
    held: float | None = None


def draw_take(source: str, vowel: str, rng: np.random.Generator) -> Take:
    """A take with onset shift, pitch and level drawn uniformly within ±150 ms, ±10 %, ±6 dB."""
    source_sex(source)
    seconds = float(rng.uniform(*SYNTH_SECONDS)) if source in _SYNTH_SEXES else None
    return Take(source, vowel, onset_shift=float(rng.uniform(-ONSET_SHIFT_SECONDS, ONSET_SHIFT_SECONDS)),
                pitch=float(1.0 + rng.uniform(-PITCH_RANGE, PITCH_RANGE)),
                gain_db=float(rng.uniform(-LEVEL_RANGE_DB, LEVEL_RANGE_DB)), seconds=seconds)


def _synth(take: Take) -> np.ndarray:
    target = vowel_target(take.vowel, take.source)
    seconds = take.held or take.seconds or float(np.mean(SYNTH_SECONDS))
    audio = render(target.replace(f0=target.f0 * take.pitch), take.source, sample_rate=TARGET_RATE,
                   duration=seconds).astype(np.float64)
    n = round(_RAMP_SECONDS * TARGET_RATE)
    ramp = 0.5 - 0.5 * np.cos(np.pi * np.arange(n) / n)
    audio[:n] *= ramp
    audio[-n:] *= ramp[::-1]
    return audio


def active_dbfs(audio: np.ndarray) -> float:
    """The RMS level (dBFS) of the 20-ms frames of ``audio`` (n,) within 20 dB of its loudest frame."""
    frame = TARGET_RATE // 50
    usable = audio[: audio.size // frame * frame].reshape(-1, frame)
    power = (usable * usable).mean(axis=1)
    active = power[power >= power.max() * 10.0 ** (-_ACTIVE_RANGE_DB / 10.0)]
    return float(10.0 * np.log10(max(active.mean(), 1e-20)))


def render_take(take: Take) -> np.ndarray:
    """The take's audio, (n,) float64 at 11025 Hz: its active part at ``SPEECH_DBFS + gain_db`` (the onset
    shift is the caller's: it places the take in a stream)."""
    source_sex(take.source)
    if take.source in _SYNTH_SEXES:
        audio = _synth(take)
    else:
        audio = espeak.render_espeak_vowel(take.vowel, take.source, take.pitch, slow=take.held is not None)
        if take.held is not None:
            audio = espeak.hold(audio, take.held)
    return audio * 10.0 ** ((SPEECH_DBFS + take.gain_db - active_dbfs(audio)) / 20.0)
