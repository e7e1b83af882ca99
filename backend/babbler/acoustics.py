"""Formant measurement by linear prediction, for reports and the ``train`` summary.

The running app cannot use Praat (GPL; it is a test-time oracle only), so the robot's
learned vowels are measured here with the autocorrelation method of linear prediction
(Makhoul 1975, "Linear prediction: a tutorial review", Proc. IEEE 63(4), eqs. 37-38,
Levinson–Durbin recursion): pre-emphasis, 25-ms Gaussian-like (Hann) frames every 10 ms,
LPC of order ``2 + sample_rate / 1000``, roots of the predictor polynomial, and formant
candidates = pole angles with bandwidth below 500 Hz and frequency above 90 Hz. The
reported value per formant is the median over the central 80 % of the frames (the same
summary the Praat check uses).
"""

from __future__ import annotations

import numpy as np


def _lpc(frames: np.ndarray, order: int) -> np.ndarray:
    """(n, order + 1) predictor polynomials [1, a1, …] of (n, length) windowed frames (autocorrelation method).

    The n Toeplitz systems are solved in one batched call; a silent frame gets [1, 0, …, 0].
    """
    length = frames.shape[1]
    spectrum = np.fft.rfft(frames, 2 * length, axis=1)
    autocorrelation = np.fft.irfft(np.abs(spectrum) ** 2, axis=1)[:, : order + 1]
    silent = autocorrelation[:, 0] <= 1e-12
    autocorrelation[:, 0] *= 1.0 + 1e-9  # white-noise correction keeps the Toeplitz systems well posed
    lags = np.abs(np.arange(order)[:, None] - np.arange(order)[None, :])
    systems = autocorrelation[:, lags]  # (n, order, order) Toeplitz matrices
    systems[silent] = np.eye(order)
    coefficients = np.linalg.solve(systems, -autocorrelation[:, 1:, None])[:, :, 0]
    coefficients[silent] = 0.0
    return np.concatenate([np.ones((len(frames), 1)), coefficients], axis=1)


def _roots(polynomials: np.ndarray) -> np.ndarray:
    """(n, order) complex roots of (n, order + 1) monic polynomials: eigenvalues of their companion matrices."""
    count, size = polynomials.shape
    companion = np.zeros((count, size - 1, size - 1))
    companion[:, 0, :] = -polynomials[:, 1:]
    companion[:, np.arange(1, size - 1), np.arange(size - 2)] = 1.0
    return np.linalg.eigvals(companion)


def measure_formants(audio: np.ndarray, sample_rate: int, count: int = 3) -> list[float | None]:
    """The first ``count`` formant frequencies (Hz) of a static vowel.

    Args:
        audio: (n,) mono samples.
        sample_rate: Hz.
        count: how many formants to return.

    Returns:
        ``count`` values in Hz, ``None`` where no frame had that many formants (e.g. silence).
    """
    audio = np.asarray(audio, dtype=np.float64)
    if audio.ndim != 1 or not np.all(np.isfinite(audio)):
        raise ValueError("audio must be a finite 1-D array")
    emphasised = np.append(audio[0], audio[1:] - 0.97 * audio[:-1])
    frame_length = int(round(0.025 * sample_rate))
    hop = int(round(0.010 * sample_rate))
    window = np.hanning(frame_length)
    order = 2 + sample_rate // 1000
    tracks: list[list[float]] = [[] for _ in range(count)]
    starts = np.arange(0, max(len(emphasised) - frame_length, 0) + 1, hop)
    frames = np.zeros((0, frame_length))
    if len(emphasised) >= frame_length:
        frames = emphasised[starts[:, None] + np.arange(frame_length)[None, :]]
        frames = frames[np.max(np.abs(frames), axis=1) >= 1e-6]
    all_roots = _roots(_lpc(frames * window, order)) if len(frames) else np.zeros((0, order), dtype=complex)
    for roots in all_roots:
        roots = roots[np.imag(roots) > 0]
        frequencies = np.angle(roots) * sample_rate / (2 * np.pi)
        bandwidths = -np.log(np.abs(roots)) * sample_rate / np.pi
        keep = (bandwidths < 500) & (frequencies > 90) & (frequencies < sample_rate / 2 - 50)
        found = np.sort(frequencies[keep])
        for index in range(min(count, len(found))):
            tracks[index].append(float(found[index]))
    result: list[float | None] = []
    for track in tracks:
        if not track:
            result.append(None)
            continue
        values = np.array(track)
        trim = int(0.1 * len(values))
        central = values[trim : len(values) - trim] if len(values) > 2 * trim else values
        result.append(float(np.median(central)))
    return result
