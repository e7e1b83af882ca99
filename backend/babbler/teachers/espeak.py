"""Vowels in voices that are not the robot's own: espeak-ng (Debian's ``espeak-ng``) at 11025 Hz.

A test-time and bench-time source of other speakers. Each core vowel is said as one
phoneme through espeak-ng's phoneme input (``[[A:]]`` is /ɑː/ of *car*), in one of
:data:`ESPEAK_VOICES` (a voice name or ``language+variant``), at a pitch relative to the
voice's own, read from the 22050-Hz WAV espeak-ng writes to stdout and resampled to the
ear's 11025 Hz (:mod:`babbler.ear.resample`).

Pitch: espeak-ng's ``-p`` (0-99, default 50) moves f0 by about 1 % a step around 50, i.e.
``p = 50 + 100·ln(ratio)`` (docs/decisions/one-vowel-one-context.md has the measurement), so a
ratio in [0.9, 1.1] is a ``-p`` in [39, 60]. A *held* vowel is the slowest rendering
(``-s 80``) with its steady middle looped (:func:`hold`): espeak-ng cannot sustain a phoneme.
"""

from __future__ import annotations

import functools
import io
import math
import shutil
import subprocess
import wave

import numpy as np

from babbler.ear.resample import TARGET_RATE, get_resampler
from babbler.mouth import CORE_VOWELS

__all__ = ["ESPEAK_VOICES", "PHONEMES", "available", "hold", "render_espeak_vowel"]

# Each voice and the sex it speaks with (variants m3 and f2/f4 of espeak-ng's English).
ESPEAK_VOICES: dict[str, str] = {"en+m3": "male", "en-us": "male", "en+f2": "female", "en+f4": "female"}
# espeak-ng's phoneme mnemonics for the core vowels (its English phoneme table).
PHONEMES: dict[str, str] = {"a": "A:", "e": "E", "i": "I", "ae": "a", "u": "U"}
if set(PHONEMES) != set(CORE_VOWELS):
    raise AssertionError("every core vowel needs an espeak-ng phoneme")
_PROGRAM = "espeak-ng"
_SLOWEST_WPM = 80
_LOOP_FADE_SECONDS = 0.03


def available() -> bool:
    """Whether the ``espeak-ng`` program is on PATH."""
    return shutil.which(_PROGRAM) is not None


def _pitch_step(ratio: float) -> int:
    if not 0.5 <= ratio <= 2.0:
        raise ValueError(f"pitch ratio must be in [0.5, 2], got {ratio!r}")
    return int(min(99, max(0, round(50 + 100 * math.log(ratio)))))


@functools.lru_cache(maxsize=256)
def _render(phoneme: str, voice: str, pitch_step: int, words_per_minute: int | None) -> np.ndarray:
    command = [_PROGRAM, "-v", voice, "-p", str(pitch_step), "--stdout"]
    if words_per_minute is not None:
        command[1:1] = ["-s", str(words_per_minute)]
    wav = subprocess.run([*command, f"[[{phoneme}]]"], capture_output=True, check=True, timeout=30).stdout
    with wave.open(io.BytesIO(wav)) as reader:
        if reader.getsampwidth() != 2 or reader.getnchannels() != 1:
            raise RuntimeError("espeak-ng wrote something other than 16-bit mono PCM")
        rate = reader.getframerate()
        pcm = np.frombuffer(reader.readframes(reader.getnframes()), dtype="<i2")
    audio = get_resampler(rate).resample(pcm / 32768.0)
    audio.setflags(write=False)
    return audio


def render_espeak_vowel(vowel: str, voice: str = "en+m3", pitch: float = 1.0, slow: bool = False) -> np.ndarray:
    """One vowel said by espeak-ng.

    Parameters
    ----------
    vowel : str
        A core vowel key (:data:`babbler.mouth.CORE_VOWELS`).
    voice : str
        One of :data:`ESPEAK_VOICES`.
    pitch : float in [0.5, 2]
        f0 relative to the voice's own (rounded to espeak-ng's 1-% steps).
    slow : bool
        Say it at espeak-ng's slowest rate (a longer vowel).

    Returns
    -------
    np.ndarray [shape=(n,), float64]
        Samples at 11025 Hz in [-1, 1], with espeak-ng's own short silences around the vowel.

    Raises
    ------
    ValueError
        An unknown vowel or voice, or a pitch ratio out of range.
    FileNotFoundError
        espeak-ng is not installed (``make install`` installs it).
    """
    if vowel not in PHONEMES:
        raise ValueError(f"unknown vowel {vowel!r}; vowels are {', '.join(PHONEMES)}")
    if voice not in ESPEAK_VOICES:
        raise ValueError(f"unknown espeak-ng voice {voice!r}; voices are {', '.join(ESPEAK_VOICES)}")
    return _render(PHONEMES[vowel], voice, _pitch_step(pitch), _SLOWEST_WPM if slow else None).copy()


def hold(audio: np.ndarray, seconds: float, level: float = 0.1) -> np.ndarray:
    """A vowel sustained for ``seconds``: its steady middle looped, joined by raised-cosine cross-fades.

    Parameters
    ----------
    audio : np.ndarray [shape=(n,), float]
        One vowel at 11025 Hz, silence around it allowed.
    seconds : float
        How long the held vowel lasts, onset to offset (at least the vowel's own length).
    level : float in (0, 1)
        The vowel's extent is where the 20-ms RMS is at least ``level`` times its maximum;
        the middle half of that extent is looped.

    Returns
    -------
    np.ndarray [shape=(m,), float64]
        The vowel's own onset, the loop repeated, its own offset; m is about
        ``seconds · 11025`` plus the silences around the vowel.
    """
    x = np.asarray(audio, dtype=np.float64)
    frame = TARGET_RATE // 50
    energy = np.sqrt(np.convolve(x * x, np.ones(frame) / frame, mode="same"))
    loud = np.flatnonzero(energy >= level * energy.max())
    start, stop = int(loud[0]), int(loud[-1])
    quarter = (stop - start) // 4
    fade = min(round(_LOOP_FADE_SECONDS * TARGET_RATE), quarter // 2)
    if fade < 1:
        raise ValueError("the vowel is too short to hold")
    loop = x[start + quarter - fade : stop - quarter + fade]
    repeats = max(0, math.ceil((seconds * TARGET_RATE - (stop - start)) / (loop.size - fade)))
    pieces = [x[: start + quarter + fade]] + [loop] * repeats + [x[stop - quarter - fade :]]
    ramp = 0.5 - 0.5 * np.cos(np.pi * np.arange(fade) / fade)
    out = pieces[0].copy()
    for piece in pieces[1:]:
        # The next piece fades in over the last ``fade`` samples while the one before fades out.
        out[-fade:] = out[-fade:] * ramp[::-1] + piece[:fade] * ramp
        out = np.concatenate((out, piece[fade:]))
    return out
