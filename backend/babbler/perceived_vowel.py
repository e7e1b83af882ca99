"""Which vowel an utterance sounds like, and how far it is from it, on the Bark scale.

The robot's formants F1, F2 (Hz; the synthesizer's own settings of the utterance) are
compared with the five core vowels' targets *in the robot's own voice* (Peterson & Barney
averages, :mod:`babbler.mouth.vowels`). Frequencies go to Bark with Traunmüller's formula
(1990, "Analytical expressions for the tonotopic sensory scale", J. Acoust. Soc. Am. 88(1),
97-100; :func:`babbler.teachers.metrics.hz_to_bark`, the one the listening teacher hears by), and the
distance is Euclidean in (z1, z2).
One Bark is roughly one critical band: within about 1 Bark of a target a listener hears that
vowel (:data:`CLOSENESS_BARK` names the bands the page shows in words).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from babbler.mouth.vowels import CORE_VOWELS, get_vowel
from babbler.teachers.metrics import hz_to_bark

__all__ = ["CLOSENESS_BARK", "Closeness", "VowelMatch", "bark", "closeness", "nearest_vowel", "vowel_distances"]

Closeness = Literal["close", "near", "far"]

#: Upper bounds (Bark) of "close" and "near"; beyond "near" an utterance is "far" from every vowel.
CLOSENESS_BARK: dict[str, float] = {"close": 1.0, "near": 2.0}


def bark(frequency: float) -> float:
    """Bark of ``frequency`` (Hz, > 0) by Traunmüller (1990)."""
    if not (math.isfinite(frequency) and frequency > 0):
        raise ValueError(f"frequency must be a positive number of Hz, got {frequency!r}")
    return float(hz_to_bark(frequency))


def vowel_distances(f1: float, f2: float, voice: str, vowels: tuple[str, ...] = CORE_VOWELS) -> dict[str, float]:
    """Bark distance of (``f1``, ``f2``) (Hz) to each of ``vowels``' targets in ``voice``."""
    z1, z2 = bark(f1), bark(f2)
    out = {}
    for key in vowels:
        target = get_vowel(key).targets[voice]
        out[key] = math.hypot(z1 - bark(target["f1"]), z2 - bark(target["f2"]))
    return out


def closeness(distance: float) -> Closeness:
    """The band of a Bark distance: "close" (<= 1), "near" (<= 2) or "far"."""
    if distance <= CLOSENESS_BARK["close"]:
        return "close"
    return "near" if distance <= CLOSENESS_BARK["near"] else "far"


@dataclass(frozen=True)
class VowelMatch:
    """The vowel an utterance is nearest to: its key, the distance (Bark), its band, and every distance."""

    vowel: str
    distance: float
    closeness: Closeness
    distances: dict[str, float]


def nearest_vowel(f1: float, f2: float, voice: str, vowels: tuple[str, ...] = CORE_VOWELS) -> VowelMatch:
    """The vowel of ``vowels`` whose target (in ``voice``) is nearest to (``f1``, ``f2``) (Hz) in Bark."""
    distances = vowel_distances(f1, f2, voice, vowels)
    vowel = min(distances, key=distances.__getitem__)
    return VowelMatch(vowel=vowel, distance=distances[vowel], closeness=closeness(distances[vowel]),
                      distances=distances)
