"""HCGS (Joshi 2003, §5.2): Q-learning with the queue, the Boltzmann choice, both
reorganisations of §5.2.7, and the learner contract (repair, protocol, state)."""

from __future__ import annotations

import numpy as np
import pytest

from babbler import learners
from babbler.learners.hcgs import HCGS, q_update
from babbler.serialization import dumps, loads


class _Teacher:
    """A tiny exact teacher with ST-1's bar/prev rule, local to the tests."""

    def __init__(self, target: np.ndarray, start: np.ndarray) -> None:
        self.target = target
        self.d0 = self.prev = float(np.linalg.norm(start - target))
        self.bar = self.d0 / 2

    def label(self, x: np.ndarray) -> str:
        d = float(np.linalg.norm(x - self.target))
        if d <= self.bar:
            self.bar /= 2
            out = "good"
        else:
            out = "bad" if d > self.prev else "none"
        self.prev = d
        return out


def _drive(learner, steps, teacher):
    out = []
    for _ in range(steps):
        x = learner.propose()
        out.append(x)
        learner.feedback(teacher.label(x))
    return np.array(out)


# -- Q-learning with the prototype updating queue (eqs. 2.1, 5.19) -------------------------------

def test_q_update_hand_computed_example():
    q = np.array([0.5, -0.2, 1.0, 0.0])
    q_update(q, [1, 3, 0], reward=1.0, alpha=0.1, gamma=0.9)
    # most recent, eq. 2.1: 0.9·(−0.2) + 0.1·(1 + 0.9·max Q = 0.9·1.0) = −0.18 + 0.19 = 0.01
    assert q[1] == pytest.approx(0.01)
    # older, eq. 5.19 with the freshly updated value of the one before: 0.9·0 + 0.1·0.9·0.01
    assert q[3] == pytest.approx(0.0009)
    # oldest: 0.9·0.5 + 0.1·0.9·0.0009
    assert q[0] == pytest.approx(0.45 + 0.000081)
    assert q[2] == 1.0  # not in the queue
    q_update(q, [], reward=1.0, alpha=0.1, gamma=0.9)  # empty queue: nothing


def test_bad_lowers_and_good_raises_the_uttered_cluster():
    q = np.zeros(3)
    q_update(q, [2], reward=-1.0, alpha=0.1, gamma=0.9)
    assert q[2] == pytest.approx(-0.1)
    q_update(q, [0], reward=1.0, alpha=0.1, gamma=0.9)
    assert q[0] == pytest.approx(0.1)


# -- the Boltzmann choice (§5.2.6) ---------------------------------------------------------------

def test_explores_uniformly_in_the_region_until_enough_clusters():
    learner = HCGS(3, np.full(3, 0.5), seed=0, reorganise="none", min_clusters=5)
    for _ in range(4):
        assert learner.exploit_probability() == 0.0
        learner.propose()
        assert not learner._last_exploit
        learner.feedback("none")


def test_exploit_probability_grows_with_good_q_values():
    learner = HCGS(2, np.full(2, 0.5), seed=0, reorganise="none", clusters=4, threshold=0.01)
    for x in ([0.1, 0.1], [0.9, 0.1], [0.1, 0.9], [0.9, 0.9]):
        learner.micro.observe(np.array(x))
    low = learner.exploit_probability()
    learner.micro._q[:4] = [1.0, 1.0, 1.0, 0.0]
    high = learner.exploit_probability()
    assert low == pytest.approx(0.5) and 0.5 < high <= 1.0


def test_exploitation_runs_cg_on_the_model_towards_the_high_q_region():
    learner = HCGS(2, np.full(2, 0.5), seed=0, reorganise="none", clusters=9, threshold=0.01, kernel_factor=0.5)
    grid = np.array([[a, b] for a in (0.1, 0.5, 0.9) for b in (0.1, 0.5, 0.9)])
    for x in grid:
        learner.micro.observe(x)
    learner.micro._q[:9] = -np.linalg.norm(grid - np.array([0.8, 0.2]), axis=1)  # best near (0.8, 0.2)
    x = learner._exploit()
    assert np.linalg.norm(x - [0.8, 0.2]) < np.linalg.norm(grid[np.argmax(learner.micro.q)] - [0.8, 0.2]) + 0.2
    assert np.all((x >= 0) & (x <= 1))


