"""The robot's ear: one second of sound → 55 frames × 13 mel-frequency cepstral coefficients.

Framing follows Joshi (2003) §3.1.1: audio at 11025 Hz, 256-sample Hamming windows every 200
samples (a 56-sample overlap; 18.1 ms hop), 55 frames per second, 13 coefficients per frame,
715 values in all.

Which cepstrum. The thesis only says "cepstral coefficients". We use the mel-frequency cepstrum
c0..c12 (Davis & Mermelstein 1980): the log energies of 24 triangular filters spaced evenly on
the mel scale (HTK's mel = 2595·log10(1 + f/700)) from 0 Hz to the 5512.5-Hz Nyquist frequency,
followed by an orthonormal DCT-II. The mel spacing approximates the ear's frequency resolution,
and smoothing across each filter makes the envelope (the formants the robot must learn) count
more than the harmonics of f0 — the real cepstrum of a 256-point spectrum separates the two
less cleanly at children's f0. Each frame is pre-emphasised (x[n] − 0.97·x[n−1] inside the frame,
HTK style) so the weak upper formants weigh in. c0 is kept: it carries loudness, which the
robot's ps control changes. Energies are floored at 1e-10 before the natural log, so silence
(and zero padding) gives finite values: c0 = √24·ln(1e-10) ≈ −112.8, c1..c12 = 0.

Everything static — window, pre-emphasis, mel matrix, DCT matrix — is built once, and frames are
processed together (one rfft and two matrix products for 55 frames).
"""

from __future__ import annotations

import functools

import numpy as np

from babbler.ear.resample import TARGET_RATE, get_resampler, validate_sample_rate

__all__ = [
    "FEATURE_SIZE",
    "FRAME_HOP",
    "FRAME_LENGTH",
    "LOG_FLOOR",
    "MAX_CHANNELS",
    "N_CEPSTRA",
    "N_FRAMES",
    "N_MEL_FILTERS",
    "SAMPLE_RATE",
    "band_centres_hz",
    "band_cepstra",
    "band_log_energies",
    "cepstra",
    "encode",
    "frame_cepstra",
    "hz_to_mel",
    "mel_to_hz",
    "validate_audio",
]

SAMPLE_RATE = TARGET_RATE
FRAME_LENGTH = 256
FRAME_HOP = 200
N_FRAMES = 55
N_CEPSTRA = 13
FEATURE_SIZE = N_FRAMES * N_CEPSTRA
N_MEL_FILTERS = 24
PRE_EMPHASIS = 0.97
LOG_FLOOR = 1e-10
MAX_CHANNELS = 8
# Samples covered by the 55 frames of "one second": the last frame starts at 54·200 = 10800.
SECOND_SPAN = (N_FRAMES - 1) * FRAME_HOP + FRAME_LENGTH


def hz_to_mel(hz: np.ndarray) -> np.ndarray:
    """HTK's mel scale of frequencies ``hz`` (any shape, Hz): 2595·log10(1 + f/700)."""
    return 2595.0 * np.log10(1.0 + hz / 700.0)


def mel_to_hz(mel: np.ndarray) -> np.ndarray:
    """The inverse of :func:`hz_to_mel`: Hz of mel values (any shape)."""
    return 700.0 * (10.0 ** (mel / 2595.0) - 1.0)


def _band_edges() -> np.ndarray:
    """(26,) Hz: the mel filters' edges, evenly spaced on the mel axis from 0 Hz to Nyquist."""
    return mel_to_hz(np.linspace(0.0, hz_to_mel(np.array(SAMPLE_RATE / 2.0)), N_MEL_FILTERS + 2))


def band_centres_hz() -> np.ndarray:
    """(24,) Hz: the centre frequency of each mel filter (the peak of its triangle), lowest first."""
    return _band_edges()[1:-1]


@functools.cache
def _analysis_matrices() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(window (256,), mel filterbank (129, 24), DCT-II (24, 13)) — built once, read-only."""
    window = np.hamming(FRAME_LENGTH)
    bin_hz = np.fft.rfftfreq(FRAME_LENGTH, d=1.0 / SAMPLE_RATE)
    edges = _band_edges()
    lower, centre, upper = edges[:-2, None], edges[1:-1, None], edges[2:, None]
    rising = (bin_hz - lower) / (centre - lower)
    falling = (upper - bin_hz) / (upper - centre)
    filterbank = np.maximum(0.0, np.minimum(rising, falling)).T
    if not (filterbank.sum(axis=0) > 0.0).all():
        raise AssertionError("every mel filter must cover at least one FFT bin")
    k = np.arange(N_MEL_FILTERS)
    dct = np.cos(np.pi / N_MEL_FILTERS * (k[:, None] + 0.5) * np.arange(N_CEPSTRA)[None, :])
    dct *= np.sqrt(2.0 / N_MEL_FILTERS)
    dct[:, 0] /= np.sqrt(2.0)
    for matrix in (window, filterbank, dct):
        matrix.setflags(write=False)
    return window, filterbank, dct


def frame_cepstra(frames: np.ndarray) -> np.ndarray:
    """MFCCs of already-cut frames at 11025 Hz.

    Parameters
    ----------
    frames : np.ndarray [shape=(n, 256), float64]
        Raw (unwindowed) samples; no validation is done here.

    Returns
    -------
    np.ndarray [shape=(n, 13), float64]
        c0..c12 per frame.
    """
    window, filterbank, dct = _analysis_matrices()
    emphasised = np.empty_like(frames)
    emphasised[:, 1:] = frames[:, 1:] - PRE_EMPHASIS * frames[:, :-1]
    emphasised[:, 0] = (1.0 - PRE_EMPHASIS) * frames[:, 0]
    emphasised *= window
    spectrum = np.fft.rfft(emphasised, axis=1)
    power = spectrum.real**2 + spectrum.imag**2
    return band_cepstra(np.log(np.maximum(power @ filterbank, LOG_FLOOR)))


def band_log_energies(coefficients: np.ndarray) -> np.ndarray:
    """The smoothed log mel energies that frames' 13 cepstra stand for (the inverse of the truncated DCT).

    Parameters
    ----------
    coefficients : np.ndarray [shape=(n, 13)]
        c0..c12 per frame.

    Returns
    -------
    np.ndarray [shape=(n, 24), float64]
        Natural-log energies of the 24 mel filters, smoothed across filters by the truncation.
    """
    _, _, dct = _analysis_matrices()
    return np.asarray(coefficients, dtype=np.float64) @ dct.T


def band_cepstra(log_energies: np.ndarray) -> np.ndarray:
    """c0..c12 of frames given as (n, 24) natural-log mel energies: the ear's DCT, shape (n, 13)."""
    _, _, dct = _analysis_matrices()
    return np.asarray(log_energies, dtype=np.float64) @ dct


