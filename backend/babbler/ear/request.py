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
``"voiced-envelope"`` (:func:`voiced_envelope`, the current view)
    the same voiced run, but its mean log mel spectrum is replaced by a 4-pole model of it
    (:func:`all_pole_envelope`, after Hermansky's PLP) before the cepstrum: two broad peaks,
    where the vowel's F1 and F2 region lie, without the upper-formant levels, valley depths
    and source tilt by which one speaker's vowel differs from another's. All 55 frames hold
    c1..c12 of that envelope, c0 = 0. Silence is passed on unchanged.
``"voiced-envelope-f3"`` (:func:`voiced_envelope_f3`, compared, not used)
    ``"voiced-envelope"`` after an intrinsic speaker normalisation: the voiced run's mean log
    mel spectrum is warped along frequency by α = F3_ref / F3 (:func:`speaker_warp`), F3 read
    off a 10-pole model of the same spectrum (:func:`third_formant`), as vocal-tract-length
    normalisation does, before the 4-pole envelope. Measured against ``"voiced-envelope"`` by
    ``babbler bench contexts --compare``: it does not bring another speaker's vowel closer
    (docs/decisions/one-vowel-one-context.md), so no brain is born with it.
``"frames"``
    the ear's vector as it is (the robot before the views; brains saved then keep it).

A brain keeps the view it was born with (its statistics and prototypes are in its units).

Silence is no request: the ``"voiced-*"`` views pass it on as it is, far from every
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
    SAMPLE_RATE,
    band_centres_hz,
    band_cepstra,
    band_log_energies,
    hz_to_mel,
    mel_to_hz,
)

__all__ = [
    "ALL_POLE_ORDER",
    "BRIDGE_FRAMES",
    "CURRENT_VIEW",
    "EAR_VIEWS",
    "EarView",
    "F3_MODEL_ORDER",
    "F3_RANGE_HZ",
    "F3_REFERENCE_HZ",
    "LEGACY_VIEW",
    "SPECTRAL_RANGE_DB",
    "LOUDNESS_EXPONENT",
    "MEAN_VIEW",
    "TRIM_SHARE",
    "VOICED_RANGE_DB",
    "WARP_BOUNDS",
    "WARP_VIEW",
    "all_pole_envelope",
    "all_pole_resonances",
    "ear_view",
    "frame_levels",
    "speaker_warp",
    "third_formant",
    "voiced_envelope",
    "voiced_envelope_f3",
    "voiced_mean",
    "voiced_run",
    "warp_spectrum",
]

VOICED_RANGE_DB = 15.0
BRIDGE_FRAMES = 5
TRIM_SHARE = 0.15
SPECTRAL_RANGE_DB = 30.0
ALL_POLE_ORDER = 4
LOUDNESS_EXPONENT = 1.0 / 3.0
# The speaker warp of "voiced-envelope-f3". F3 of these five vowels lies at 2.4-2.6 kHz for men
# and ~2.8-3.1 kHz for women (Peterson & Barney 1952); the reference and bounds were chosen on
# exploratory takes (seed 100), not on the bench's seeds.
F3_REFERENCE_HZ = 2750.0
F3_RANGE_HZ = (1900.0, 3800.0)
F3_MODEL_ORDER = 10
WARP_BOUNDS = (0.8, 1.25)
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


def _steady_log_spectra(ear: np.ndarray) -> np.ndarray | None:
    """(n, 24) natural-log mel energies of the trimmed voiced run, floored (steps 1-3), or None for silence."""
    ear = np.asarray(ear, dtype=np.float64)
    if ear.shape != (FEATURE_SIZE,):
        raise ValueError(f"an ear vector has shape ({FEATURE_SIZE},), got {ear.shape}")
    frames = ear.reshape(N_FRAMES, N_CEPSTRA)
    run = voiced_run(frames)
    if run is None:
        return None
    start, stop = run
    trim = int(round(TRIM_SHARE * (stop - start)))
    if stop - start - 2 * trim >= 1:
        start, stop = start + trim, stop - trim
    logs = band_log_energies(frames[start:stop])
    return np.maximum(logs, logs.max(axis=1, keepdims=True) - SPECTRAL_RANGE_DB * math.log(10.0) / 10.0)


