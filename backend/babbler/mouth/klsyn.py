"""A KLSYN88-style cascade formant synthesizer for static vowels, vectorised with numpy/scipy.

Signal path ([K80], [KK90]; synth.md §3):

1. KLGLOTT88 voicing at 4× the model rate from a continuous phase accumulator (fractional
   periods are exact), with KLSYN88 flutter, then decimated with ``scipy.signal.resample_poly``
   (Kaiser-windowed FIR, the same design as resample_poly's default). The closure
   discontinuity would otherwise alias, because the flow derivative falls only ~6 dB/oct.
2. Spectral tilt TL: a one-pole low-pass whose pole is solved in closed form for "TL dB down
   at 3 kHz" at any sample rate (it replaces Klatt's 10-kHz table).
3. Aspiration AH: Gaussian noise through a one-pole low-pass (Klatt's 0.75 pole at 10 kHz,
   re-derived for the sample rate), halved in the closed phase while voicing is on.
4. One ``scipy.signal.sosfilt`` over the stacked second-order sections: nasal zero and pole,
   tracheal zero and pole (each pair skipped while it cancels), F(nf)…F1 Klatt resonators
   with unit DC gain, so relative formant levels come out right by construction.
5. A *fixed* output gain (no per-utterance normalisation: AV and AH differences remain audible
   and measurable, +9 dB per doubling of ps); resampling to the requested output rate; a soft
   limiter that is the identity below |x| = 0.7 and bends smoothly toward 0.99 above it, so
   |x| < 1 always; float32 out.

Native rate [ours]. The model runs at 11025 Hz (the default of Klatt's own C ``klsyn``), its
source at 44100 Hz, and any other output rate is reached by ``resample_poly`` (``up/down`` from
``math.gcd``). A Klatt resonator's response away from its peak depends on the sample rate (its
poles "wrap" at the Nyquist frequency, which at 10-11 kHz stands in for the missing higher-pole
correction [K80]); rendering the same filters at 48 kHz would make the same vowel 10-20 dB
duller above 3 kHz. Fixing the model's rate makes a vowel sound and measure the same at every
output rate; above 5.5 kHz the output is empty, as in KLSYN88 at its own rate.

Scale: the source derivative is ``E·(2x − 3x²)`` over the open phase (x = time since opening
/ open phase), Klatt's normalisation of a fixed closure slope (the mid/high-frequency level is
independent of OQ and F0, while H1 grows with OQ); dB levels map to linear gain
``10^((L − 60)/20)``, so AV = 60 dB gives E = 1. ``OUTPUT_GAIN`` puts the man's /ɑ/ target
(ps 8 cm H2O) at about −26 dBFS RMS (his neutral default posture near −31 dBFS), leaving
~13 dB of headroom: every vowel target of every voice stays below the limiter's knee up to
ps = 20 cm H2O; only extreme postures reach it. Aspiration at AH = AV has the RMS (after its
low-pass, before gating) of the voicing derivative at OQ = 50 % [ours].
Output is deterministic: voicing has no randomness and the noise comes from
``numpy.random.default_rng(seed)``.
"""

from __future__ import annotations

import functools
import math
import numbers
import operator

import numpy as np
from scipy import signal

from babbler import validation
from babbler.errors import InvalidInput
from babbler.mouth.hl_to_kl import KLParams

__all__ = [
    "DEFAULT_SAMPLE_RATE",
    "MAX_DURATION",
    "MAX_SAMPLE_RATE",
    "MIN_SAMPLE_RATE",
    "NATIVE_RATE",
    "OUTPUT_GAIN",
    "cascade_sos",
    "soft_limit",
    "synthesize",
    "tilt_pole",
    "validate_sample_rate",
]

DEFAULT_SAMPLE_RATE = 11025
NATIVE_RATE = 11025
MIN_SAMPLE_RATE = 8000
MAX_SAMPLE_RATE = 192000
MAX_DURATION = 60.0  # seconds
OVERSAMPLING = 4
OUTPUT_GAIN = 0.05
LIMITER_KNEE = 0.7
LIMITER_CEILING = 0.99

