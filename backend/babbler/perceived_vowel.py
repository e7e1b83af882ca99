"""How an utterance sounds, and the one meaning of "learned" in Babbler.

Everything that says whether the robot has learned a vowel — ``babbler train``, the report,
the page and the benchmarks — judges the *sound* by this module (``docs/learning.md``,
"What learned means"):

1. **Formants.** F1-F3 measured from the audio by the one LPC tracker
   (:func:`babbler.acoustics.heard_formants`), never read from the synthesizer's settings.
2. **Distance.** On the Bark scale (Traunmüller 1990, "Analytical expressions for the tonotopic
   sensory scale", J. Acoust. Soc. Am. 88(1), 97-100; :func:`babbler.teachers.metrics.hz_to_bark`),
   the mean over F1-F3 of ``|z - z_ref|``, where ``z_ref`` are the formants of the vowel's target
   posture in the robot's voice, rendered and measured by the same tracker (its bias cancels).
   One Bark is about one critical band; vowels of one category lie within about 1 Bark of each
   other, different categories 1.5-4 Bark apart.
3. **Identification.** The vowel a listener would write down: the most likely of Babbler's seven
   vowels under one Gaussian per vowel in Bark (F1, F2), fitted to Peterson & Barney's (1952)
   tokens of the voice's speaker group (:mod:`babbler.mouth.peterson_barney`), equal priors, each
   shifted by the tracker's bias on that vowel's target in the voice.

A vowel is **learned** when an utterance is within :data:`LEARNED_BARK` of it *and* is
identified as it. :data:`CLOSENESS_BARK` names the bands the page shows in words.
The ST-1 level (start distance / 20 in the unit HL box) survives only in the thesis's own
benchmarks (``babbler bench table61``, ``babbler bench hcgs``).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Literal

import numpy as np

from babbler.acoustics import heard_formants
from babbler.mouth.peterson_barney import pb_tokens
from babbler.mouth.vowels import CORE_VOWELS, VOWEL_KEYS, get_vowel
from babbler.teachers.metrics import hz_to_bark

__all__ = ["CLOSENESS_BARK", "HOLD_TICKS", "LEARNED_BARK", "Closeness", "Hearing", "hear", "identify",
           "reference_formants"]

Closeness = Literal["close", "near", "far"]

#: Within this many Bark (mean over F1-F3) of its reference, and identified as itself, a vowel is learned.
LEARNED_BARK = 1.0
#: A vowel is held when every answer to it over this many ticks was learned (``babbler train`` stops then).
HOLD_TICKS = 100
#: Upper bounds (Bark) of "close" and "near"; beyond "near" an utterance is "far" from every vowel.
CLOSENESS_BARK: dict[str, float] = {"close": LEARNED_BARK, "near": 2.0}


@functools.cache
def reference_formants(vowel: str, voice: str) -> tuple[float, float, float]:
    """F1-F3 (Hz) of ``vowel``'s target posture in ``voice``, rendered (seed 0) and tracked."""
    from babbler.body import Body  # the body needs the synthesizer; a hearing does not

    body = Body(voice)
    heard = heard_formants(body.utter(body.target_action(vowel), seed=0), body.sample_rate)
    if heard is None:
        raise RuntimeError(f"the target of /{vowel}/ in the {voice} voice has no trackable formants")
    return tuple(float(f) for f in heard)


@functools.cache
def _reference_bark(vowel: str, voice: str) -> np.ndarray:
    """(3,) Bark of :func:`reference_formants` (read-only: it is shared)."""
    z = hz_to_bark(np.array(reference_formants(vowel, voice)))
    z.setflags(write=False)
    return z


@functools.cache
def _classes(voice: str) -> tuple[tuple[str, ...], np.ndarray, np.ndarray, np.ndarray]:
    """Per vowel of :data:`VOWEL_KEYS`: mean (2,), inverse covariance (2, 2) and log-determinant in Bark (F1, F2)."""
    tokens = pb_tokens()
    keys, means, inverses, logdets = [], [], [], []
    for vowel in VOWEL_KEYS:
        mine = (tokens.speakers == voice) & (tokens.vowels == vowel)
        if mine.sum() < 3:
            continue
        z = np.column_stack([hz_to_bark(tokens.f1[mine]), hz_to_bark(tokens.f2[mine])])
        covariance = np.cov(z, rowvar=False) + 1e-3 * np.eye(2)
        keys.append(vowel)
        means.append(z.mean(axis=0))
        inverses.append(np.linalg.inv(covariance))
        logdets.append(np.linalg.slogdet(covariance)[1])
    return tuple(keys), np.array(means), np.array(inverses), np.array(logdets)


