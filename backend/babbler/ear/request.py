"""What the robot hears as a *request*: the voiced part of the last second, summarised.

The ear's vector (:func:`babbler.ear.encode`, :meth:`babbler.ear.FrameQueue.latest_second`)
is 55 frames × 13 cepstra on a grid fixed to the stream, so the same vowel said 50 ms later,
6 dB louder or for longer moves every one of its 715 values. The brain files a context by
what was *asked*, so it reads the ear through a view that keeps the 715-D shape:

``"voiced-mean"`` (:func:`voiced_mean`)
    find the last voiced run of frames (a frame's level, the sum of its mel energies, within
    :data:`VOICED_RANGE_DB` of the loudest frame's; gaps of up to :data:`BRIDGE_FRAMES`
    frames bridged), drop
    :data:`TRIM_SHARE` of it at each end (the onset and offset transitions), average
    c1..c12 over the rest and set c0 to 0; all 55 frames hold that mean. A vowel's quality
    is its steady spectrum, so the onset's position, the vowel's length and its level no
    longer count (c0 is the only coefficient a gain changes), and averaging over ~20-50
    pitch periods evens out the frame-to-frame ripple of the harmonics. A second with no
    frame above the ear's floor (silence) is passed on unchanged.
``"frames"``
    the ear's vector as it is (the robot before this view; brains saved then keep it).

Silence is no request: the ``"voiced-mean"`` view passes it on as it is, far from every
vowel, and says so (:attr:`EarView.is_silent`), so that the context normaliser leaves it
out of the ear statistics — one second of silence lies ~30 times the vowels' spread from
their centre, and counting it once would move every vowel by more than the novelty
threshold.

The order of sounds within the request is given up: a diphthong and its reverse read alike.
The robot's task is five monophthongs (docs/decisions/one-vowel-one-context.md).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from babbler.ear.cepstrum import (
    FEATURE_SIZE,
    LOG_FLOOR,
    N_CEPSTRA,
    N_FRAMES,
    N_MEL_FILTERS,
    band_cepstra,
    band_log_energies,
)

__all__ = [
    "BRIDGE_FRAMES",
    "CURRENT_VIEW",
    "EAR_VIEWS",
    "EarView",
    "LEGACY_VIEW",
    "SPECTRAL_RANGE_DB",
    "TRIM_SHARE",
    "VOICED_RANGE_DB",
    "ear_view",
    "frame_levels",
    "voiced_mean",
    "voiced_run",
]

VOICED_RANGE_DB = 15.0
BRIDGE_FRAMES = 5
TRIM_SHARE = 0.15
SPECTRAL_RANGE_DB = 30.0
# The level of a frame at the ear's energy floor in every filter (digital silence) holds no sound.
_SILENT_DB = 10.0 * math.log10(N_MEL_FILTERS * LOG_FLOOR)
_SOUND_MARGIN_DB = 1.0


def frame_levels(frames: np.ndarray) -> np.ndarray:
    """(n,) dB: each frame's level, 10·log10 of the sum of the mel energies its (n, 13) cepstra stand for.

    c0 alone is the *mean log* energy, which a peaky vowel spectrum keeps low: a vowel and a
    room's white noise 30 dB below it differ by only ~20 dB in c0 terms.
    """
    logs = band_log_energies(frames)
    peak = logs.max(axis=1, keepdims=True)
    return 10.0 * (peak[:, 0] + np.log(np.exp(logs - peak).sum(axis=1))) / math.log(10.0)


def voiced_run(frames: np.ndarray) -> tuple[int, int] | None:
    """The last voiced run of a second's frames.

    Parameters
    ----------
    frames : np.ndarray [shape=(n, 13)]
        Cepstral frames, oldest first.

    Returns
    -------
    (start, stop) or None
        Frame indices of the run (``frames[start:stop]``), or None when no frame is louder
        than digital silence.
    """
    levels = frame_levels(frames)
    loudest = float(levels.max())
    if loudest < _SILENT_DB + _SOUND_MARGIN_DB:
        return None
    voiced = np.flatnonzero(levels >= loudest - VOICED_RANGE_DB)
    stop = start = int(voiced[-1])
    for index in voiced[::-1]:
        if start - index > BRIDGE_FRAMES + 1:
            break
        start = int(index)
    return start, stop + 1


def voiced_mean(ear: np.ndarray) -> np.ndarray:
    """The ``"voiced-mean"`` view of an ear vector (see the module docstring).

    Parameters
    ----------
    ear : np.ndarray [shape=(715,)]
        The ear's frame-major vector (55 frames × 13 cepstra).

    Returns
    -------
    np.ndarray [shape=(715,), float64]
        55 equal frames ``[0, mean c1, ..., mean c12]``, or a copy of ``ear`` for silence.
    """
    ear = np.asarray(ear, dtype=np.float64)
    if ear.shape != (FEATURE_SIZE,):
        raise ValueError(f"an ear vector has shape ({FEATURE_SIZE},), got {ear.shape}")
    frames = ear.reshape(N_FRAMES, N_CEPSTRA)
    run = voiced_run(frames)
    if run is None:
        return ear.copy()
    start, stop = run
    trim = int(round(TRIM_SHARE * (stop - start)))
    if stop - start - 2 * trim >= 1:
        start, stop = start + trim, stop - trim
    logs = band_log_energies(frames[start:stop])
    logs = np.maximum(logs, logs.max(axis=1, keepdims=True) - SPECTRAL_RANGE_DB * math.log(10.0) / 10.0)
    summary = band_cepstra(logs).mean(axis=0)
    summary[0] = 0.0
    return np.tile(summary, N_FRAMES)


def _frames(ear: np.ndarray) -> np.ndarray:
    return np.array(ear, dtype=np.float64)


def _never(ear: np.ndarray) -> bool:
    return False


def _no_sound(ear: np.ndarray) -> bool:
    return voiced_run(np.asarray(ear, dtype=np.float64).reshape(N_FRAMES, N_CEPSTRA)) is None


@dataclass(frozen=True)
class EarView:
    """A way of reading the (715,) ear vector: ``read`` maps it to (715,) float64; ``is_silent`` says
    whether the view takes it for silence (no request)."""

    name: str
    read: Callable[[np.ndarray], np.ndarray]
    is_silent: Callable[[np.ndarray], bool]


EAR_VIEWS: dict[str, EarView] = {view.name: view for view in (
    EarView("frames", _frames, _never), EarView("voiced-mean", voiced_mean, _no_sound))}
LEGACY_VIEW = "frames"
CURRENT_VIEW = "voiced-mean"


def ear_view(name: str) -> EarView:
    """The view called ``name`` (a key of :data:`EAR_VIEWS`)."""
    try:
        return EAR_VIEWS[name]
    except KeyError:
        raise ValueError(f"unknown ear view {name!r}; views are {', '.join(EAR_VIEWS)}") from None
