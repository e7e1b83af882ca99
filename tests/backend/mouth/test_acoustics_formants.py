"""The one formant tracker (babbler.acoustics): Levinson-Durbin against a direct Toeplitz solve, and the
tracked formants against the synthesizer's set ones and Praat."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import solve_toeplitz

from babbler.acoustics import _levinson, heard_formants, measure_formants, track_formants
from babbler.body import Body
from babbler.mouth import VOWEL_KEYS, hl_to_kl, render, vowel_target
from babbler.mouth.vowels import CORE_VOWELS, get_vowel

RATE = 11025


def _vowel(key: str, voice: str) -> tuple[np.ndarray, np.ndarray]:
    hl = vowel_target(key, voice)
    return render(hl, voice, sample_rate=RATE, duration=0.3, seed=0), np.array(hl_to_kl(hl, voice).formants[:3])


def test_levinson_solves_the_toeplitz_normal_equations():
    rng = np.random.default_rng(1)
    frames = rng.standard_normal((4, 400)) * np.hanning(400)
    autocorrelation = np.array([np.correlate(f, f, "full")[399:399 + 13] for f in frames])
    polynomials = _levinson(autocorrelation, 12)
    for r, a in zip(autocorrelation, polynomials):
        assert a[0] == 1.0
        np.testing.assert_allclose(a[1:], solve_toeplitz(r[:12], -r[1:13]), rtol=1e-8, atol=1e-10)


def test_silence_has_no_formants():
    assert measure_formants(np.zeros(16000), 16000) == [None, None, None]
    assert heard_formants(None, RATE) is None


@pytest.mark.parametrize("key", VOWEL_KEYS)
def test_tracked_formants_of_the_mans_vowels_are_within_5_percent_of_the_set_ones(key):
    audio, set_formants = _vowel(key, "man")
    heard = heard_formants(audio, RATE)
    assert heard is not None
    assert np.all(np.abs(heard / set_formants - 1) < 0.05), (heard, set_formants)


@pytest.mark.parametrize("voice", ["woman", "child"])
@pytest.mark.parametrize("key", VOWEL_KEYS)
def test_f2_and_f3_are_within_5_percent_in_higher_voices(key, voice):
    # F1 of high vowels sits within two harmonics of f0 in these voices, where LPC is known to
    # be pulled towards a harmonic; F2 and F3 are not.
    audio, set_formants = _vowel(key, voice)
    heard = heard_formants(audio, RATE)
    assert np.all(np.abs(heard[1:] / set_formants[1:] - 1) < 0.05), (heard, set_formants)


@pytest.mark.parametrize("key", VOWEL_KEYS)
def test_tracker_agrees_with_praat_on_the_mans_vowels(key):
    parselmouth = pytest.importorskip("parselmouth")
    audio, _ = _vowel(key, "man")
    formant = parselmouth.Sound(audio.astype(np.float64), RATE).to_formant_burg(maximum_formant=5000.0)
    times = np.linspace(0.05, 0.25, 11)
    praat = np.array([np.nanmedian([formant.get_value_at_time(k, t) for t in times]) for k in (1, 2, 3)])
    assert np.all(np.abs(heard_formants(audio, RATE) / praat - 1) < 0.05), praat


def test_tracker_shape_and_silence():
    tracks = track_formants(np.zeros(RATE // 2, dtype=np.float32), RATE)
    assert tracks.shape == (48, 3) and np.all(np.isnan(tracks))
    assert track_formants(np.zeros(10), RATE).shape == (0, 3)
    with pytest.raises(ValueError, match="finite"):
        track_formants(np.array([0.0, np.nan] * 200), RATE)
    with pytest.raises(ValueError, match="sample_rate"):
        track_formants(np.zeros(400), 0)


@pytest.mark.parametrize("vowel", CORE_VOWELS)
def test_synthesized_vowels_measure_near_their_targets(vowel):
    body = Body("man")
    audio = body.render_prompt(vowel, "man", np.random.default_rng(0), 0.0)
    f1, f2, _ = measure_formants(audio, body.sample_rate)
    target = get_vowel(vowel).targets["man"]
    assert f1 == pytest.approx(target["f1"], rel=0.15)
    assert f2 == pytest.approx(target["f2"], rel=0.15)