_FLUTTER_HZ = (12.7, 7.1, 4.7)  # [KK90]
_TILT_REFERENCE_HZ = 3000.0
_NOISE_POLE_AT_10K = 0.75  # Klatt's aspiration low-pass, designed at 10 kHz
# RMS of E·(2x − 3x²) at OQ = 50 %: sqrt(OQ · ∫₀¹ (2x − 3x²)² dx) = sqrt(0.5 · 2/15).
_VOICING_RMS_AT_HALF_OQ = math.sqrt(0.5 * 2.0 / 15.0)


def validate_sample_rate(sample_rate: object) -> int:
    """``sample_rate`` as an int in [8000, 192000] Hz; ``ValueError`` naming the problem otherwise."""
    return validation.sample_rate(sample_rate, MIN_SAMPLE_RATE, MAX_SAMPLE_RATE)


def _db_to_gain(level_db: float) -> float:
    """Klatt level (dB, 0 = off) → linear gain, 60 dB ↔ 1."""
    return 10.0 ** ((level_db - 60.0) / 20.0) if level_db > 0.0 else 0.0


def _resonator(frequency: float, bandwidth: float, sample_rate: int) -> list[float]:
    """SOS row of the [K80] resonator y = A·x + B·y₋₁ + C·y₋₂ (unit gain at DC)."""
    r = math.exp(-math.pi * bandwidth / sample_rate)
    b = 2.0 * r * math.cos(2.0 * math.pi * frequency / sample_rate)
    c = -r * r
    return [1.0 - b - c, 0.0, 0.0, 1.0, -b, -c]


def _antiresonator(frequency: float, bandwidth: float, sample_rate: int) -> list[float]:
    """SOS row of the [K80] antiresonator: the FIR inverse of :func:`_resonator`."""
    a, _, _, _, minus_b, minus_c = _resonator(frequency, bandwidth, sample_rate)
    return [1.0 / a, minus_b / a, minus_c / a, 1.0, 0.0, 0.0]


def cascade_sos(kl: KLParams) -> np.ndarray:
    """The vocal-tract cascade at the native 11025 Hz as second-order sections, shape (n_sections, 6).

    Rows (float64): nasal zero and pole and tracheal zero and pole, each pair only when it does
    not cancel, then F(nf)…F1.
    """
    rows = []
    for zero, zero_bw, pole, pole_bw in ((kl.fnz, kl.bnz, kl.fnp, kl.bnp), (kl.ftz, kl.btz, kl.ftp, kl.btp)):
        if (zero, zero_bw) != (pole, pole_bw):
            rows.append(_antiresonator(zero, zero_bw, NATIVE_RATE))
            rows.append(_resonator(pole, pole_bw, NATIVE_RATE))
    for frequency, bandwidth in reversed(list(zip(kl.formants[: kl.nf], kl.bandwidths[: kl.nf], strict=True))):
        rows.append(_resonator(frequency, bandwidth, NATIVE_RATE))
    return np.array(rows, dtype=np.float64)


def tilt_pole(tl_db: float, sample_rate: int) -> float:
    """Pole d of the tilt low-pass y = (1 − d)·x + d·y₋₁ that is ``tl_db`` down at 3 kHz [ours].

    From |H(ω₃)|² = g² with g = 10^(−TL/20): d = q − √(q² − 1), q = (1 − g²·cos ω₃)/(1 − g²).
    TL ≤ 0 gives d = 0 (no tilt).
    """
    if tl_db <= 0.0:
        return 0.0
    g2 = 10.0 ** (-tl_db / 10.0)
    q = (1.0 - g2 * math.cos(2.0 * math.pi * _TILT_REFERENCE_HZ / sample_rate)) / (1.0 - g2)
    return q - math.sqrt(q * q - 1.0)


def _noise_pole(sample_rate: int) -> float:
    """Klatt's 0.75 aspiration pole at 10 kHz, with the same time constant at ``sample_rate``."""
    return _NOISE_POLE_AT_10K ** (10000.0 / sample_rate)


