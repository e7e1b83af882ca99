"""A context that has come to hold two sounds more than δ apart is split in two (brain/split.py)."""

import numpy as np
import pytest

from babbler.brain.brain import Brain, BrainConfig
from babbler.brain.context import CONTEXT_DIM
from babbler.brain.split import MIN_REQUESTS, TwoSounds

DELTA = 6.0


def _along(position: float) -> np.ndarray:
    x = np.zeros(CONTEXT_DIM)
    x[0] = position
    return x


def test_two_sounds_more_than_delta_apart_are_found_and_one_sound_with_jitter_never_is():
    two, one = TwoSounds(CONTEXT_DIM), TwoSounds(CONTEXT_DIM)
    rng = np.random.default_rng(0)
    for k in range(MIN_REQUESTS):
        two.observe(_along(0.0), DELTA)
        assert not two.holds_two(DELTA) or k == MIN_REQUESTS - 1
        two.observe(_along(7.0), DELTA)
    assert two.holds_two(DELTA)
    np.testing.assert_allclose(two.split_off()[0], 7.0, atol=1e-5)
    assert len(two.centres) == 1 and not two.holds_two(DELTA)
    for _ in range(200):  # a sound that wanders by up to ±3.5 units is one sound
        one.observe(_along(rng.uniform(-3.5, 3.5)), DELTA)
    assert not one.holds_two(DELTA)


def test_the_centres_restore_bit_for_bit_and_hostile_states_are_refused():
    sounds = TwoSounds(CONTEXT_DIM)
    for position in (0.0, 4.0, 7.5, 0.3):
        sounds.observe(_along(position), DELTA)
    copy = TwoSounds.from_state_dict(sounds.state_dict(), CONTEXT_DIM)
    np.testing.assert_array_equal(copy.centres, sounds.centres)
    np.testing.assert_array_equal(copy.counts, sounds.counts)
    good = sounds.state_dict()
    for bad in ({**good, "centres": good["centres"].astype(np.float64)},
                {**good, "centres": np.full((2, CONTEXT_DIM), np.nan, dtype=np.float32)},
                {**good, "centres": np.zeros((3, CONTEXT_DIM), dtype=np.float32), "counts": np.ones(3, dtype=np.int64)},
                {**good, "counts": np.zeros(2, dtype=np.int64)},
                {**good, "counts": np.full(2, 2**62, dtype=np.int64)},
                {**good, "extra": 1}, [1, 2]):
        with pytest.raises(ValueError):
            TwoSounds.from_state_dict(bad, CONTEXT_DIM)


def _ear_at(brain: Brain, base: np.ndarray, direction: np.ndarray, position: float) -> np.ndarray:
    """The ear vector ``position`` normalised-context units from ``base`` along ``direction``."""
    rest = brain.body.rest_action
    unit = np.linalg.norm(brain.normalizer.normalize(base + direction, rest) - brain.normalizer.normalize(base, rest))
    return base + direction * (position / unit)


def _drifted_brain():
    """A brain whose one context absorbed a sound 7.5 units from its first one, by way of two at 4."""
    brain = Brain.create(BrainConfig(learner="default", voice="child", seed=1, reward_window=3.0))
    base = brain.body.cue("a")
    direction = np.zeros_like(base)
    direction[1::13] = 1.0  # c1 of every frame
    near, far = (_ear_at(brain, base, direction, p) for p in (0.0, 7.5))
    between = _ear_at(brain, base, direction, 4.0)
    sequence = [near, between, between] + [far, near] * (MIN_REQUESTS + 3)
    return brain, near, far, sequence


def _run(brain: Brain, ears: list[np.ndarray], start: float) -> list:
    results = []
    for k, ear in enumerate(ears):
        now = start + k
        result = brain.tick(ear, now=now)
        if result.utterance_id is not None:
            brain.reward(result.utterance_id, "none", now=now + 0.5)
        results.append(result)
    return results


def test_a_context_holding_two_sounds_splits_and_the_second_gets_a_learner_of_its_own():
    brain, near, far, sequence = _drifted_brain()
    results = _run(brain, sequence, 0.0)
    first = results[0].context_id
    assert results[0].is_new_context and results[3].context_id == first  # the far sound was filed under it
    splits = [r for r in results[1:] if r.is_new_context]
    assert len(splits) == 1 and splits[0].context_id != first and splits[0].reason == "new context"
    learner = brain.learners[first]
    after = _run(brain, [far, near, far, near], float(len(sequence)))
    assert [r.context_id for r in after] == [splits[0].context_id, first] * 2
    assert brain.learners[first] is learner and splits[0].context_id in brain.learners


def test_a_brain_restored_mid_way_splits_where_the_first_did():
    brain, near, far, sequence = _drifted_brain()
    _run(brain, sequence[:6], 0.0)
    copy = Brain.from_state_dict(brain.state_dict())
    a, b = _run(brain, sequence[6:], 6.0), _run(copy, sequence[6:], 6.0)
    assert [(r.context_id, r.is_new_context) for r in a] == [(r.context_id, r.is_new_context) for r in b]
    assert any(r.is_new_context for r in a)
    state = brain.state_dict()
    state["sounds"] = {"12345": state["sounds"][next(iter(state["sounds"]))]}
    with pytest.raises(ValueError):
        Brain.from_state_dict(state)
