"""The perceptual listener: Bark distance of what it hears, silence, weights, the box voice."""

from __future__ import annotations

import numpy as np
import pytest

from babbler.mouth import VOWEL_KEYS, hl_space, hl_to_kl, render, vowel_target
from babbler.teachers.box_voice import REMEMBERED_BYTES, BoxVoice
from babbler.acoustics import heard_formants
from babbler.teachers.listener import SILENT_DISTANCE, ListenerPercept
from babbler.teachers.metrics import bark_distance
from babbler.teachers.port import Utterance

RATE = 11025


def _vowel(key: str, voice: str) -> tuple[np.ndarray, np.ndarray]:
    hl = vowel_target(key, voice)
    return render(hl, voice, sample_rate=RATE, duration=0.3, seed=0), np.array(hl_to_kl(hl, voice).formants[:3])


def test_listener_distance_is_bark_distance_and_silence_is_far_but_finite():
    audio, _ = _vowel("a", "man")
    heard = heard_formants(audio, RATE)
    other, _ = _vowel("iy", "man")
    listener = ListenerPercept.from_audio(other, RATE)
    utterance = Utterance(1, np.full(3, np.nan), audio, RATE)
    assert listener.distance(utterance) == pytest.approx(bark_distance(heard, listener.target))
    assert 3.0 < listener.distance(utterance) < SILENT_DISTANCE
    assert listener.distance(Utterance(2, np.zeros(3), np.zeros(RATE, dtype=np.float32), RATE)) == SILENT_DISTANCE
    assert listener.distance(Utterance(3, np.zeros(3), None, RATE)) == SILENT_DISTANCE


def test_f1_f2_listener_ignores_f3():
    listener = ListenerPercept(np.array([500.0, 1500.0, 2500.0]), weights=(1.0, 1.0, 0.0))
    assert listener.target.tolist() == [500.0, 1500.0, 2500.0]
    audio, _ = _vowel("a", "man")
    f1, f2, _ = heard_formants(audio, RATE)
    moved = ListenerPercept(np.array([500.0, 1500.0, 3500.0]), weights=(1.0, 1.0, 0.0))
    utterance = Utterance(1, np.zeros(1), audio, RATE)
    assert listener.distance(utterance) == pytest.approx(moved.distance(utterance))


@pytest.mark.parametrize("target, weights", [
    ([500.0, 400.0, 2500.0], (1, 1, 1)), ([500.0, 1500.0], (1, 1, 1)), ([500.0, 1500.0, 2500.0], (0, 0, 0)),
    ([500.0, 1500.0, 2500.0], (1, -1, 1)),
])
def test_listener_refuses_bad_targets_and_weights(target, weights):
    with pytest.raises(ValueError):
        ListenerPercept(np.array(target), weights)


def test_a_listener_hearing_a_sound_again_judges_it_as_a_fresh_listener_would():
    target, _ = _vowel("iy", "man")
    listener = ListenerPercept.from_audio(target, RATE)
    sounds = [_vowel(key, "man")[0] for key in ("a", "uw", "a")] + [np.zeros(RATE, dtype=np.float32)] * 2
    heard = [listener.distance_of(sound, RATE) for sound in sounds]
    fresh = [ListenerPercept.from_audio(target, RATE).distance_of(sound.copy(), RATE) for sound in sounds]
    assert heard == fresh
    assert heard[0] == heard[2] != heard[1] and heard[3] == heard[4] == SILENT_DISTANCE
    # Same bytes, another reading of them: not the same sound.
    assert listener.distance_of(sounds[0].astype(np.float64), RATE) == fresh[0]
    assert listener.distance_of(sounds[0][::2], RATE // 2) != fresh[0]


def test_box_voice_renders_a_posture_said_again_to_the_samples_of_a_fresh_rendering():
    target = np.array([0.3, 0.4, 0.5, 0.6, 0.7])
    voice = BoxVoice(target)
    points = [np.array([0.1, 0.2, 0.4, 0.6, 0.8]), np.array([0.2, 0.2, 0.4, 0.6, 0.8])]
    first = [voice.render(x) for x in points]
    again = voice.render(points[0].copy())
    assert np.array_equal(again, BoxVoice(target).render(points[0]))
    assert not np.array_equal(first[0], first[1])
    assert np.array_equal(voice.render(points[0], seed=1), BoxVoice(target).render(points[0], seed=1))
    with pytest.raises(ValueError):
        again[0] = 0.0


def test_box_voice_remembers_fewer_long_renderings_so_its_memory_stays_bounded():
    short, long_ = BoxVoice(np.full(3, 0.5)), BoxVoice(np.full(3, 0.5), seconds=60.0)
    samples = 60.0 * long_.body.sample_rate
    assert short._render_posture.cache_info().maxsize > 1000
    assert long_._render_posture.cache_info().maxsize * 8 * samples <= REMEMBERED_BYTES


def test_box_voice_takes_the_first_d_controls_from_the_point_and_the_rest_from_the_target():
    target = np.array([0.3, 0.4, 0.5, 0.6, 0.7])
    voice = BoxVoice(target)
    posture = voice.posture(np.array([0.1, 0.2, 0.4, 0.6, 0.8]))
    assert np.allclose(posture[5:], voice.body.rest_action[5:])
    assert posture[0] == pytest.approx(0.1)
    assert hl_space.is_feasible(posture)
    assert np.allclose(voice.posture(target), hl_space.repair(np.concatenate([target, voice.body.rest_action[5:]])))
    with pytest.raises(ValueError):
        BoxVoice(np.full(11, 0.5))
