"""The F3 speaker warp of the ``"voiced-envelope-f3"`` view: warp, resonances, F3, the view."""

import numpy as np
import pytest

from babbler.body import Body
from babbler.ear import encode
from babbler.ear.cepstrum import band_centres_hz, hz_to_mel
from babbler.ear.request import (
    CURRENT_VIEW,
    EAR_VIEWS,
    F3_REFERENCE_HZ,
    WARP_BOUNDS,
    WARP_VIEW,
    all_pole_resonances,
    speaker_warp,
    third_formant,
    voiced_envelope,
    voiced_envelope_f3,
    warp_spectrum,
)
from babbler.mouth import render_vowel

RATE = 11025
CENTRES = band_centres_hz()


def _formant_spectrum(formants_hz: tuple[float, ...]) -> np.ndarray:
    """(24,) natural-log mel energies with a bump one band wide at each formant on a falling tilt."""
    mel = hz_to_mel(CENTRES)
    step = float(mel[1] - mel[0])
    bumps = sum(4.0 * np.exp(-0.5 * ((mel - hz_to_mel(np.array(f))) / step) ** 2) for f in formants_hz)
    return -0.1 * np.arange(24) + bumps


def _peak_hz(logs: np.ndarray) -> float:
    return float(CENTRES[int(np.argmax(logs))])


def test_the_band_centres_rise_evenly_on_the_mel_axis() -> None:
    assert CENTRES.shape == (24,) and 0.0 < CENTRES[0] < CENTRES[-1] < RATE / 2
    np.testing.assert_allclose(np.diff(hz_to_mel(CENTRES)), hz_to_mel(np.array(RATE / 2)) / 25)


def test_a_warp_scales_the_frequency_of_a_peak() -> None:
    logs = _formant_spectrum((1500.0,))
    np.testing.assert_array_equal(warp_spectrum(logs, 1.0), logs)
    # S_w(f) = S(f / α): the peak moves from 1500 Hz to α·1500 Hz (to the nearest band centre).
    for alpha in (0.8, 1.25):
        moved = _peak_hz(warp_spectrum(logs, alpha))
        nearest = float(CENTRES[np.argmin(np.abs(CENTRES - alpha * _peak_hz(logs)))])
        assert moved == nearest and (moved > 1600.0) == (alpha > 1.0)


def test_the_resonances_are_where_the_spectrum_has_formants() -> None:
    formants = (500.0, 1500.0, 2500.0)
    resonances = all_pole_resonances(_formant_spectrum(formants))
    assert np.all(np.diff(resonances) >= 0.0) and resonances.size <= 5
    for formant in formants:
        # within half a band (the bands are ~110 mel apart) of each formant
        assert np.min(np.abs(hz_to_mel(resonances) - hz_to_mel(np.array(formant)))) < 60.0
    assert third_formant(_formant_spectrum(formants)) == pytest.approx(2500.0, rel=0.06)


def test_the_warp_is_the_reference_f3_over_the_heard_f3_within_bounds() -> None:
    at_reference = _formant_spectrum((500.0, 1500.0, F3_REFERENCE_HZ))
    assert speaker_warp(at_reference) == pytest.approx(1.0, abs=0.05)
    low = _formant_spectrum((500.0, 1300.0, 2400.0))  # a longer vocal tract: moved up
    assert 1.05 < speaker_warp(low) <= WARP_BOUNDS[1]
    assert speaker_warp(_formant_spectrum((450.0, 1200.0, 2000.0))) == WARP_BOUNDS[1]
    assert speaker_warp(_formant_spectrum((600.0, 1800.0, 3700.0))) == WARP_BOUNDS[0]


def test_the_warp_view_keeps_shape_silence_onset_and_level_and_tells_vowels_apart() -> None:
    silence = Body("child").silence_features
    assert np.array_equal(voiced_envelope_f3(silence), silence) and EAR_VIEWS[WARP_VIEW].is_silent(silence)
    assert WARP_VIEW != CURRENT_VIEW  # compared by the bench, not heard by new robots

    def heard(vowel: str, lead: float, gain_db: float = 0.0) -> np.ndarray:
        audio = np.zeros(int(1.2 * RATE))
        start = round(lead * RATE)
        vowel_audio = render_vowel(vowel, "man", duration=0.4).astype(np.float64)
        audio[start : start + vowel_audio.size] = vowel_audio * 10.0 ** (gain_db / 20.0)
        return encode(audio, RATE)

    plain = voiced_envelope_f3(heard("a", 0.2))
    assert plain.shape == (715,) and np.all(plain.reshape(55, 13) == plain[:13]) and plain[0] == 0.0
    assert not np.allclose(plain, voiced_envelope(heard("a", 0.2)))  # the man's F3 is warped toward the reference
    for lead, gain in ((0.05, 0.0), (0.35, 0.0), (0.2, 6.0), (0.2, -6.0)):
        assert np.linalg.norm(voiced_envelope_f3(heard("a", lead, gain)) - plain) < 0.05 * np.linalg.norm(plain)
    assert np.linalg.norm(voiced_envelope_f3(heard("i", 0.2)) - plain) > 0.3 * np.linalg.norm(plain)
