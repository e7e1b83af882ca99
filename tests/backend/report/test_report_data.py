"""Collecting the store's rows into the report's arrays."""

import json

import numpy as np
import pytest

from babbler.body import Body
from babbler.mouth import CONTROL_NAMES, VOWEL_KEYS, get_vowel
from babbler.paths import SHARED_DIR
from babbler.perceived_vowel import LEARNED_BARK, hear
from babbler.report.data import (
    answers_to_hear,
    context_paths,
    final_answers,
    hear_answers,
    learning_curves,
    pb_tokens_from_document,
    reward_balance,
    thin,
    utterances_from_rows,
    vowel_groups,
)

VOICE = "child"


def _row(tick, *, action=True, target="a", distance=0.5, context=1, reward=None):
    return {
        "id": 100 + tick, "tick": tick, "context_id": context, "target": target, "reward": reward,
        "distance": distance, "action": [tick / 100.0] * 10 if action else None,
    }


def test_rows_become_arrays_without_the_silent_ticks():
    rows = [_row(0, action=False, target=None, distance=None), _row(1), _row(2, target=None, distance=None,
                                                                             context=None, reward="good")]
    utterances = utterances_from_rows(rows)
    assert len(utterances) == 2
    assert utterances.actions.shape == (2, 10)
    assert utterances.actions.dtype == np.float64
    np.testing.assert_array_equal(utterances.ticks, [1, 2])
    np.testing.assert_array_equal(utterances.ids, [101, 102])
    np.testing.assert_array_equal(utterances.seeds, [1, 2])  # the brain numbers its utterances from 1
    np.testing.assert_array_equal(utterances.context_ids, [1, -1])
    assert utterances.distances[0] == 0.5 and np.isnan(utterances.distances[1])
    assert list(utterances.targets) == ["a", None]
    assert list(utterances.rewards) == [None, "good"]


def test_no_rows_give_empty_arrays_of_the_right_shape():
    utterances = utterances_from_rows([])
    assert len(utterances) == 0
    assert utterances.actions.shape == (0, 10)


def test_the_store_rows_group_per_vowel(store, robot):
    utterances = utterances_from_rows(store.utterance_history(robot))
    assert len(utterances) == 60  # 2 vowels × 30 answers; the 2 silent ticks are left out
    groups = vowel_groups(utterances)
    assert list(groups) == ["a", "i"]  # the mouth's order, though /ɪ/ was asked first
    for vowel, indices in groups.items():
        assert len(indices) == 30
        assert set(utterances.targets[indices]) == {vowel}
        assert np.all(np.diff(utterances.ticks[indices]) > 0)


def test_unknown_vowels_come_after_the_known_ones():
    utterances = utterances_from_rows([_row(1, target="schwa"), _row(2, target="iy"), _row(3, target="a")])
    assert list(vowel_groups(utterances)) == ["a", "iy", "schwa"]


def test_learning_curves_follow_the_sound_of_the_answers(store, robot):
    utterances = utterances_from_rows(store.utterance_history(robot))
    hearings = hear_answers(utterances, VOICE)
    assert hearings.heard.all()  # 30 answers per vowel: nothing thinned out
    curves = learning_curves(utterances, hearings)
    assert [curve.key for curve in curves] == ["a", "i"]
    body = Body(VOICE)
    for curve in curves:
        assert curve.kind == "bark" and curve.answers == len(curve.ticks) == 30
        np.testing.assert_array_equal(curve.values, hearings.bark[curve.indices])
        assert not curve.learned[0] and curve.values[0] > curve.values[-1]  # the rest posture is not the vowel
        assert curve.learned[-1] and curve.heard_now == curve.vowel
        first = int(np.argmax(curve.learned))
        assert 0 < first < 29 and curve.learned_at == curve.ticks[first]
        # heard again, independently: the first learned answer is within 1 Bark and identified as the vowel
        index = curve.indices[first]
        hearing = hear(body.utter(utterances.actions[index], seed=int(utterances.seeds[index])), body.sample_rate,
                       VOICE, (curve.vowel,))
        assert hearing.learned(curve.vowel) and hearing.distance_to(curve.vowel) == pytest.approx(curve.values[first])
        assert not curve.learned[:first].any()
        recent = curve.ticks > hearings.recent_after
        assert curve.recent_bark == pytest.approx(np.median(curve.values[recent]))


def test_silent_answers_are_infinitely_far_and_not_learned():
    body = Body(VOICE)
    silent = body.target_action("a").copy()
    silent[CONTROL_NAMES.index("ps")] = 0.0  # no lung pressure: no sound
    rows = [{**_row(1), "action": list(silent)}, {**_row(2), "action": list(body.target_action("a"))}]
    utterances = utterances_from_rows(rows)
    hearings = hear_answers(utterances, VOICE)
    assert hearings.bark[0] == np.inf and hearings.heard_as[0] is None and not hearings.learned[0]
    assert np.isnan(hearings.formants[0]).all()
    assert hearings.bark[1] < LEARNED_BARK and hearings.learned[1] and hearings.heard_as[1] == "a"
    (curve,) = learning_curves(utterances, hearings)
    assert curve.learned_at == 2 and curve.heard_now == "a"
    assert curve.recent_bark == np.inf  # the median of a silent and a learned answer


