"""The nearest vowel of an utterance's formants, in Bark (Traunmüller 1990)."""

from __future__ import annotations

import math

import pytest

from babbler.mouth.vowels import CORE_VOWELS, get_vowel
from babbler.perceived_vowel import bark, closeness, nearest_vowel, vowel_distances


def test_bark_follows_traunmuller() -> None:
    assert bark(1000.0) == pytest.approx(26.81 * 1000 / 2960 - 0.53)
    low = 26.81 * 200 / 2160 - 0.53  # below 2 Bark, Traunmüller's end correction applies
    assert bark(200.0) == pytest.approx(low + 0.15 * (2 - low))
    assert bark(500.0) < bark(1000.0) < bark(4000.0)  # monotonic
    with pytest.raises(ValueError):
        bark(0.0)


@pytest.mark.parametrize("voice", ["man", "woman", "child"])
@pytest.mark.parametrize("vowel", CORE_VOWELS)
def test_a_target_is_its_own_nearest_vowel_at_zero_bark(voice: str, vowel: str) -> None:
    target = get_vowel(vowel).targets[voice]
    match = nearest_vowel(target["f1"], target["f2"], voice)
    assert match.vowel == vowel and match.distance == pytest.approx(0.0, abs=1e-12)
    assert match.closeness == "close" and set(match.distances) == set(CORE_VOWELS)


def test_the_voice_matters_and_the_distance_is_euclidean_in_bark() -> None:
    child_a = get_vowel("a").targets["child"]
    man_a = get_vowel("a").targets["man"]
    # A child's /a/ is far from a man's /a/ targets (F1 1030 vs 730 Hz).
    assert vowel_distances(child_a["f1"], child_a["f2"], "man")["a"] > 1.0
    expected = math.hypot(bark(child_a["f1"]) - bark(man_a["f1"]), bark(child_a["f2"]) - bark(man_a["f2"]))
    assert vowel_distances(child_a["f1"], child_a["f2"], "man")["a"] == pytest.approx(expected)


def test_closeness_bands() -> None:
    assert [closeness(d) for d in (0.0, 1.0, 1.5, 2.0, 2.5)] == ["close", "close", "near", "near", "far"]
