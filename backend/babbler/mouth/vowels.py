"""Vowel targets for the three voices, loaded from ``shared/vowels.json``.

Five core vowels after Joshi (2003) — /ɑ/ car, /ɛ/ bell, /ɪ/ bit, /æ/ hat, /ʊ/ put — and two
extras, /i/ heed and /u/ who'd. Keys are ASCII: ``a e i ae u`` (core) and ``iy uw`` (extras).
f0 and F1-F3 are Peterson & Barney (1952) Table II averages [PB52]; F4 is the Hillenbrand et
al. (1995) steady-state mean [H95], since PB measured no F4. The remaining controls (ag, ap,
ps, al, an) come from the voice's default posture, so a target is a complete :class:`HLParams`.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

from babbler import validation
from babbler.mouth._data import vowel_document
from babbler.mouth.hl_space import HLParams
from babbler.mouth.voices import VOICE_NAMES, get_voice

__all__ = ["CORE_VOWELS", "VOWEL_KEYS", "Vowel", "get_vowel", "vowel_target"]


@dataclass(frozen=True, slots=True)
class Vowel:
    """One vowel: labels and its f0, f1-f4 targets (Hz) per voice."""

    key: str
    ipa: str
    keyword: str
    """The word Joshi (2003) uses for it, e.g. "car"."""
    pb_word: str
    """The /hVd/ word of Peterson & Barney, e.g. "hod"."""
    core: bool
    """True for the thesis' five vowels, False for the extras."""
    targets: dict[str, dict[str, float]]
    """``{voice: {"f0": Hz, "f1": Hz, …, "f4": Hz}}``."""


@functools.cache
def _vowels() -> dict[str, Vowel]:
    document = vowel_document()
    return {
        key: Vowel(
            key=key,
            ipa=entry["ipa"],
            keyword=entry["keyword"],
            pb_word=entry["pb_word"],
            core=bool(entry["core"]),
            targets={voice: {k: float(v) for k, v in values.items()} for voice, values in entry["targets"].items()},
        )
        for key in document["order"]
        for entry in [document["vowels"][key]]
    }


VOWEL_KEYS: tuple[str, ...] = tuple(_vowels())
CORE_VOWELS: tuple[str, ...] = tuple(key for key, vowel in _vowels().items() if vowel.core)


def get_vowel(key: str) -> Vowel:
    """The :class:`Vowel` with this key (see :data:`VOWEL_KEYS`); ``ValueError`` otherwise."""
    return _vowels()[validation.one_of(key, "vowel", VOWEL_KEYS)]


def vowel_target(key: str, voice: str = "man") -> HLParams:
    """The HL setting of vowel ``key`` spoken by ``voice``: voice defaults with the vowel's f0-f4."""
    validation.one_of(voice, "voice", VOICE_NAMES)
    return get_voice(voice).defaults.replace(**get_vowel(key).targets[voice])