# -- §5.2.7 reorganisations ----------------------------------------------------------------------

def test_thesis_reorganisation_pulls_shrinks_and_reinitialises():
    learner = HCGS(2, np.full(2, 0.5), seed=1, reorganise="thesis", clusters=3, threshold=0.01, shrink=0.5)
    micro = learner.micro
    for x, visits in (([0.2, 0.2], 6), ([0.8, 0.2], 3), ([0.5, 0.9], 1)):
        for _ in range(visits):
            micro.observe(np.array(x))
    micro._q[:3] = [0.4, -0.3, 0.1]
    centres, counts = micro.centres.copy(), micro.counts.astype(float)
    mean = counts @ centres / counts.sum()  # visit-weighted mean = (0.41, 0.27)
    assert np.allclose(mean, [0.41, 0.27])
    learner._reorganise_thesis()
    expected = centres + (1 - counts / counts.max())[:, None] * (mean - centres)
    assert np.allclose(micro.centres, expected)
    assert np.allclose(micro.centres[0], centres[0])  # the most visited stays
    assert np.allclose(micro.centres[2], centres[2] + 5 / 6 * (mean - centres[2]))  # 1 of 6 visits: 5/6 of the way
    assert np.all(micro.counts == 1) and np.all(micro.q == 0.0)
    assert np.allclose(learner.lo, np.clip(mean - 0.25, 0, 1)) and np.allclose(learner.hi, mean + 0.25)


def test_thesis_reorganisation_runs_on_its_clock():
    learner = HCGS(2, np.full(2, 0.5), seed=1, reorganise="thesis", reorganise_every=50)
    teacher = _Teacher(np.array([0.3, 0.6]), learner.start)
    _drive(learner, 49, teacher)
    assert learner.reorganisations == 0
    _drive(learner, 1, teacher)
    assert learner.reorganisations == 1 and np.all(learner.micro.q == 0.0)
    _drive(learner, 100, teacher)
    assert learner.reorganisations == 3
    assert np.all(learner.hi - learner.lo <= 0.75**3 + 1e-12)


def test_fixed_reorganisation_on_good_recentres_halves_and_recycles():
    learner = HCGS(2, np.full(2, 0.5), seed=2, radius0=0.4, clusters=6)
    assert np.allclose(learner.lo, 0.1) and np.allclose(learner.hi, 0.9)
    for _ in range(10):
        learner.propose()
        learner.feedback("none")
    x = learner.propose()
    learner.feedback("good")
    assert learner.radius == pytest.approx(0.2)
    assert np.allclose(learner.centre, x) and np.allclose(learner.anchor, x)
    assert learner.micro.size == 1 and np.allclose(learner.micro.centres[0], x)
    assert learner.micro.q[0] == pytest.approx(1.0)
    assert learner.micro.threshold == pytest.approx(learner.threshold * 0.4)
    assert learner.since_reorganise == 0 and learner.reorganisations == 1


def test_fixed_region_follows_the_exploitation_result():
    learner = HCGS(2, np.full(2, 0.5), seed=3, radius0=0.3, min_clusters=2)
    teacher = _Teacher(np.array([0.8, 0.8]), learner.start)
    moved = False
    for _ in range(200):
        x = learner.propose()
        exploit = learner._last_exploit
        label = teacher.label(x)
        learner.feedback(label)
        if exploit and label != "good":
            assert np.allclose(learner.centre, x)
            moved = True
        assert np.all(learner.lo >= 0) and np.all(learner.hi <= 1)
    assert moved


def test_fixed_reversible_rule_returns_to_the_anchor():
    learner = HCGS(2, np.full(2, 0.5), seed=4, radius0=0.1, bad_threshold=3)
    for _ in range(4):
        learner.propose()
        learner.feedback("bad")
    assert learner.radius == pytest.approx(0.2)
    assert np.allclose(learner.centre, learner.start) and learner.micro.size == 1


def test_no_reward_changes_no_q_value():
    learner = HCGS(2, np.full(2, 0.5), seed=5, reorganise="none")
    for label in ("bad", "none", "bad", "good"):
        learner.propose()
        learner.feedback(label)
    q = learner.micro.q.copy()
    learner.propose()
    learner.feedback(None)
    assert np.array_equal(learner.micro.q[: q.size], q)


