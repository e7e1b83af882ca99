"""The brain's tick, reward attribution by utterance id, persistence and resume."""

import numpy as np
import pytest

from babbler.brain.brain import Brain, BrainConfig, validate_brain_tree
from babbler.brain.training import TrainingRequest, open_session, reopen_session
from babbler.store import open_store


@pytest.fixture(scope="module")
def brain_and_cue():
    brain = Brain.create(BrainConfig(learner="default", voice="child", seed=1, reward_window=3.0))
    return brain, brain.body.cue("a")


def _speaking_brain():
    brain = Brain.create(BrainConfig(learner="default", voice="child", seed=1, reward_window=3.0))
    cue = brain.body.cue("a")
    first = brain.tick(cue, now=0.0)
    assert first.is_new_context and first.action is None and first.reason == "new context"
    return brain, cue


def test_new_context_is_silent_then_known_context_speaks():
    brain, cue = _speaking_brain()
    second = brain.tick(cue, now=1.0)
    assert not second.is_new_context and second.utterance_id == 1
    assert second.action.shape == (10,) and np.all((second.action >= 0) & (second.action <= 1))
    own = brain.tick(cue, now=2.0, hearing_self=True)
    assert own.reason == "own voice" and own.context_id is None and own.action is None


def test_rewards_are_attributed_by_utterance_id_late_duplicate_unknown():
    brain, cue = _speaking_brain()
    spoken = brain.tick(cue, now=1.0)
    assert brain.tick(cue, now=1.5).reason == "awaiting reward"
    applied = brain.reward(spoken.utterance_id, "good", now=2.0)
    assert applied.status == "applied" and applied.context_id == spoken.context_id
    assert brain.reward(spoken.utterance_id, "bad", now=2.1).status == "duplicate"
    assert brain.reward(999, "good", now=2.2).status == "unknown"
    later = brain.tick(cue, now=3.0)
    assert later.utterance_id == spoken.utterance_id + 1
    # No reward within the window: resolved as "no reward came", then a reward is late.
    assert brain.tick(cue, now=7.0).utterance_id == later.utterance_id + 1
    assert brain.reward(later.utterance_id, "good", now=7.1).status == "late"
    with pytest.raises(Exception):
        brain.reward(later.utterance_id + 1, "maybe", now=7.2)


def test_bad_ear_vectors_are_refused_and_change_nothing():
    brain, cue = _speaking_brain()
    before = brain.tick_count
    for bad in (np.full(715, np.nan), np.zeros(700)):
        with pytest.raises(ValueError):
            brain.tick(bad, now=1.0)
    assert brain.tick_count == before


def test_state_round_trip_reproduces_the_next_actions():
    brain, cue = _speaking_brain()
    for t in range(1, 12):
        result = brain.tick(cue, now=float(t))
        if result.utterance_id is not None:
            brain.reward(result.utterance_id, ("good", "none", "bad")[t % 3], now=t + 0.5)
    copy = Brain.from_state_dict(brain.state_dict())
    for t in range(12, 20):
        a, b = brain.tick(cue, now=float(t)), copy.tick(cue, now=float(t))
        assert a.context_id == b.context_id
        assert (a.action is None and b.action is None) or np.array_equal(a.action, b.action)
        if a.utterance_id is not None:
            brain.reward(a.utterance_id, "none", now=t + 0.5)
            copy.reward(b.utterance_id, "none", now=t + 0.5)


@pytest.mark.parametrize("mutate", [
    lambda s: s.update(version=99),
    lambda s: s["config"].update(learner="nope"),
    lambda s: s["config"].pop("seed"),
    lambda s: s.update(outstanding=[[1, 2]]),
    lambda s: s.update(learners={"x": {}}),
])
def test_malformed_brain_states_are_rejected(mutate):
    brain, _ = _speaking_brain()
    state = brain.state_dict()
    mutate(state)
    with pytest.raises(ValueError):
        validate_brain_tree(state)


def test_stage2_two_vowels_make_two_contexts_each_approaching_its_own_target(tmp_path):
    with open_store(tmp_path / "db.sqlite3") as store:
        session = open_session(TrainingRequest(vowels=("a", "i"), teacher="stage2", seed=3), store)
        answers = {"a": [], "i": []}
        for _ in range(600):
            report = session.step()
            if report.judgement is not None:
                answers[report.judgement.vowel].append((report.result.context_id, report.judgement.hl_distance))
        contexts = {v: {cid for cid, _ in a} for v, a in answers.items()}
        assert contexts["a"].isdisjoint(contexts["i"])
        for vowel, rows in answers.items():
            start = session.teacher.start_hl_distance[vowel]
            assert min(d for _, d in rows[-10:]) < start / 4, vowel


