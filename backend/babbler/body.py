"""The robot's body as the brain and the teachers see it: one voice's mouth plus the ear.

A thin facade over :mod:`babbler.mouth` and :mod:`babbler.ear` working in the learners'
coordinates, the unit action box ``[0, 1]^10`` (order of
:data:`babbler.mouth.hl_space.CONTROLS`):

- :meth:`Body.utter` — action (10,) → 1 s of float32 audio at 11025 Hz;
- :meth:`Body.hear` — audio at any rate → ear vector (715,);
- :meth:`Body.repair` — the formant-order feasibility map every learner must respect;
- :meth:`Body.target_action` — a vowel's target for this voice, in the box;
- :meth:`Body.rest_action` — the posture the robot starts from (its voice's defaults);
- :meth:`Body.calibration` — prior statistics of ear and mouth vectors for the context
  normaliser (thesis §4.2.2: "estimated by simulation data"), the ear read through a view
  (:mod:`babbler.ear.request`).
"""

from __future__ import annotations

from functools import cache

import numpy as np

from babbler import ear as ear_module
from babbler.ear.request import LEGACY_VIEW, ear_view
from babbler.mouth import get_voice, hl_space, render, vowel_target

SAMPLE_RATE = 11025
_CALIBRATION_UTTERANCES = 48


class Body:
    """Mouth and ear of one voice ("man", "woman" or "child")."""

    sample_rate = SAMPLE_RATE
    utterance_seconds = 1.0

    def __init__(self, voice: str) -> None:
        self.voice = voice
        self.rest_action = hl_space.to_unit(get_voice(voice).defaults)
        self.rest_action.setflags(write=False)

    @staticmethod
    def repair(action: np.ndarray) -> np.ndarray:
        """(10,) the nearest feasible point of the box (formants ordered with spacing)."""
        return hl_space.repair(action)

    def hl_values(self, action: np.ndarray) -> dict[str, float]:
        """The HL controls of ``action`` in physical units (Hz, mm², cm H2O)."""
        return hl_space.from_unit(action).as_dict()

    def utter(self, action: np.ndarray, seed: int = 0) -> np.ndarray:
        """(11025,) float32: one second of the mouth saying ``action``."""
        return render(hl_space.from_unit(action), self.voice, sample_rate=SAMPLE_RATE,
                      duration=self.utterance_seconds, seed=int(seed) % (2**32))

    @staticmethod
    def hear(audio: np.ndarray, sample_rate: int) -> np.ndarray:
        """(715,) the ear's cepstral vector of the first second of ``audio``."""
        return ear_module.encode(audio, sample_rate)

    @property
    def silence_features(self) -> np.ndarray:
        """(715,) what the ear makes of one second of silence."""
        return _silence_features()

    def target_action(self, vowel: str, voice: str | None = None) -> np.ndarray:
        """(10,) the unit-box target of ``vowel`` for ``voice`` (default: this body's)."""
        return hl_space.to_unit(vowel_target(vowel, voice or self.voice))

    def cue(self, vowel: str) -> np.ndarray:
        """(715,) the constant stage-1 cue of ``vowel``: its target heard in a woman's voice, seed 0."""
        return _cue(vowel)

    def render_prompt(self, vowel: str, voice: str, rng: np.random.Generator, variation: float) -> np.ndarray:
        """(11025,) float32: ``vowel`` in ``voice`` with f0 and formants jittered by ±``variation`` (relative)."""
        target = vowel_target(vowel, voice)
        values = target.as_dict()
        for name in ("f0", "f1", "f2", "f3", "f4"):
            values[name] *= 1.0 + variation * rng.uniform(-1.0, 1.0)
        params = hl_space.from_unit(hl_space.repair(hl_space.to_unit(type(target).from_mapping(values, base=target))))
        return render(params, voice, sample_rate=SAMPLE_RATE, duration=self.utterance_seconds,
                      seed=int(rng.integers(2**31)))

    def calibration(self, view: str = LEGACY_VIEW) -> tuple[tuple[np.ndarray, np.ndarray],
                                                             tuple[np.ndarray, np.ndarray]]:
        """((ear mean, ear variance), (mouth mean, mouth variance)) over random feasible utterances,
        the ear vectors read through the ear view ``view``."""
        return _calibration(self.voice, view)


@cache
def _silence_features() -> np.ndarray:
    features = ear_module.encode(np.zeros(SAMPLE_RATE, dtype=np.float32), SAMPLE_RATE)
    features.setflags(write=False)
    return features


@cache
def _cue(vowel: str) -> np.ndarray:
    audio = render(vowel_target(vowel, "woman"), "woman", sample_rate=SAMPLE_RATE, duration=1.0, seed=0)
    features = ear_module.encode(audio, SAMPLE_RATE)
    features.setflags(write=False)
    return features


@cache
def _calibration(voice: str, view: str) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    # Vowel-like babble: random pitch and formants, the voice's own source settings. (Random
    # source settings too would make breathy and silent utterances dominate the ear's
    # variance and squeeze the vowels together.)
    rng = np.random.default_rng(20030)
    rest = hl_space.to_unit(get_voice(voice).defaults)
    actions = np.repeat(rest[None, :], _CALIBRATION_UTTERANCES, axis=0)
    actions[:, :5] = rng.random((_CALIBRATION_UTTERANCES, 5))
    actions = np.array([hl_space.repair(a) for a in actions])
    read = ear_view(view).read
    ears = np.array([
        read(ear_module.encode(render(hl_space.from_unit(a), voice, sample_rate=SAMPLE_RATE, duration=1.0,
                                      seed=i), SAMPLE_RATE))
        for i, a in enumerate(actions)
    ])
    return (ears.mean(axis=0), ears.var(axis=0)), (actions.mean(axis=0), actions.var(axis=0))
