"""Formant measurement by linear prediction: the one tracker every part of Babbler hears formants with.

``track_formants(audio, sample_rate) -> (n_frames, 3)`` Hz per frame, and
``heard_formants(audio, sample_rate) -> (3,)`` Hz, the median over the frames where all three
were found: what the listening teachers, the learned-vowel criterion
(:mod:`babbler.perceived_vowel`), the report, the page and ``babbler train`` measure.

The method is the textbook autocorrelation LPC of Markel & Gray (1976, *Linear Prediction of
Speech*, ch. 3 and 7): each frame is pre-emphasised, Hamming-windowed and fitted with an
all-pole model by the Levinson-Durbin recursion; the poles (roots of the predictor
polynomial, found as eigenvalues of its companion matrix) with a positive frequency and a
bandwidth ``B = -ln|z| · fs / π`` below :data:`MAX_BANDWIDTH_HZ` are formant candidates, and
the three lowest above :data:`MIN_FORMANT_HZ` are F1-F3. The predictor order follows the
rule of thumb of about one pole per kHz of sampling rate (one pole pair per kHz of bandwidth)
plus one for the glottal source and radiation, made even.

Pure functions of the samples. The running app cannot use Praat (GPL); it is a test-time
oracle only (``tests/backend/teachers/test_listener.py``).
"""

from __future__ import annotations

import functools

import numpy as np

FRAME_SECONDS = 0.025
HOP_SECONDS = 0.010
PRE_EMPHASIS = 0.97
MIN_FORMANT_HZ = 90.0
MAX_BANDWIDTH_HZ = 400.0
# Frames quieter than this RMS (full scale = 1) are silence: no formants are reported there.
SILENCE_RMS = 1e-4
# heard_formants summarises the middle this-many seconds: a held vowel's formants do not move, and the
# tracker's cost grows with the frames (the robot's 1-s utterances are heard on every tick).
SUMMARY_SECONDS = 0.4


def lpc_order(sample_rate: int) -> int:
    """Predictor order ``1 + round(sample_rate / 1000)``, made even (12 at 11025 Hz)."""
    order = 1 + int(round(sample_rate / 1000.0))
    return order + (order % 2)


def _frames(audio: np.ndarray, sample_rate: int) -> np.ndarray:
    length = max(1, int(round(FRAME_SECONDS * sample_rate)))
    hop = max(1, int(round(HOP_SECONDS * sample_rate)))
    if audio.size < length:
        return np.zeros((0, length))
    starts = np.arange(0, audio.size - length + 1, hop)
    return audio[starts[:, None] + np.arange(length)[None, :]]


@functools.lru_cache(maxsize=8)
def _window(length: int) -> np.ndarray:
    """The Hamming window of ``length`` samples, read-only (the same one for every frame of every call)."""
    window = np.hamming(length)
    window.setflags(write=False)
    return window


def _levinson(autocorrelation: np.ndarray, order: int) -> np.ndarray:
    """Predictor polynomials ``a`` (n, order + 1), ``a[:, 0] = 1``, for autocorrelations (n, order + 1)."""
    n = autocorrelation.shape[0]
    a = np.zeros((n, order + 1))
    a[:, 0] = 1.0
    error = autocorrelation[:, 0].copy()
    for i in range(1, order + 1):
        acc = np.einsum("nj,nj->n", a[:, :i], autocorrelation[:, i:0:-1])
        reflection = -acc / error
        a[:, 1:i + 1] = a[:, 1:i + 1] + reflection[:, None] * a[:, i - 1::-1][:, :i]
        a[:, i] = reflection
        error = error * (1.0 - reflection**2)
    return a