def validate_audio(audio: object) -> np.ndarray:
    """Check and convert audio to a 1-D float64 array.

    Accepts a non-empty, finite, floating-point array of shape (n,) or (n, channels) with
    1 ≤ channels ≤ 8 (the layout soundfile returns); channels are averaged to mono. Nominal
    range is [−1, 1] but nothing is clipped. Raises ``ValueError`` naming the problem otherwise
    (integer PCM must be scaled to float by the caller: its full scale is ambiguous).
    """
    array = np.asarray(audio)
    if array.dtype == np.bool_ or not np.issubdtype(array.dtype, np.floating):
        raise ValueError(f"audio must be a floating-point array (scale integer PCM to [-1, 1]), got dtype {array.dtype}")
    if array.ndim == 2:
        if not 1 <= array.shape[1] <= MAX_CHANNELS:
            raise ValueError(
                f"2-D audio must be (samples, channels) with 1-{MAX_CHANNELS} channels, got shape {array.shape}"
            )
        array = array.mean(axis=1)
    elif array.ndim != 1:
        raise ValueError(f"audio must have shape (n,) or (n, channels), got shape {array.shape}")
    if array.size == 0:
        raise ValueError("audio is empty")
    array = np.asarray(array, dtype=np.float64)
    finite = np.isfinite(array)
    if not finite.all():
        first = int(np.flatnonzero(~finite)[0])
        raise ValueError(f"audio contains {int(array.size - finite.sum())} NaN/Inf sample(s), the first at index {first}")
    return array


def _frames(signal_11025: np.ndarray) -> np.ndarray:
    """All complete 256-sample frames at hops of 200, shape (n_frames, 256) (a strided view)."""
    if signal_11025.size < FRAME_LENGTH:
        return np.zeros((0, FRAME_LENGTH))
    return np.lib.stride_tricks.sliding_window_view(signal_11025, FRAME_LENGTH)[::FRAME_HOP]


def cepstra(audio: np.ndarray, sample_rate: int) -> np.ndarray:
    """MFCCs of every complete frame of ``audio`` after resampling to 11025 Hz.

    Parameters
    ----------
    audio : np.ndarray [shape=(n,) or (n, channels)]
        Float samples (see :func:`validate_audio`).
    sample_rate : int in [4000, 384000]
        Input rate, Hz.

    Returns
    -------
    np.ndarray [shape=(n_frames, 13), float64]
        Frame k starts at resampled sample 200·k; n_frames = 1 + (m − 256) // 200 for m ≥ 256
        resampled samples (0 frames for shorter input).
    """
    samples = validate_audio(audio)
    resampled = get_resampler(validate_sample_rate(sample_rate)).resample(samples)
    return frame_cepstra(_frames(resampled))


def encode(audio: np.ndarray, sample_rate: int) -> np.ndarray:
    """The ear's view of the first second of ``audio``: 715 cepstral values.

    Parameters
    ----------
    audio : np.ndarray [shape=(n,) or (n, channels)]
        Float samples (see :func:`validate_audio`), any length ≥ 1.
    sample_rate : int in [4000, 384000]
        Input rate, Hz (8k, 16k, 22.05k, 44.1k, 48k or any integer rate).

    Returns
    -------
    np.ndarray [shape=(715,), float64]
        Frame-major: ``out[13·k + c]`` is coefficient c of frame k, k = 0..54. The frames cover
        resampled samples 0..11055 (the last frame reaches 31 samples past one second); audio
        shorter than that is zero-padded, i.e. followed by silence, and later audio is ignored.

    Raises
    ------
    ValueError
        Bad audio (empty, NaN/Inf, non-float, wrong shape) or a bad sample rate.
    """
    samples = validate_audio(audio)
    resampler = get_resampler(validate_sample_rate(sample_rate))
    resampled = resampler.resample(samples[: resampler.inputs_needed(SECOND_SPAN)])
    padded = np.zeros(SECOND_SPAN)
    used = min(resampled.size, SECOND_SPAN)
    padded[:used] = resampled[:used]
    return frame_cepstra(_frames(padded)).ravel()