def _summarised(ear: np.ndarray, summary: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """55 copies of ``summary(steady log spectra)`` (13 cepstra) with c0 = 0, or a copy of ``ear`` for silence."""
    logs = _steady_log_spectra(ear)
    if logs is None:
        return np.array(ear, dtype=np.float64)
    cepstra = summary(logs)
    cepstra[0] = 0.0
    return np.tile(cepstra, N_FRAMES)


def voiced_mean(ear: np.ndarray) -> np.ndarray:
    """The ``"voiced-mean"`` view of a (715,) ear vector (see the module docstring): (715,) float64,
    55 equal frames ``[0, mean c1, ..., mean c12]``, or a copy of ``ear`` for silence."""
    return _summarised(ear, lambda logs: band_cepstra(logs).mean(axis=0))


def _levinson(autocorrelation: np.ndarray, order: int) -> tuple[np.ndarray, float]:
    """Predictor [1, a1, ..., a_order] and residual energy of an autocorrelation sequence (Makhoul 1975,
    eqs. 38a-e, the Levinson-Durbin recursion)."""
    predictor = np.zeros(order + 1)
    predictor[0] = 1.0
    error = float(autocorrelation[0])
    for i in range(1, order + 1):
        reflection = -float(autocorrelation[i] + predictor[1:i] @ autocorrelation[i - 1 : 0 : -1]) / error
        predictor[1 : i + 1] += reflection * np.concatenate([predictor[i - 1 : 0 : -1], [1.0]])
        error *= 1.0 - reflection * reflection
    return predictor, error


def _all_pole_model(log_energies: np.ndarray, order: int) -> tuple[np.ndarray, float]:
    """Predictor [1, a1, ..., a_order] and residual energy of the PLP-style model of (24,) natural-log mel
    energies (see :func:`all_pole_envelope`): angle π of the model is the Nyquist frequency, and angle
    π·k/25 the k-th band's centre, on the mel axis."""
    logs = np.asarray(log_energies, dtype=np.float64)
    compressed = np.exp(LOUDNESS_EXPONENT * (logs - logs.max()))
    samples = np.concatenate([compressed[:1], compressed, compressed[-1:]])
    autocorrelation = np.fft.ifft(np.concatenate([samples, samples[-2:0:-1]])).real[: order + 1]
    return _levinson(autocorrelation, order)


def all_pole_envelope(log_energies: np.ndarray, order: int = ALL_POLE_ORDER) -> np.ndarray:
    """A low-order all-pole model of a mel spectrum, in the manner of PLP (Hermansky 1990).

    Hermansky, "Perceptual linear predictive (PLP) analysis of speech", JASA 87(4), 1990: the
    auditory spectrum is compressed by the intensity-loudness power law (cube root, his eq. 6),
    its inverse DFT taken as an autocorrelation, and an all-pole model of low order fitted; a
    low order keeps the vowel's first two "effective formants" and drops the finer detail
    (upper-formant levels, valley depths) in which speakers differ. Here the 24 mel bands are
    the auditory spectrum: their centres are evenly spaced on the mel axis, and with the band
    values repeated at 0 Hz and at the Nyquist frequency they are 26 equally spaced samples
    of it, 0 to π.

    Parameters
    ----------
    log_energies : np.ndarray [shape=(24,)]
        Natural-log mel energies.
    order : int
        Poles of the model (even: order / 2 resonances).

    Returns
    -------
    np.ndarray [shape=(24,), float64]
        The model's natural-log energies at the 24 band centres, up to a constant (its level is
        not kept: the view drops c0).
    """
    predictor, error = _all_pole_model(log_energies, order)
    angles = np.pi * np.arange(1, N_MEL_FILTERS + 1) / (N_MEL_FILTERS + 1)
    response = np.exp(-1j * np.outer(angles, np.arange(order + 1))) @ predictor
    return (math.log(max(error, 1e-300)) - np.log(np.abs(response) ** 2)) / LOUDNESS_EXPONENT


def voiced_envelope(ear: np.ndarray) -> np.ndarray:
    """The ``"voiced-envelope"`` view of a (715,) ear vector (see the module docstring): (715,) float64,
    55 equal frames ``[0, c1, ..., c12]`` of :func:`all_pole_envelope` of the voiced run's mean log
    mel spectrum, or a copy of ``ear`` for silence."""
    return _summarised(ear, lambda logs: band_cepstra(all_pole_envelope(logs.mean(axis=0))[None, :])[0])


def all_pole_resonances(log_energies: np.ndarray, order: int = F3_MODEL_ORDER) -> np.ndarray:
    """The resonance frequencies of a PLP-style all-pole model of a mel spectrum.

    The model is :func:`all_pole_envelope`'s at a higher order; each complex pole pair is one
    resonance, at the pole's angle on the mel axis (π = Nyquist), converted to Hz (Markel & Gray
    1976, ch. 7, read formants from the predictor's roots in the same way, on a linear axis).

    Parameters
    ----------
    log_energies : np.ndarray [shape=(24,)]
        Natural-log mel energies.
    order : int
        Poles of the model.

    Returns
    -------
    np.ndarray [shape=(k,), float64]
        Hz, ascending, one per pole with a positive angle (k ≤ order / 2).
    """
    predictor, _ = _all_pole_model(log_energies, order)
    roots = np.roots(predictor)
    angles = np.angle(roots[roots.imag > 0.0])
    nyquist_mel = float(hz_to_mel(np.array(SAMPLE_RATE / 2.0)))
    return np.sort(mel_to_hz(angles / np.pi * nyquist_mel))


def third_formant(log_energies: np.ndarray) -> float | None:
    """F3 (Hz) of a (24,) natural-log mel spectrum: the lowest resonance of :func:`all_pole_resonances` within
    :data:`F3_RANGE_HZ`, or None when there is none.

    The range excludes F2 of back and central vowels and F4 of adult speakers (Peterson & Barney 1952):
    the lowest resonance in it is F3, or F2 of a front vowel whose F2 and F3 the 13 cepstra merge.
    """
    resonances = all_pole_resonances(log_energies)
    found = resonances[(resonances >= F3_RANGE_HZ[0]) & (resonances <= F3_RANGE_HZ[1])]
    return float(found[0]) if found.size else None


def speaker_warp(log_energies: np.ndarray) -> float:
    """The frequency warp α = F3_ref / F3 of a (24,) natural-log mel spectrum, within :data:`WARP_BOUNDS`.

    F3 barely depends on the vowel but scales with the speaker's vocal-tract length; Nordström &
    Lindblom (1975, "A normalization procedure for vowel formant data", Proc. 8th ICPhS) scale a
    speaker's formants by the ratio of a reference F3 to the speaker's. α > 1: a longer tract than
    the reference, whose spectrum is moved up. 1.0 when :func:`third_formant` finds no F3.
    """
    f3 = third_formant(log_energies)
    if f3 is None:
        return 1.0
    return float(np.clip(F3_REFERENCE_HZ / f3, *WARP_BOUNDS))


def warp_spectrum(log_energies: np.ndarray, alpha: float) -> np.ndarray:
    """A (24,) natural-log mel spectrum warped along frequency by ``alpha``: S_w(f) = S(f / α) at the band centres.

    A linear scaling of the frequency axis, as in vocal-tract-length normalisation (Lee & Rose 1998,
    IEEE Trans. Speech Audio Process. 6(1)); values between band centres are interpolated linearly
    on the Hz axis, and beyond the outer centres the outer bands are held.
    """
    centres = band_centres_hz()
    return np.interp(centres / float(alpha), centres, np.asarray(log_energies, dtype=np.float64))


def _warped_envelope(logs: np.ndarray) -> np.ndarray:
    mean = logs.mean(axis=0)
    return band_cepstra(all_pole_envelope(warp_spectrum(mean, speaker_warp(mean)))[None, :])[0]


def voiced_envelope_f3(ear: np.ndarray) -> np.ndarray:
    """The ``"voiced-envelope-f3"`` view of a (715,) ear vector (see the module docstring): (715,) float64,
    55 equal frames ``[0, c1, ..., c12]`` of the 4-pole envelope of the voiced run's mean log mel spectrum
    warped by :func:`speaker_warp`, or a copy of ``ear`` for silence."""
    return _summarised(ear, _warped_envelope)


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
    EarView("frames", _frames, _never), EarView("voiced-mean", voiced_mean, _no_sound),
    EarView("voiced-envelope", voiced_envelope, _no_sound),
    EarView("voiced-envelope-f3", voiced_envelope_f3, _no_sound))}
LEGACY_VIEW = "frames"
MEAN_VIEW = "voiced-mean"
CURRENT_VIEW = "voiced-envelope"
WARP_VIEW = "voiced-envelope-f3"  # compared by the bench; no brain is born with it


def ear_view(name: str) -> EarView:
    """The view called ``name`` (a key of :data:`EAR_VIEWS`)."""
    try:
        return EAR_VIEWS[name]
    except KeyError:
        raise ValueError(f"unknown ear view {name!r}; views are {', '.join(EAR_VIEWS)}") from None