# -- the learner contract ------------------------------------------------------------------------

def test_registry_passes_the_options():
    learner = learners.create("hcgs", dim=3, start=np.full(3, 0.5), seed=0, clusters=100, reorganise="thesis")
    assert isinstance(learner, HCGS) and learner.micro.capacity == 100 and learner.reorganise == "thesis"


@pytest.mark.parametrize("bad", [{"clusters": 0}, {"kernel_factor": 0.0}, {"alpha": 0.0}, {"gamma": 1.0},
                                 {"rewards": [1, 0]}, {"reorganise": "sometimes"}, {"shrink": 1.0},
                                 {"radius0": 0.7}, {"follow": "nose"}, {"bad_threshold": 0},
                                 {"clusters": 2.5}, {"queue": True}])
def test_bad_options_raise(bad):
    with pytest.raises(ValueError):
        HCGS(2, np.zeros(2), seed=0, **bad)


@pytest.mark.parametrize("reorganise", ["none", "thesis"])  # "fixed", the default, is in check_learner
def test_repair_is_applied_to_every_proposal_and_to_best(reorganise):
    def repair(x):
        y = x.copy()
        y[2] = max(y[2], y[1])  # an order constraint, like the formants'
        return y

    learner = HCGS(4, np.array([0.2, 0.9, 0.1, 0.5]), seed=6, repair=repair, reorganise=reorganise,
                   reorganise_every=40)
    teacher = _Teacher(np.array([0.6, 0.7, 0.2, 0.1]), learner.start)
    for x in _drive(learner, 150, teacher):
        assert x[2] >= x[1] and np.all((x >= 0) & (x <= 1))
    best = learner.best()
    assert best[2] >= best[1]


@pytest.mark.parametrize("reorganise, pending", [("thesis", True), ("none", False)])  # "fixed": check_learner
def test_state_round_trip_mid_episode_continues_identically(reorganise, pending):
    target = np.array([0.2, 0.8, 0.5])
    a = learners.create("hcgs", dim=3, start=np.full(3, 0.4), seed=9, reorganise=reorganise, reorganise_every=60)
    teacher_a = _Teacher(target, a.start)
    _drive(a, 97, teacher_a)
    if pending:
        a.propose()
    state = loads(dumps(a.state_dict(), "learner", 1), "learner", [1])[0]
    b = learners.restore(state)
    teacher_b = _Teacher(target, b.start)
    teacher_b.prev, teacher_b.bar = teacher_a.prev, teacher_a.bar
    if pending:
        assert np.array_equal(a.pending, b.pending)
        label = teacher_a.label(a.pending)
        teacher_b.label(b.pending)
        a.feedback(label)
        b.feedback(label)
    assert np.array_equal(_drive(a, 80, teacher_a), _drive(b, 80, teacher_b))
    assert np.array_equal(a.best(), b.best())


def test_fixed_gets_twenty_times_closer_noise_free_in_2d():
    rng = np.random.default_rng(11)
    successes = 0
    for trial in range(5):
        target, start = rng.random(2), rng.random(2)
        learner = HCGS(2, start, seed=trial)
        teacher = _Teacher(target, start)
        for _ in range(1500):
            x = learner.propose()
            learner.feedback(teacher.label(x))
            if np.linalg.norm(x - target) <= teacher.d0 / 20:
                successes += 1
                break
    assert successes >= 4


def test_the_brains_queue_keys_go_stale_when_the_clusters_are_renumbered():
    learner = learners.create("hcgs", dim=3, start=np.full(3, 0.5), seed=1, reorganise="thesis",
                              reorganise_every=2)
    learner.propose()
    learner.feedback("good")
    key = learner.last_prototype
    value = learner.prototype_value(key)
    updated = learner.propagate(key, 1.0)
    assert updated == pytest.approx((1 - learner.alpha) * value + learner.alpha * learner.gamma * 1.0)
    learner.propose()
    learner.feedback("none")  # the second feedback reorganises (§5.2.7): clusters renumbered
    assert learner.reorganisations == 1
    assert learner.prototype_value(key) is None and learner.propagate(key, 1.0) is None
