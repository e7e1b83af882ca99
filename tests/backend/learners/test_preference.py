"""The preference learner: its label channel, its metric fit, its posterior and whole episodes."""

from __future__ import annotations

import numpy as np
import pytest

from babbler import learners
from babbler.learners.preference import learner as preference_learner
from babbler.learners.preference.channel import LabelChannel
from babbler.learners.preference.metric import fit_metric, whitening
from babbler.learners.preference.particles import ComparisonPosterior
from babbler.teachers.judge import TriStateJudge
from babbler.teachers.st1 import CONVERGENCE_FACTOR, draw_episode


def _comparative_episode(dim: int, run: int, cap: int, error: float = 0.0, metric: np.ndarray | None = None,
                         **options) -> tuple[int | None, list[float]]:
    """A comparative teacher (JND 1 % of D0, Good/Bad only beyond it) on episode ``run``; steps to D0/20."""
    draw = draw_episode(run, dim, "random")
    metric = np.eye(dim) if metric is None else metric

    def distance(x: np.ndarray) -> float:
        gap = x - draw.target
        return float(np.sqrt(gap @ metric @ gap))

    noise = np.random.default_rng(draw.noise_seed)
    learner = learners.create("preference", dim=dim, start=draw.start, seed=draw.learner_seed, **options)
    d0 = previous = distance(draw.start)
    distances = []
    for step in range(1, cap + 1):
        d = distance(learner.propose())
        label = "good" if d < previous - 0.01 * d0 else "bad" if d > previous + 0.01 * d0 else "none"
        flip, which, _ = noise.random(3)
        if flip < error:
            label = [other for other in ("good", "none", "bad") if other != label][int(which >= 0.5)]
        learner.feedback(label)
        previous = d
        distances.append(d)
        if d <= d0 / CONVERGENCE_FACTOR:
            return step, distances
    return None, distances


def test_default_learner_is_the_preference_learner_and_old_default_states_restore_as_pbr():
    assert learners.DEFAULT == "preference" == learners.names()[0]
    assert learners.create("default", dim=2, start=np.full(2, 0.5), seed=0).name == "preference"
    pbr = learners.create("pbr", dim=3, start=np.full(3, 0.4), seed=1)
    pbr.propose()
    pbr.feedback("bad")
    legacy = {**pbr.state_dict(), "name": "default"}  # what PBR saved while it was the default
    restored = learners.restore(legacy)
    assert restored.name == "pbr"
    np.testing.assert_array_equal(restored.propose(), pbr.propose())


def test_channel_learns_that_none_means_not_farther_when_the_teacher_says_so():
    channel = LabelChannel()
    # 60 comparisons known to be "closer" labelled None, 60 "farther" labelled Bad: an ST-1-like teacher.
    labels = np.array([1] * 60 + [2] * 60)
    bins = np.zeros((120, 3))
    bins[:60, 0] = 1.0
    bins[60:, 2] = 1.0
    channel.fit(labels, bins)
    assert channel.table[0, 1] > 0.85 and channel.table[2, 2] > 0.85
    assert np.allclose(channel.table.sum(axis=1), 1.0)
    # Information is highest where the side is most uncertain, and zero when it is certain.
    info = channel.information(np.array([[0.5, 0.0, 0.5], [1.0, 0.0, 0.0]]))
    assert info[0] > 0.5 and info[1] == pytest.approx(0.0, abs=1e-12)


def test_a_reversed_good_says_nothing_of_the_side_while_bad_keeps_its_meaning():
    """A halving-bar teacher with slips: Good is rare, and a few slips make it likelier after "farther"
    than after "closer". Only that column is pooled; Bad still tells farther from closer."""
    channel = LabelChannel()
    closer = [0] * 4 + [1] * 50 + [2] * 6       # mostly None, a few Goods, slips to Bad
    farther = [0] * 8 + [1] * 6 + [2] * 46      # mostly Bad, slips to Good more often than Goods came
    labels = np.array(closer + farther)
    bins = np.zeros((len(labels), 3))
    bins[:len(closer), 0] = 1.0
    bins[len(closer):, 2] = 1.0
    channel.fit(labels, bins)
    table = channel.table
    assert table[0, 0] == pytest.approx(table[2, 0])
    assert table[2, 2] > 3 * table[0, 2]
    assert table[0, 1] > 2 * table[2, 1]
    assert np.allclose(table.sum(axis=1), 1.0) and np.all(table > 0)


def test_channel_refuses_a_bad_prior():
    with pytest.raises(ValueError):
        LabelChannel(np.ones((2, 3)))
    with pytest.raises(ValueError):
        LabelChannel(-np.ones((3, 3)))


def test_metric_fit_recovers_an_anisotropic_teacher_from_exact_comparisons():
    rng = np.random.default_rng(0)
    dim = 3
    truth = np.diag([3.0, 1.0, 1.0 / 3.0])
    truth *= dim / np.trace(truth)
    target = np.full(dim, 0.5)
    previous, current = rng.random((400, dim)), rng.random((400, dim))
    closer = np.einsum("ij,jk,ik->i", target - current, truth, target - current) < np.einsum(
        "ij,jk,ik->i", target - previous, truth, target - previous)
    fitted = fit_metric(target, previous, current, np.where(closer, 1, -1), strength=1.0)
    assert np.trace(fitted) == pytest.approx(dim)
    assert np.argmax(np.diag(fitted)) == 0 and np.argmin(np.diag(fitted)) == 2
    white = whitening(fitted)
    np.testing.assert_allclose(white.T @ white, fitted, atol=1e-9)


