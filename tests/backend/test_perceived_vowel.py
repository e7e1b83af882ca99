"""How an utterance sounds (babbler.perceived_vowel): measured formants, Bark distances, identification, "learned"."""

from __future__ import annotations

import numpy as np
import pytest

from babbler.acoustics import heard_formants
from babbler.body import Body
from babbler.mouth.peterson_barney import pb_tokens
from babbler.mouth.vowels import CORE_VOWELS, VOWEL_KEYS, get_vowel
from babbler.perceived_vowel import LEARNED_BARK, hear, identify, reference_formants
from babbler.teachers.metrics import hz_to_bark


@pytest.mark.parametrize("voice", ["man", "woman", "child"])
def test_each_target_rendered_again_is_learned_as_itself_and_only_as_itself(voice: str) -> None:
    body = Body(voice)
    for vowel in VOWEL_KEYS:
        hearing = hear(body.utter(body.target_action(vowel), seed=7), body.sample_rate, voice, VOWEL_KEYS)
        assert hearing.heard_as == vowel and hearing.vowel == vowel
        assert hearing.distances[vowel] < 0.1
        assert [v for v in VOWEL_KEYS if hearing.learned(v)] == [vowel]


def test_the_distance_is_the_mean_bark_difference_over_f1_to_f3() -> None:
    body = Body("woman")
    audio = body.utter(body.target_action("ae"), seed=1)
    hearing = hear(audio, body.sample_rate, "woman")
    expected = np.mean(np.abs(hz_to_bark(heard_formants(audio, body.sample_rate))
                              - hz_to_bark(np.array(reference_formants("a", "woman")))))
    assert hearing.distance_to("a") == pytest.approx(expected)
    assert set(hearing.distances) == set(CORE_VOWELS)


def test_close_in_bark_but_heard_as_another_vowel_is_not_learned() -> None:
    # A child's /e/ and /i/ differ mostly in F1, so their mean distance over F1-F3 is under 1 Bark:
    # the identification is what tells them apart.
    body = Body("child")
    hearing = hear(body.utter(body.target_action("e"), seed=2), body.sample_rate, "child")
    assert hearing.distance_to("i") < LEARNED_BARK
    assert not hearing.learned("i") and hearing.closeness_to("i") == "near"
    assert hearing.learned("e") and hearing.closeness_to("e") == "close"


def test_silence_is_heard_as_nothing() -> None:
    hearing = hear(np.zeros(11025, dtype=np.float32), 11025, "man")
    assert hearing.formants is None and hearing.heard_as is None and hearing.vowel is None
    assert not any(hearing.learned(v) for v in CORE_VOWELS) and hearing.closeness_to("a") is None
    assert hear(None, 11025, "man").distances == {}


@pytest.mark.parametrize("voice", ["man", "woman", "child"])
def test_peterson_barney_means_as_the_tracker_reads_them_are_identified_as_their_vowel(voice: str) -> None:
    tokens = pb_tokens()
    for vowel in VOWEL_KEYS:
        mine = (tokens.speakers == voice) & (tokens.vowels == vowel)
        nominal = get_vowel(vowel).targets[voice]
        measured = reference_formants(vowel, voice)
        # The class mean, moved by the tracker's bias on this vowel (a ratio in Hz, close to the Bark shift).
        mean = np.array([np.mean(tokens.f1[mine]) * measured[0] / nominal["f1"],
                         np.mean(tokens.f2[mine]) * measured[1] / nominal["f2"]])
        assert identify(mean, voice) == vowel