def _noise_std() -> float:
    """Std of the white noise so that the low-passed aspiration matches the voicing scale.

    The unit-DC-gain low-pass output has RMS σ·√((1 − p)/(1 + p)); we set it to the RMS of the
    voicing derivative at OQ 50 % [ours].
    """
    p = _noise_pole(NATIVE_RATE)
    return _VOICING_RMS_AT_HALF_OQ * math.sqrt((1.0 + p) / (1.0 - p))


@functools.lru_cache(maxsize=4)
def _clock(rate: int, n_samples: int) -> tuple[np.ndarray, np.ndarray]:
    """Time t (s) and the flutter phase integral Σᵢ (1 − cos 2πfᵢt)/(2πfᵢ) (s), each (n_samples,).

    KLSYN88 flutter is ΔF0(t) = (FL/50)(F0/100)·Σᵢ sin 2πfᵢt Hz [KK90]; integrating it in closed
    form lets the phase accumulator be two multiply-adds per sample. Cached read-only arrays.
    """
    t = np.arange(n_samples, dtype=np.float64) / rate
    integral = np.zeros(n_samples)
    for f in _FLUTTER_HZ:
        integral += (1.0 - np.cos(2.0 * np.pi * f * t)) / (2.0 * np.pi * f)
    t.setflags(write=False)
    integral.setflags(write=False)
    return t, integral


@functools.lru_cache(maxsize=1)
def _decimation_taps() -> np.ndarray:
    """The anti-alias FIR for 4:1 decimation (resample_poly's default Kaiser β = 5 design), float32.

    float32 like the pulse it filters, which keeps resample_poly in single precision (faster; the
    source needs no more than ~1e-7 relative precision)."""
    taps = signal.firwin(2 * 10 * OVERSAMPLING + 1, 1.0 / OVERSAMPLING, window=("kaiser", 5.0)).astype(np.float32)
    taps.setflags(write=False)
    return taps


@functools.lru_cache(maxsize=8)
def _output_taps(up: int, down: int) -> np.ndarray:
    """Anti-alias / anti-image FIR for native → output rate (resample_poly's default design)."""
    max_rate = max(up, down)
    taps = signal.firwin(2 * 10 * max_rate + 1, 1.0 / max_rate, window=("kaiser", 5.0))
    taps.setflags(write=False)
    return taps


def _open_phase_position(kl: KLParams, rate: int, n_samples: int) -> np.ndarray:
    """x = (time since the glottis opened) / (open phase) at ``rate`` Hz; shape (n_samples,), float32.

    x < 1 during the open phase, 1 ≤ x < 100/OQ while closed. The phase accumulator is float64
    (hundreds of cycles must keep sub-sample precision); x itself only needs float32.
    """
    t, flutter = _clock(rate, n_samples)
    cycles = np.multiply(flutter, (kl.fl / 50.0) * (kl.f0 / 100.0))
    cycles += kl.f0 * t
    cycles -= np.floor(cycles)
    position = np.empty(n_samples, dtype=np.float32)
    np.multiply(cycles, 100.0 / kl.oq, out=position, casting="same_kind")
    return position


def _voicing(position: np.ndarray) -> np.ndarray:
    """KLGLOTT88 flow derivative E·(2x − 3x²) in the open phase, 0 after closure (E = 1) [KK90]."""
    pulse = np.float32(2.0) - np.float32(3.0) * position
    pulse *= position
    pulse *= position < 1.0
    return pulse