@functools.cache
def _tracker_bias(voice: str, keys: tuple[str, ...]) -> np.ndarray:
    """(k, 2) Bark: what the tracker reads for each vowel's target in ``voice`` minus what the mouth was asked for.

    In high voices LPC pulls F1 towards a harmonic (by up to about 0.5 Bark for a child's /e/), so a
    measured F1 is compared with the Peterson & Barney class shifted by that class's own bias.
    """
    rows = []
    for key in keys:
        nominal = get_vowel(key).targets[voice]
        measured = reference_formants(key, voice)
        rows.append([hz_to_bark(measured[0]) - hz_to_bark(nominal["f1"]),
                     hz_to_bark(measured[1]) - hz_to_bark(nominal["f2"])])
    return np.array(rows, dtype=np.float64)


def identify(formants: np.ndarray, voice: str) -> str:
    """The vowel key Peterson & Barney's ``voice`` speakers' tokens make most likely for ``formants``.

    ``formants`` (Hz, F1 first) are as the one tracker measures them in ``voice``: each class is
    shifted by the tracker's own bias on that vowel (:func:`_tracker_bias`) before the comparison.
    """
    keys, means, inverses, logdets = _classes(voice)
    z = np.array([hz_to_bark(formants[0]), hz_to_bark(formants[1])]) - means - _tracker_bias(voice, keys)  # (k, 2)
    log_likelihood = -0.5 * (np.einsum("ki,kij,kj->k", z, inverses, z) + logdets)
    return keys[int(np.argmax(log_likelihood))]


@dataclass(frozen=True)
class Hearing:
    """What an utterance sounds like.

    Attributes
    ----------
    formants : tuple of 3 floats (Hz) or None
        Measured F1-F3; None when nothing vowel-like was heard (silence, a closed tract).
    heard_as : str or None
        The vowel it is identified as (:func:`identify`), or None when silent.
    distances : dict of str to float
        Bark (mean over F1-F3) to each core vowel's reference in the voice; empty when silent.
    """

    formants: tuple[float, float, float] | None
    heard_as: str | None
    distances: dict[str, float]

    @property
    def vowel(self) -> str | None:
        """The vowel it sounds like among :attr:`distances`' keys: the one it is identified as when that is
        one of them, else the nearest; None when silent."""
        if not self.distances:
            return None
        if self.heard_as in self.distances:
            return self.heard_as
        return min(self.distances, key=self.distances.__getitem__)

    def distance_to(self, vowel: str) -> float | None:
        """Bark to ``vowel`` (a core vowel), or None when silent."""
        return self.distances.get(vowel)

    def learned(self, vowel: str) -> bool:
        """Within :data:`LEARNED_BARK` of ``vowel`` and identified as it."""
        distance = self.distances.get(vowel)
        return distance is not None and distance <= LEARNED_BARK and self.heard_as == vowel

    def closeness_to(self, vowel: str) -> Closeness | None:
        """"close" only when :meth:`learned`, else the band of the distance ("near" or "far"); None when silent."""
        distance = self.distances.get(vowel)
        if distance is None:
            return None
        if self.learned(vowel):
            return "close"
        return "near" if distance <= CLOSENESS_BARK["near"] else "far"


def hear(audio: np.ndarray | None, sample_rate: int, voice: str, vowels: tuple[str, ...] = CORE_VOWELS) -> Hearing:
    """How ``audio`` (mono, at ``sample_rate`` Hz) sounds against ``vowels``' references in ``voice``."""
    formants = heard_formants(audio, sample_rate)
    if formants is None:
        return Hearing(None, None, {})
    z = hz_to_bark(formants)
    distances = {v: float(np.mean(np.abs(z - _reference_bark(v, voice)))) for v in vowels}
    return Hearing(tuple(float(f) for f in formants), identify(formants, voice), distances)
