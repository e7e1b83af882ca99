"""The homing test (babbler.learners.bisection.homing) and its use in the default learner: mechanics only."""

from __future__ import annotations

import numpy as np
import pytest

from babbler import learners
from babbler.brain.babbling import HOME_EVERY, learner_options
from babbler.learners.bisection.homing import HomingTest
from babbler.serialization import load, save

START = np.array([0.5, 0.2, 0.8])
WIDTH = np.array([0.1, 0.1, 0.3])


def _run_test(test: HomingTest, estimate: np.ndarray, labels: tuple) -> tuple[list[np.ndarray], np.ndarray | None]:
    """Drive one whole test: its three utterances and what observe returned last."""
    uttered, result = [], None
    for label in labels:
        point = test.propose(estimate)
        assert point is not None
        uttered.append(point)
        result = test.observe(label)
    return uttered, result


def _due(every=3) -> HomingTest:
    test = HomingTest(START, WIDTH, every)
    for _ in range(every):
        assert test.propose(START) is None
        test.observe("none")
    return test


def test_no_test_before_the_interval_nor_without_stray_controls():
    test = HomingTest(START, WIDTH, 3)
    stray = np.array([0.5, 0.6, 0.8])
    for _ in range(3):
        assert test.propose(stray) is None
        test.observe("bad")
    assert test.propose(START + 0.05) is None          # due, but every control inside its window
    assert test.propose(stray) is not None


def test_the_test_utters_estimate_home_estimate_and_passes_on_none_then_bad():
    test = _due()
    estimate = np.array([0.52, 0.6, 0.3])               # controls 1 and 2 stray (0.4 > 0.1, 0.5 > 0.3)
    uttered, stray = _run_test(test, estimate, ("bad", "none", "bad"))
    np.testing.assert_array_equal(uttered[0], estimate)
    np.testing.assert_array_equal(uttered[1], [0.52, 0.2, 0.8])
    np.testing.assert_array_equal(uttered[2], estimate)
    np.testing.assert_array_equal(stray, [1, 2])
    assert test.stage == 0 and test.interval == 3


@pytest.mark.parametrize("labels", [("none", "bad", "bad"), ("none", "good", "none"), ("none", "none", "good")])
def test_a_failed_test_resets_nothing_and_doubles_the_interval(labels):
    test = _due()
    _, stray = _run_test(test, np.array([0.5, 0.6, 0.8]), labels)
    assert stray is None
    assert test.interval == 6
    for _ in range(6):
        assert test.propose(np.array([0.5, 0.6, 0.8])) is None
        test.observe("none")
    assert test.propose(np.array([0.5, 0.6, 0.8])) is not None


def test_backoff_is_bounded_and_a_pass_restores_the_interval():
    test = HomingTest(START, WIDTH, 1)
    for _ in range(12):
        while test.propose(np.array([0.9, 0.2, 0.8])) is None:
            test.observe("none")
        _run_test(test, np.array([0.9, 0.2, 0.8]), ("none", "bad", "none"))
    assert test.interval == 64
    while test.propose(np.array([0.9, 0.2, 0.8])) is None:
        test.observe("none")
    _, stray = _run_test(test, np.array([0.9, 0.2, 0.8]), ("none", "good", "bad"))
    np.testing.assert_array_equal(stray, [0])
    assert test.interval == 1


def test_a_silent_answer_is_no_evidence_and_keeps_the_interval():
    test = _due()
    _, stray = _run_test(test, np.array([0.5, 0.6, 0.8]), ("none", None, "bad"))
    assert stray is None and test.interval == 3


def test_state_round_trip_mid_test_and_bad_states_refused():
    test = _due()
    test.propose(np.array([0.5, 0.6, 0.8]))
    test.observe("none")
    copy = HomingTest(START, WIDTH, 3)
    copy.load_state_dict(test.state_dict())
    np.testing.assert_array_equal(copy.propose(START), test.propose(START))
    with pytest.raises(ValueError, match="inconsistent"):
        copy.load_state_dict({**test.state_dict(), "estimate": None})
    with pytest.raises(ValueError, match="label"):
        copy.load_state_dict({**test.state_dict(), "home_label": "great"})
    with pytest.raises(ValueError, match=">= 1"):
        HomingTest(START, WIDTH, 0)


# --- in the default learner ---------------------------------------------------------------------

def _robot_learner(seed=0):
    options = learner_options("pbr", babbling=True)
    return learners.create("pbr", dim=3, start=START, seed=seed, **{
        **options, "prior_width": tuple(WIDTH), "model_prior": (1.0, 0.0, 0.0), "home_every": 4})


def test_robots_home_and_homing_needs_a_babbling_prior():
    assert learner_options("pbr", babbling=True)["home_every"] == HOME_EVERY
    assert "home_every" not in learner_options("pbr", babbling=False)
    with pytest.raises(ValueError, match="prior_width"):
        learners.create("pbr", dim=3, start=START, seed=0, home_every=5)


def _push_out(learner, control: int, upwards: bool, answers: int) -> bool:
    """Answer so that ``control``'s posterior moves out of its window (the side a move of it went to is
    better); stops early, leaving the proposal pending, when a homing test starts (returns True)."""
    for _ in range(answers):
        previous = learner.point.copy()
        proposal = learner.propose()
        if learner.homing.stage == 1:
            return True
        moved = np.flatnonzero(np.abs(proposal - previous) > 1e-12)
        toward = len(moved) == 1 and moved[0] == control and (proposal[control] > previous[control]) == upwards
        learner.feedback("none" if toward or len(moved) != 1 else "bad")
    return False


def _until_a_test_starts(learner) -> None:
    learner.homing.interval = 10**6          # no test while pushing
    _push_out(learner, 1, upwards=True, answers=60)
    assert learner.best()[1] > START[1] + WIDTH[1]                         # control 1 strayed
    learner.homing.interval = learner.homing.since
    assert _push_out(learner, 1, upwards=True, answers=1)


def test_a_passed_test_forgets_the_stray_controls_and_a_failed_one_keeps_them():
    passed, failed = _robot_learner(), _robot_learner()
    for learner, (home_answer, estimate_answer) in ((passed, ("none", "bad")), (failed, ("bad", "none"))):
        _until_a_test_starts(learner)
        learner.feedback("none")                                           # E (pending)
        np.testing.assert_allclose(learner.propose()[1], START[1])         # H: control 1 back at the start
        learner.feedback(home_answer)
        learner.propose()                                                  # E again
        learner.feedback(estimate_answer)
    assert abs(passed.best()[1] - START[1]) < WIDTH[1]                     # back in the prior's window
    assert failed.best()[1] > START[1] + WIDTH[1]


def test_restore_mid_homing_test_continues_identically(tmp_path):
    original = _robot_learner(seed=3)
    _until_a_test_starts(original)
    original.feedback("none")
    assert original.homing.stage == 2
    path = tmp_path / "learner.babbler"
    save(path, original.state_dict(), kind="learner", version=1)
    state, _ = load(path, kind="learner", versions=[1])
    restored = learners.restore(state)
    for label in np.random.default_rng(4).choice(["good", "none", "bad", None], size=20):
        np.testing.assert_array_equal(original.propose(), restored.propose())
        original.feedback(label)
        restored.feedback(label)
