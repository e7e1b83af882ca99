"""The three voices: physiology used by the HL→KL mapping, and each voice's default posture.

- man: tract volume V = 50 cm³, glottis length ℓg = 1.0 cm, up to 5 cascade formants;
  defaults f0 120 Hz, ag 4 mm², ap 0, f4 3500 Hz.
- woman: V = 35 cm³, ℓg = 0.7 cm, up to 5 formants; defaults f0 220 Hz, ag 5 mm², ap 3 mm²,
  f4 4200 Hz.
- child: V = 20 cm³, ℓg = 0.5 cm, 4 formants; defaults f0 260 Hz, ag 4.5 mm², ap 1 mm²,
  f4 4450 Hz.

Tract volumes are length × mean area [ours]; glottis lengths 1.0 / 0.7 cm are [S98]'s male and
female values, 0.5 cm for a child is [ours]. The formant-count rule is synth.md §2 I: men NF 5,
women NF 5 only while F5 ≤ 5000 Hz, children NF 4; we apply the F5 ≤ 5000 Hz condition to men
as well [ours], because a man's f4 near its 4990-Hz ceiling would otherwise put F5 above the
11025-Hz Nyquist frequency. Women's and children's breathier quality comes from the posterior
chink [H95], not from a per-voice tilt constant. The default postures (all ten controls) are
read from ``shared/vowels.json`` so that the frontend shows the same numbers.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

from babbler import validation
from babbler.mouth._data import vowel_document
from babbler.mouth.hl_space import CONTROL_NAMES, HLParams

__all__ = ["VOICE_NAMES", "Voice", "get_voice", "silence"]

VOICE_NAMES: tuple[str, ...] = ("man", "woman", "child")


@dataclass(frozen=True, slots=True)
class Voice:
    """A speaker type: physiology constants and the default HL posture."""

    name: str
    tract_volume_cm3: float
    """Vocal-tract volume V (cm³); sets the glottal-loss bandwidth increase ΔBg = ρc²/(πV·Rg)."""
    glottis_length_cm: float
    """Length ℓg of the glottal slit (cm); enters the viscous resistance and the Reynolds number."""
    max_formants: int
    """NF: cascade formants used while F5 ≤ 5000 Hz (one fewer otherwise, never fewer than 4)."""
    defaults: HLParams
    """The voice's neutral posture (from ``shared/vowels.json``)."""


_PHYSIOLOGY = {
    "man": {"tract_volume_cm3": 50.0, "glottis_length_cm": 1.0, "max_formants": 5},
    "woman": {"tract_volume_cm3": 35.0, "glottis_length_cm": 0.7, "max_formants": 5},
    "child": {"tract_volume_cm3": 20.0, "glottis_length_cm": 0.5, "max_formants": 4},
}


@functools.cache
def get_voice(name: str) -> Voice:
    """The :class:`Voice` called ``name`` (one of :data:`VOICE_NAMES`); ``ValueError`` otherwise."""
    validation.one_of(name, "voice", VOICE_NAMES)
    stored = vowel_document()["voices"][name]["defaults"]
    defaults = HLParams(*(float(stored[control]) for control in CONTROL_NAMES))
    return Voice(name=name, defaults=defaults, **_PHYSIOLOGY[name])


def silence(voice: str = "man") -> HLParams:
    """The voice's default posture with ps = 0: no airflow, so the synthesizer outputs exact zeros."""
    return get_voice(voice).defaults.replace(ps=0.0)