def test_resume_after_a_crash_continues_exactly(tmp_path):
    request = TrainingRequest(vowels=("a", "e"), teacher="stage2", seed=5, error=0.25, delay=0.5)
    with open_store(tmp_path / "straight.sqlite3") as store:
        straight = open_session(request, store)
        straight.checkpoint_every = 10
        reference = [straight.step() for _ in range(60)]
    with open_store(tmp_path / "crashed.sqlite3") as store:
        crashed = open_session(request, store)
        crashed.checkpoint_every = 10
        for _ in range(37):  # the last checkpoint is at tick 30; ticks 30-36 are only in the log
            crashed.step()
        del crashed  # the process "dies": nothing in memory survives
    with open_store(tmp_path / "crashed.sqlite3") as store:
        resumed = reopen_session(store, robot_id=1)
        assert resumed.brain.tick_count == 37
        for expected in reference[37:]:
            got = resumed.step()
            assert got.result.tick == expected.result.tick
            assert (got.result.action is None) == (expected.result.action is None)
            if got.result.action is not None:
                np.testing.assert_array_equal(got.result.action, expected.result.action)
        assert store.integrity_check() == "ok"


def test_repeated_silence_stays_one_context_and_does_not_move_the_scales():
    """The scales follow the distinct contexts only: an hour of silence is one situation."""
    brain = Brain.create(BrainConfig(seed=4))
    silence = brain.body.silence_features
    assert brain.tick(silence, now=0.0).is_new_context  # observed once, as a new prototype
    scales = brain.normalizer.scales
    contexts = {0}
    for t in range(1, 300):
        result = brain.tick(silence, now=float(t))
        if result.context_id is not None:
            contexts.add(result.context_id)
        for utterance_id in list(brain.outstanding):
            brain.reward(utterance_id, "none", now=t + 0.5)
    assert contexts == {0}
    assert brain.normalizer.scales == scales


def test_own_voice_does_not_shape_the_metric():
    brain, cue = _speaking_brain()
    brain.tick(cue, now=1.0)
    before = brain.normalizer.state_dict()
    loud = brain.body.hear(brain.body.utter(np.ones(10) * 0.9), brain.body.sample_rate)
    brain.tick(loud, now=2.0, hearing_self=True)
    after = brain.normalizer.state_dict()
    np.testing.assert_array_equal(before["ear"]["m2"], after["ear"]["m2"])


def test_contexts_learners_start_with_the_babbling_prior_unless_switched_off():
    from babbler.brain.babbling import BABBLING_WIDTHS
    with_prior = Brain.create(BrainConfig(seed=1))
    without = Brain.create(BrainConfig(seed=1, babbling=False))
    cue = with_prior.body.cue("a")
    for brain in (with_prior, without):
        brain.tick(cue, now=0.0)
    assert with_prior.learners[0].prior_width == tuple(BABBLING_WIDTHS.values())
    assert without.learners[0].prior_width is None


def test_a_config_saved_before_babbling_existed_loads_without_it():
    old = BrainConfig(seed=2).to_dict()
    del old["babbling"]
    assert BrainConfig.from_dict(old).babbling is False


def test_hcgs_rewards_flow_back_to_the_recent_prototypes_of_other_contexts():
    """Thesis §5.2.5: the prototype updating queue spans contexts (eq. 5.19 across learners)."""
    brain = Brain.create(BrainConfig(learner="hcgs", seed=5))
    cues = [brain.body.cue(v) for v in ("a", "i")]
    now = 0.0
    for cue in cues:  # two contexts, met once each (silent)
        assert brain.tick(cue, now=now).is_new_context
        now += 1.0
    first = brain.tick(cues[0], now=now)
    brain.reward(first.utterance_id, "none", now=now + 0.5)  # context a's prototype enters the queue
    a_learner = brain.learners[first.context_id]
    key = a_learner.last_prototype
    before = a_learner.prototype_value(key)
    second = brain.tick(cues[1], now=now + 1.0)
    assert second.context_id != first.context_id
    brain.reward(second.utterance_id, "good", now=now + 1.5)
    i_learner = brain.learners[second.context_id]
    upstream = i_learner.prototype_value(i_learner.last_prototype)
    expected = (1 - a_learner.alpha) * before + a_learner.alpha * a_learner.gamma * upstream
    assert upstream > 0 and a_learner.prototype_value(key) == pytest.approx(expected)
    assert [entry[0] for entry in brain.recent_prototypes] == [second.context_id, first.context_id]
    restored = Brain.from_state_dict(brain.state_dict())
    assert list(restored.recent_prototypes) == list(brain.recent_prototypes)


def test_resolved_utterances_keep_the_newest_ids_in_fixed_memory():
    from babbler.brain.brain import ResolvedUtterances

    resolved = ResolvedUtterances(capacity=8)
    for uid in range(1, 21):
        resolved.add(uid, uid % 3 - 1)
    assert [uid for uid, _ in resolved.items()] == list(range(13, 21))
    assert resolved.get(20) == 20 % 3 - 1 and resolved.get(12) is None and resolved.get(99) is None
    resolved.add(5, 1)  # an id older than what its slot holds never evicts the newer one
    assert resolved.get(13) is not None and resolved.get(5) is None
