"""The perceptual listener: judges an utterance by its sound alone.

It tracks F1-F3 in ``utterance.audio`` (:func:`~babbler.acoustics.heard_formants`:
the median of each formant over the frames where all three were found) and measures the
weighted Euclidean distance to its target in Bark (Traunmüller 1990; vowel distances are
closer to Euclidean in Bark F1-F3 than in Hz, and F1/F2 dominate,
``/work/shared/reference/teachers.md``). It never reads ``utterance.action``.

The target is a sound: formants in Hz, or audio (:meth:`ListenerPercept.from_audio`, e.g.
the target posture rendered in the robot's own voice, so that the tracker's bias cancels).

An utterance with no frame where F1-F3 were all found (silence: ps below the phonation
threshold, or a closed tract; a too-short buffer; no audio at all) is at
:data:`SILENT_DISTANCE` Bark: finite, so every rule can compare it, and farther than any two
formant triples in the synthesizer's ranges can be (about 29 Bark apart at most).
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from collections.abc import Sequence
from typing import Any

import numpy as np

from babbler.acoustics import heard_formants
from babbler.teachers.metrics import bark_distance
from babbler.teachers.port import Utterance

SILENT_DISTANCE = 40.0
# Sounds whose distance a listener remembers, by a 128-bit digest of the samples (a few dozen bytes each).
REMEMBERED_SOUNDS = 4096


def _check_weights(weights: Sequence[float]) -> np.ndarray:
    weights = np.array(weights, dtype=np.float64)
    if weights.shape != (3,) or not np.all(np.isfinite(weights)) or np.any(weights < 0) or not np.any(weights > 0):
        raise ValueError(f"weights must be 3 finite numbers >= 0 (F1, F2, F3), not all 0, got {weights.tolist()}")
    return weights


class ListenerPercept:
    """Bark distance over F1-F3 between what is heard and ``target`` (Hz).

    Parameters
    ----------
    target : array (3,)
        F1-F3 of the wanted sound, Hz, rising, each in (0, 20000).
    weights : 3 floats >= 0, default (1, 1, 1)
        Weights of F1, F2, F3 in the squared distance (e.g. (1, 1, 0) for an F1/F2 listener).

    Notes
    -----
    The tracker is a pure function of the samples, so the distances of the last
    :data:`REMEMBERED_SOUNDS` sounds are remembered by a BLAKE2b digest of their bytes: a box
    episode renders the same posture to the same samples whenever a learner says it again (and
    every silent posture to zeros), and hearing it again gives what tracking it again would.
    """

    def __init__(self, target: np.ndarray, weights: Sequence[float] = (1.0, 1.0, 1.0)) -> None:
        target = np.array(target, dtype=np.float64)
        if target.shape != (3,) or not np.all(np.isfinite(target)) or np.any(target <= 0) or np.any(target >= 2e4) \
                or np.any(np.diff(target) <= 0):
            raise ValueError(f"target must be 3 rising formant frequencies in (0, 20000) Hz, got {target.tolist()}")
        self.target = target
        self.weights = _check_weights(weights)
        self._heard: OrderedDict[tuple[Any, ...], float] = OrderedDict()

    @classmethod
    def from_audio(cls, audio: np.ndarray, sample_rate: int, weights: Sequence[float] = (1.0, 1.0, 1.0)
                   ) -> ListenerPercept:
        """A listener whose target is the sound ``audio``; ValueError if no formants are heard in it."""
        target = heard_formants(audio, sample_rate)
        if target is None:
            raise ValueError("the target sound has no trackable formants (silent or too short)")
        return cls(target, weights)

    def distance(self, utterance: Utterance) -> float:
        """Bark distance of ``utterance``'s sound to the target; :data:`SILENT_DISTANCE` if nothing is heard."""
        return self.distance_of(utterance.audio, utterance.sample_rate)

    def distance_of(self, audio: np.ndarray | None, sample_rate: int) -> float:
        """Bark distance of the sound ``audio`` (at ``sample_rate`` Hz) to the target; see :meth:`distance`."""
        if audio is None:
            return SILENT_DISTANCE
        audio = np.asarray(audio)
        key = (hashlib.blake2b(audio.tobytes(), digest_size=16).digest(), audio.dtype.str, audio.shape, sample_rate)
        if key in self._heard:
            self._heard.move_to_end(key)
            return self._heard[key]
        heard = heard_formants(audio, sample_rate)
        distance = self._heard[key] = SILENT_DISTANCE if heard is None else \
            bark_distance(heard, self.target, self.weights)
        if len(self._heard) > REMEMBERED_SOUNDS:
            self._heard.popitem(last=False)
        return distance

    def start_distance(self, utterance: Utterance) -> float:
        """``D0``: the same as :meth:`distance` (a listener has no state)."""
        return self.distance(utterance)

    def state_dict(self) -> dict[str, Any]:
        return {}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        del state