def test_a_vowel_the_mouth_does_not_know_is_not_heard():
    utterances = utterances_from_rows([_row(1, target="schwa", reward="good"), _row(2, target="schwa")])
    hearings = hear_answers(utterances, VOICE)
    assert not hearings.heard.any() and np.isnan(hearings.bark).all()
    (curve,) = learning_curves(utterances, hearings)
    assert curve.kind == "balance" and curve.learned_at is None and curve.recent_bark is None
    np.testing.assert_array_equal(curve.values, [1, 1])


def test_without_targets_the_curve_is_the_reward_balance():
    labels = ["good", "good", None, "bad", "none", "good"]
    rows = [_row(t, target=None, distance=None, context=3 + t % 2, reward=label) for t, label in enumerate(labels)]
    utterances = utterances_from_rows(rows)
    curves = learning_curves(utterances, hear_answers(utterances, VOICE))
    assert [curve.key for curve in curves] == ["context 3", "context 4"]
    assert all(curve.kind == "balance" and curve.learned_at is None for curve in curves)
    np.testing.assert_array_equal(curves[0].values, [1, 1, 1])  # good, None, none
    np.testing.assert_array_equal(curves[1].values, [1, 0, 1])  # good, bad, good
    np.testing.assert_array_equal(reward_balance(labels), [1, 2, 2, 1, 1, 2])


def test_answers_to_hear_keep_the_recent_ones_and_spread_the_rest():
    ticks = np.arange(0, 10_000, 2)  # 5000 answers
    kept = answers_to_hear(ticks, 1500, recent_after=9_800)
    assert len(kept) == 1500 and np.all(np.diff(kept) > 0)
    assert kept[0] == 0
    np.testing.assert_array_equal(kept[-99:], np.arange(4901, 5000))  # every answer after tick 9800
    steps = np.diff(kept[:-99])
    assert steps.min() >= 3 and steps.max() <= 4  # an even spread of the older 4901
    np.testing.assert_array_equal(answers_to_hear(ticks[:40], 1500, recent_after=0), np.arange(40))
    np.testing.assert_array_equal(answers_to_hear(ticks, 10, recent_after=0), np.arange(4990, 5000))


def test_hearing_is_bounded_per_vowel(store, robot):
    utterances = utterances_from_rows(store.utterance_history(robot))
    hearings = hear_answers(utterances, VOICE, max_per_vowel=8, recent_ticks=6)
    curves = learning_curves(utterances, hearings)
    for curve in curves:
        assert curve.answers == 30 and len(curve.ticks) == 8
        group = np.flatnonzero(utterances.targets == curve.vowel)
        assert curve.indices[0] == group[0] and curve.indices[-1] == group[-1]
        assert set(group[utterances.ticks[group] > hearings.recent_after]) <= set(curve.indices)


def test_context_paths_and_final_answers(store, robot):
    utterances = utterances_from_rows(store.utterance_history(robot))
    paths = context_paths(utterances)
    assert [(path.context_id, path.vowel, len(path.indices)) for path in paths] == [(0, "i", 30), (1, "a", 30)]
    finals = final_answers(utterances)
    assert set(finals) == {"a", "i"}
    for vowel, index in finals.items():
        assert utterances.targets[index] == vowel
        assert utterances.ticks[index] == utterances.ticks[utterances.targets == vowel].max()


def test_thin_keeps_the_ends():
    indices = np.arange(10_000)
    kept = thin(indices, 100)
    assert len(kept) <= 100 and kept[0] == 0 and kept[-1] == 9_999
    assert np.all(np.diff(kept) > 0)
    np.testing.assert_array_equal(thin(indices[:50], 100), indices[:50])


def test_pb_tokens_from_the_shared_file():
    document = json.loads((SHARED_DIR / "pb_tokens.json").read_text(encoding="utf-8"))
    pb = pb_tokens_from_document(document)
    assert set(pb.speakers) == {"man", "woman", "child"}
    assert set(pb.vowels) <= set(VOWEL_KEYS)
    assert len(pb.f1) == len(pb.f2) == len(pb.vowels) == len(document["tokens"])
    assert np.all(pb.f1 <= pb.f2)  # one child's /ɑ/ has F1 = F2 = 970 Hz (merged formants)
    for key in set(pb.vowels):
        assert set(pb.ipa[pb.vowels == key]) == {get_vowel(key).ipa}


def test_pb_tokens_follow_the_columns_not_their_order():
    document = {"columns": ["f2", "f1", "vowel", "type", "ipa"], "types": {"c": "child"},
                "tokens": [[3000, 300, "iy", "c", "i"]]}
    pb = pb_tokens_from_document(document)
    assert (pb.speakers[0], pb.vowels[0], pb.f1[0], pb.f2[0]) == ("child", "iy", 300.0, 3000.0)
    with pytest.raises(ValueError, match="f1"):
        pb_tokens_from_document({"columns": ["type", "vowel", "ipa", "f2"], "tokens": []})