def test_posterior_concentrates_on_the_target_from_noiseless_comparisons():
    rng = np.random.default_rng(3)
    target = np.array([0.2, 0.7])
    posterior = ComparisonPosterior(2, particles=400, max_comparisons=200, rng=rng)
    previous = rng.random(2)
    for _ in range(40):
        current = rng.random(2)
        closer = np.linalg.norm(current - target) < np.linalg.norm(previous - target)
        posterior.add(previous, current, 0 if closer else 2)
        previous = current
    assert np.linalg.norm(posterior.mean() - target) < 0.1
    assert posterior.spread() < 0.15


@pytest.mark.parametrize("options", [{"particles": 10}, {"max_comparisons": 0}, {"candidates": True},
                                     {"trust": 0.0}])
def test_bad_options_are_refused(options):
    with pytest.raises(ValueError):
        learners.create("preference", dim=3, start=np.full(3, 0.5), seed=0, **options)


def test_learns_from_a_comparative_teacher_and_its_utterances_close_in():
    steps, distances = _comparative_episode(dim=5, run=10000, cap=400)
    assert steps is not None and steps < 150
    # What it says gets better, not only its estimate: the last ten utterances are far closer than the first ten.
    assert np.median(distances[-10:]) < 0.25 * np.median(distances[:10])


def test_learns_through_a_rotated_metric_and_label_noise():
    rng = np.random.default_rng(5)
    q, _ = np.linalg.qr(rng.standard_normal((5, 5)))
    metric = q @ np.diag(np.geomspace(1.0, 3.0, 5)) @ q.T
    steps, _ = _comparative_episode(dim=5, run=10001, cap=1000, error=0.2, metric=metric / np.trace(metric) * 5)
    assert steps is not None


def test_learned_metric_and_tempering_options_run_and_round_trip():
    learner = learners.create("preference", dim=3, start=np.full(3, 0.3), seed=2, learn_metric=True, tempering=True)
    for label in ["bad", "good", "none", "bad"] * 10:
        learner.propose()
        learner.feedback(label)
    copy = learners.restore(learner.state_dict())
    np.testing.assert_array_equal(copy.propose(), learner.propose())
    assert copy.options()["learn_metric"] is True and copy.options()["tempering"] is True


# Two basins in the unit square, judged by ST-1's halving bar: the wanted point G, and a wide
# decoy around L whose floor (0.3) lies above the bar the start sets (D0 / 2), so no Good is ever
# earned there. A learner that starts beside L settles on it unless it starts its search over.
_WANTED, _DECOY = np.array([0.85, 0.85]), np.array([0.2, 0.2])


def _two_basin_episode(seed: int, cap: int) -> tuple[int | None, object]:
    def distance(x: np.ndarray) -> float:
        return float(min(np.linalg.norm(x - _WANTED), 0.3 + 0.2 * np.linalg.norm(x - _DECOY)))

    start = np.array([0.25, 0.15])
    judge = TriStateJudge(distance(start))
    learner = learners.create("preference", dim=2, start=start, seed=seed)
    for step in range(1, cap + 1):
        d = distance(learner.propose())
        learner.feedback(judge.judge(d))
        if d <= distance(start) / CONVERGENCE_FACTOR:
            return step, learner
    return None, learner


@pytest.mark.parametrize("seed", [1, 2])
def test_a_search_stuck_on_an_unpraised_local_optimum_starts_over_and_finds_the_wanted_sound(seed, monkeypatch):
    steps, learner = _two_basin_episode(seed, cap=400)
    assert steps is not None and learner.restarts >= 1
    np.testing.assert_allclose(learner.best(), _WANTED, atol=0.05)
    monkeypatch.setattr(preference_learner, "RESTART_SEARCHES", 10**9)
    steps, learner = _two_basin_episode(seed, cap=400)
    assert steps is None and learner.restarts == 0
    np.testing.assert_allclose(learner.best(), _DECOY, atol=0.05)


def test_after_a_restart_its_best_is_the_old_estimate_until_a_good_and_a_restore_continues_exactly():
    learner = learners.create("preference", dim=3, start=np.full(3, 0.4), seed=4)
    while learner.restarts == 0:
        learner.propose()
        learner.feedback("bad" if learner.steps % 2 else "none")  # a teacher who never praises
    before = learner.best()
    np.testing.assert_array_equal(before, learner.fallback)
    assert np.linalg.norm(learner.posterior.mean() - before) > 0.05  # the new posterior is spread over the box
    copy = learners.restore(learner.state_dict())
    assert copy.restarts == learner.restarts and copy.wide_searches == learner.wide_searches
    np.testing.assert_array_equal(copy.best(), before)
    for learner_ in (learner, copy):
        learner_.propose()
        learner_.feedback("good")
    np.testing.assert_array_equal(copy.propose(), learner.propose())
    assert learner.fallback is None and not np.array_equal(learner.best(), before)


def _slipping_teacher_episode(cap: int) -> tuple[int | None, object]:
    """A teacher who never truly praises, with slips: Good on 10 % of utterances, else Bad and None in turn."""
    rng = np.random.default_rng(3)
    learner = learners.create("preference", dim=3, start=np.full(3, 0.4), seed=5)
    for step in range(1, cap + 1):
        learner.propose()
        learner.feedback("good" if rng.random() < 0.1 else ("bad" if step % 2 else "none"))
        if learner.restarts:
            return step, learner
    return None, learner


def test_a_noisy_teachers_slipped_goods_do_not_hold_a_stuck_search_for_ever(monkeypatch):
    steps, learner = _slipping_teacher_episode(cap=1700)
    assert steps is not None and steps >= preference_learner.RESTART_AFTER_UNPRAISED
    monkeypatch.setattr(preference_learner, "RESTART_AFTER_UNPRAISED", 10**9)
    steps, learner = _slipping_teacher_episode(cap=1700)
    assert steps is None and learner.restarts == 0  # the slips' Goods keep the widest search from ever coming
