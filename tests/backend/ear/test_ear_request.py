"""The request view: the voiced part of a second, whatever its onset, level or length."""

import numpy as np
import pytest

from babbler.body import Body
from babbler.ear import encode
from babbler.ear.request import (
    CURRENT_VIEW,
    EAR_VIEWS,
    LEGACY_VIEW,
    all_pole_envelope,
    ear_view,
    voiced_envelope,
    voiced_mean,
    voiced_run,
)
from babbler.mouth import render_vowel

RATE = 11025


def _placed(audio: np.ndarray, lead_seconds: float, gain_db: float = 0.0) -> np.ndarray:
    """``audio`` after ``lead_seconds`` of silence, in one second and a bit."""
    out = np.zeros(int(1.2 * RATE))
    start = round(lead_seconds * RATE)
    out[start : start + audio.size] = audio[: out.size - start] * 10.0 ** (gain_db / 20.0)
    return out


@pytest.fixture(scope="module")
def short_a() -> np.ndarray:
    return render_vowel("a", "man", duration=0.4).astype(np.float64)


def test_the_voiced_run_is_where_the_vowel_is(short_a) -> None:
    frames = encode(_placed(short_a, 0.3), RATE).reshape(55, 13)
    start, stop = voiced_run(frames)
    # 0.3 s = frame 16.5; 0.4 s of vowel = 22 frames.
    assert 15 <= start <= 18 and 36 <= stop <= 40
    assert voiced_run(Body("child").silence_features.reshape(55, 13)) is None


def test_onset_and_level_do_not_move_the_view(short_a) -> None:
    plain = voiced_mean(encode(_placed(short_a, 0.2), RATE))
    for lead, gain in ((0.05, 0.0), (0.35, 0.0), (0.2, 6.0), (0.2, -6.0), (0.5, 3.0)):
        moved = voiced_mean(encode(_placed(short_a, lead, gain), RATE))
        assert np.linalg.norm(moved - plain) < 0.02 * np.linalg.norm(plain)
    raw_shift = np.linalg.norm(encode(_placed(short_a, 0.35), RATE) - encode(_placed(short_a, 0.2), RATE))
    assert raw_shift > 10 * np.linalg.norm(voiced_mean(encode(_placed(short_a, 0.35), RATE)) - plain)


def test_the_view_keeps_the_shape_and_silence(short_a) -> None:
    silence = Body("child").silence_features
    assert np.array_equal(voiced_mean(silence), silence)
    view = voiced_mean(encode(_placed(short_a, 0.2), RATE))
    assert view.shape == (715,) and np.all(view.reshape(55, 13)[:, 0] == 0.0)
    assert np.all(view.reshape(55, 13) == view[:13])  # every frame holds the summary
    assert EAR_VIEWS[CURRENT_VIEW].is_silent(silence) and not EAR_VIEWS[LEGACY_VIEW].is_silent(silence)
    with pytest.raises(ValueError):
        ear_view("spectrogram")
    with pytest.raises(ValueError):
        voiced_mean(np.zeros(714))


def test_the_all_pole_envelope_keeps_two_broad_peaks_where_the_spectrum_has_them() -> None:
    bands = np.arange(24)
    # Two formant-like bumps (bands 6 and 15) on a falling tilt, with a ripple a 4-pole model cannot follow.
    logs = -0.15 * bands + 3.0 * np.exp(-0.5 * ((bands - 6) / 1.5) ** 2) + 2.0 * np.exp(-0.5 * ((bands - 15) / 1.5) ** 2)
    logs = logs + 0.4 * np.cos(np.pi * bands)
    envelope = all_pole_envelope(logs)
    peaks = [k for k in range(1, 23) if envelope[k - 1] < envelope[k] > envelope[k + 1]]
    assert len(peaks) == 2 and abs(peaks[0] - 6) <= 1 and abs(peaks[1] - 15) <= 1
    # The model's level is irrelevant (the view drops c0): a gain only shifts it.
    np.testing.assert_allclose(all_pole_envelope(logs + 5.0) - envelope, 0.0, atol=1e-9)


def test_the_envelope_view_keeps_the_shape_silence_onset_and_level(short_a) -> None:
    silence = Body("child").silence_features
    assert np.array_equal(voiced_envelope(silence), silence) and EAR_VIEWS["voiced-envelope"].is_silent(silence)
    plain = voiced_envelope(encode(_placed(short_a, 0.2), RATE))
    assert plain.shape == (715,) and np.all(plain.reshape(55, 13) == plain[:13]) and plain[0] == 0.0
    for lead, gain in ((0.05, 0.0), (0.35, 0.0), (0.2, 6.0), (0.2, -6.0)):
        moved = voiced_envelope(encode(_placed(short_a, lead, gain), RATE))
        assert np.linalg.norm(moved - plain) < 0.02 * np.linalg.norm(plain)
    other = voiced_envelope(encode(_placed(render_vowel("i", "man", duration=0.4).astype(np.float64), 0.2), RATE))
    assert np.linalg.norm(other - plain) > 0.3 * np.linalg.norm(plain)
