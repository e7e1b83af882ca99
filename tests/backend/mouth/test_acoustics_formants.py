"""Formant measurement (babbler.acoustics): the batched linear prediction against NumPy's own roots, and
against the formants the synthesizer was asked for."""

import numpy as np
import pytest

from babbler.acoustics import _lpc, _roots, measure_formants
from babbler.body import Body
from babbler.mouth.vowels import CORE_VOWELS, get_vowel


def test_batched_roots_are_numpys_roots_of_each_polynomial():
    rng = np.random.default_rng(1)
    frames = rng.standard_normal((5, 400)) * np.hanning(400)
    polynomials = _lpc(frames, 18)
    assert polynomials.shape == (5, 19) and np.all(polynomials[:, 0] == 1.0)
    for polynomial, roots in zip(polynomials, _roots(polynomials)):
        np.testing.assert_allclose(np.sort_complex(roots), np.sort_complex(np.roots(polynomial)), atol=1e-9)


def test_a_silent_frame_has_the_trivial_predictor():
    assert np.array_equal(_lpc(np.zeros((1, 400)), 4), [[1.0, 0.0, 0.0, 0.0, 0.0]])
    assert measure_formants(np.zeros(16000), 16000) == [None, None, None]


@pytest.mark.parametrize("vowel", CORE_VOWELS)
def test_synthesized_vowels_measure_near_their_targets(vowel):
    body = Body("man")
    audio = body.render_prompt(vowel, "man", np.random.default_rng(0), 0.0)
    f1, f2, _ = measure_formants(audio, body.sample_rate)
    target = get_vowel(vowel).targets["man"]
    assert f1 == pytest.approx(target["f1"], rel=0.15)
    assert f2 == pytest.approx(target["f2"], rel=0.15)
