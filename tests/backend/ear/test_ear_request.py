"""The request view: the voiced part of a second, whatever its onset, level or length."""

import numpy as np
import pytest

from babbler.body import Body
from babbler.ear import encode
from babbler.ear.request import CURRENT_VIEW, EAR_VIEWS, LEGACY_VIEW, ear_view, voiced_mean, voiced_run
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
