"""How a box benchmark at dimension d makes sounds: the point's d controls, the rest from the target.

A point ``x`` of ``[0, 1]^d`` (d <= 10) sets the first ``d`` HL controls in the order of
:data:`babbler.mouth.hl_space.CONTROLS` (f0, f1, f2, f3, f4, ag, ap, ps, al, an); the other
``10 - d`` are the target posture's. The order puts what makes a vowel first: at d = 5 the
learner moves pitch and the four formants, while the glottal and airflow posture (ag, ap,
ps, al, an) stays the target's, so the robot keeps a voice; d = 10 is the whole mouth,
silence included. The 10-vector is then repaired (formant order,
:func:`babbler.mouth.hl_space.repair`) and rendered in the man's voice by default.

The target posture is the box target's d controls followed by the voice's rest posture
(:attr:`babbler.body.Body.rest_action`) for the others.
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import numpy as np

from babbler.body import Body
from babbler.mouth import N_CONTROLS, hl_space, render

LISTEN_SECONDS = 0.1
# Renderings a voice remembers (about 4 kB each at 0.1 s): learners often return to a posture they said
# before. Fewer for longer renderings, so that one voice never holds more than REMEMBERED_BYTES of them.
REMEMBERED_SOUNDS = 4096
REMEMBERED_BYTES = 32 * 2**20


def _remembering_renderer(voice: str, sample_rate: int, seconds: float) -> Callable[[bytes, int], np.ndarray]:
    """``(posture bytes, seed) -> read-only sound``, remembering the last :data:`REMEMBERED_SOUNDS`
    (fewer when they would take more than :data:`REMEMBERED_BYTES`).

    One per voice, and closed over the voice's settings rather than the BoxVoice, so that an episode's
    renderings go with its voice (a class-level cache would keep them all; a bound method, a cycle)."""
    sound_bytes = 8 * max(1, int(round(seconds * sample_rate)))  # float64 at worst

    @functools.lru_cache(maxsize=max(1, min(REMEMBERED_SOUNDS, REMEMBERED_BYTES // sound_bytes)))
    def render_posture(posture: bytes, seed: int) -> np.ndarray:
        sound = render(hl_space.from_unit(np.frombuffer(posture, dtype=np.float64)), voice, sample_rate=sample_rate,
                       duration=seconds, seed=seed)
        sound.setflags(write=False)
        return sound

    return render_posture


class BoxVoice:
    """The sound of box points for a target.

    Parameters
    ----------
    target : array (d,) in [0, 1], 1 <= d <= 10
    voice : "man" | "woman" | "child", default "man"
    seconds : float in (0, 60], default 0.1
        Length of each rendering (the vowels are static, so a tenth of a second shows the
        same formants as the robot's full second).

    Notes
    -----
    A rendering is a pure function of the repaired posture and the seed, so :meth:`render`
    remembers the last :data:`REMEMBERED_SOUNDS` and returns the same read-only array when a
    posture comes back (a learner's revert, a repeated exploitation): the samples a fresh
    rendering would give, not computed again.
    """

    def __init__(self, target: np.ndarray, voice: str = "man", seconds: float = LISTEN_SECONDS) -> None:
        target = np.array(target, dtype=np.float64)
        if target.ndim != 1 or not 1 <= target.size <= N_CONTROLS or not np.all(np.isfinite(target)) \
                or np.any((target < 0) | (target > 1)):
            raise ValueError(f"target must be a point of [0, 1]^d with 1 <= d <= {N_CONTROLS}, got {target!r}")
        self.body = Body(voice)
        self.dim = target.size
        self.seconds = float(seconds)
        self.target_posture = np.concatenate([target, self.body.rest_action[self.dim:]])
        self._render_posture = _remembering_renderer(self.body.voice, self.body.sample_rate, self.seconds)

    def posture(self, x: np.ndarray) -> np.ndarray:
        """(10,) the feasible HL posture (unit box) that the point ``x`` (d,) says."""
        x = np.asarray(x, dtype=np.float64)
        if x.shape != (self.dim,):
            raise ValueError(f"x must have shape ({self.dim},), got {x.shape}")
        return hl_space.repair(np.concatenate([np.clip(x, 0.0, 1.0), self.target_posture[self.dim:]]))

    def render(self, x: np.ndarray, seed: int = 0) -> np.ndarray:
        """(round(seconds · 11025),) float32, read-only: the sound of ``x`` (d,)."""
        return self._render_posture(self.posture(x).tobytes(), int(seed) % (2**32))

    def render_target(self, seed: int = 0) -> np.ndarray:
        """The sound of the target posture."""
        return self.render(self.target_posture[:self.dim], seed)