def track_formants(audio: np.ndarray, sample_rate: int) -> np.ndarray:
    """F1-F3 per frame of ``audio``.

    Parameters
    ----------
    audio : ndarray, shape (n,), float
        Mono samples, full scale 1.
    sample_rate : int > 0
        Hz.

    Returns
    -------
    ndarray, shape (n_frames, 3), float64
        Hz per 25-ms frame (10-ms hop), lowest first; ``NaN`` where a frame is silent or
        has fewer formant candidates. ``n_frames`` is 0 when ``audio`` is shorter than a frame.
    """
    samples = np.asarray(audio, dtype=np.float64)
    if samples.ndim != 1:
        raise ValueError(f"audio must be 1-d, got shape {samples.shape}")
    if not isinstance(sample_rate, (int, np.integer)) or sample_rate <= 0:
        raise ValueError(f"sample_rate must be a positive integer, got {sample_rate!r}")
    if not np.all(np.isfinite(samples)):
        raise ValueError("audio must be finite")
    frames = _frames(samples, int(sample_rate))
    result = np.full((frames.shape[0], 3), np.nan)
    if frames.shape[0] == 0:
        return result
    voiced = np.sqrt(np.mean(frames**2, axis=1)) >= SILENCE_RMS
    if not voiced.any():
        return result
    frames = frames[voiced]
    emphasised = np.concatenate([frames[:, :1], frames[:, 1:] - PRE_EMPHASIS * frames[:, :-1]], axis=1)
    windowed = emphasised * _window(frames.shape[1])[None, :]
    order = lpc_order(int(sample_rate))
    spectrum = np.fft.rfft(windowed, n=2 * frames.shape[1], axis=1)
    autocorrelation = np.fft.irfft(np.abs(spectrum) ** 2, axis=1)[:, :order + 1]
    # A tiny white-noise floor keeps the recursion stable on near-periodic frames.
    autocorrelation[:, 0] *= 1.0 + 1e-9
    a = _levinson(autocorrelation, order)
    companion = np.zeros((a.shape[0], order, order))
    companion[:, 0, :] = -a[:, 1:]
    companion[:, np.arange(1, order), np.arange(order - 1)] = 1.0
    roots = np.linalg.eigvals(companion)
    frequency = np.angle(roots) * sample_rate / (2.0 * np.pi)
    bandwidth = -np.log(np.maximum(np.abs(roots), 1e-12)) * sample_rate / np.pi
    usable = (np.imag(roots) > 0) & (frequency > MIN_FORMANT_HZ) & (bandwidth < MAX_BANDWIDTH_HZ)
    candidates = np.sort(np.where(usable, frequency, np.inf), axis=1)[:, :3]
    candidates[~np.isfinite(candidates)] = np.nan
    result[voiced] = candidates
    return result


def heard_formants(audio: np.ndarray | None, sample_rate: int) -> np.ndarray | None:
    """F1-F3 of a (static) vowel: the median of each over the frames where all three were found.

    Parameters
    ----------
    audio : ndarray, shape (n,), float, or None
        Mono samples, full scale 1.
    sample_rate : int > 0
        Hz.

    Returns
    -------
    ndarray, shape (3,), float64, or None
        Hz, lowest first; None when no frame has three formants (silence, a closed tract, a
        buffer shorter than a frame, or no audio). Only the middle :data:`SUMMARY_SECONDS` are
        analysed.
    """
    if audio is None:
        return None
    keep = int(round(SUMMARY_SECONDS * sample_rate)) if isinstance(sample_rate, (int, np.integer)) else 0
    if 0 < keep < len(audio):
        start = (len(audio) - keep) // 2
        audio = audio[start:start + keep]
    tracks = track_formants(audio, sample_rate)
    complete = tracks[~np.isnan(tracks).any(axis=1)]
    if complete.shape[0] == 0:
        return None
    return np.median(complete, axis=0)


def measure_formants(audio: np.ndarray, sample_rate: int) -> list[float | None]:
    """:func:`heard_formants` as three plain numbers (Hz) for reports and JSON, ``None`` each when none is heard."""
    heard = heard_formants(audio, sample_rate)
    return [None, None, None] if heard is None else [float(f) for f in heard]