def _voicing_source(kl: KLParams, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Tilted, scaled voicing at the native rate, (n,) float64, and its open-phase mask, (n,) bool."""
    position = _open_phase_position(kl, OVERSAMPLING * NATIVE_RATE, OVERSAMPLING * n)
    voicing = signal.resample_poly(_voicing(position), 1, OVERSAMPLING, window=_decimation_taps())
    d = tilt_pole(kl.tl, NATIVE_RATE)
    if d > 0.0:
        voicing = signal.lfilter([(1.0 - d) * _db_to_gain(kl.av)], [1.0, -d], voicing)
    else:
        voicing = np.multiply(voicing, _db_to_gain(kl.av), dtype=np.float64)
    return voicing, position[::OVERSAMPLING] < 1.0


@functools.lru_cache(maxsize=8)
def _white_noise(seed: int, n: int) -> np.ndarray:
    """(n,) standard normal draws of ``default_rng(seed)``, read-only.

    Cached: seeding a generator costs more than the draws, and a benchmark renders every posture with
    one seed and length."""
    noise = np.random.default_rng(seed).standard_normal(n)
    noise.setflags(write=False)
    return noise


def _aspiration(kl: KLParams, n: int, seed: int, open_phase: np.ndarray | None) -> np.ndarray:
    """Low-passed Gaussian noise at level AH, halved outside ``open_phase`` when voiced; (n,) float64."""
    p = _noise_pole(NATIVE_RATE)
    noise = _white_noise(operator.index(seed), n)
    noise = signal.lfilter([(1.0 - p) * _noise_std() * _db_to_gain(kl.ah)], [1.0, -p], noise)
    if open_phase is not None:
        noise *= np.where(open_phase, 1.0, 0.5)
    return noise


def soft_limit(x: np.ndarray) -> np.ndarray:
    """Identity for |x| ≤ 0.7; above, 0.7 + 0.29·tanh((|x| − 0.7)/0.29) with the sign kept.

    Continuous with slope 1 at the knee and bounded by 0.99, so the output never clips.
    Returns a new array of the same shape and dtype.
    """
    y = np.array(x, copy=True)
    over = np.abs(y) > LIMITER_KNEE
    if over.any():
        room = LIMITER_CEILING - LIMITER_KNEE
        magnitude = LIMITER_KNEE + room * np.tanh((np.abs(y[over]) - LIMITER_KNEE) / room)
        y[over] = np.copysign(magnitude, y[over])
    return y


def synthesize(
    kl: KLParams,
    *,
    sample_rate: int = DEFAULT_SAMPLE_RATE,
    duration: float = 1.0,
    seed: int = 0,
) -> np.ndarray:
    """Render a static vowel.

    Parameters
    ----------
    kl : KLParams
        Klatt values (from :func:`babbler.mouth.hl_to_kl`).
    sample_rate : int in [8000, 192000]
        Output rate, Hz; the model runs at 11025 Hz and is resampled to it (see module notes).
    duration : float in (0, 60]
        Seconds; the output has ``round(duration · sample_rate)`` samples.
    seed : int
        Seed of the aspiration noise; the same (kl, sample_rate, duration, seed) gives the
        same samples.

    Returns
    -------
    np.ndarray [shape=(n,), float32]
        Audio in (−1, 1): exactly zero when ``kl.is_silent``.
    """
    rate = validate_sample_rate(sample_rate)
    if not (isinstance(duration, numbers.Real) and 0.0 < duration <= MAX_DURATION):
        raise InvalidInput(f"duration={duration!r} s is outside (0, {MAX_DURATION:g}] s")
    n_out = max(1, round(duration * rate))
    if kl.is_silent:
        return np.zeros(n_out, dtype=np.float32)

    up, down = _rate_ratio(rate)
    n = -(-n_out * down // up)  # native samples that cover n_out output samples
    if kl.av > 0.0:
        excitation, open_phase = _voicing_source(kl, n)
    else:
        excitation, open_phase = np.zeros(n), None
    if kl.ah > 0.0:
        excitation += _aspiration(kl, n, seed, open_phase)

    output = signal.sosfilt(cascade_sos(kl), excitation)
    output *= OUTPUT_GAIN
    if up != down:
        output = signal.resample_poly(output, up, down, window=_output_taps(up, down))[:n_out]
    return soft_limit(output).astype(np.float32)


def _rate_ratio(sample_rate: int) -> tuple[int, int]:
    """(up, down) in lowest terms with sample_rate = NATIVE_RATE · up / down."""
    g = math.gcd(sample_rate, NATIVE_RATE)
    return sample_rate // g, NATIVE_RATE // g
