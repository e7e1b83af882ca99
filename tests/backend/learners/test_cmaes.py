"""The CMA-ES baseline on mirrored-pair comparisons: pairs, restore by replay, seeding, options, convergence."""

from __future__ import annotations

import numpy as np
import pytest

from babbler import learners
from babbler.learners.cmaes import CMAES, default_popsize
from babbler.serialization import dumps, loads
from babbler.teachers import run_episode


def _labels(n, seed):
    rng = np.random.default_rng(seed)
    return [["good", "none", "bad", None][i] for i in rng.integers(0, 4, n)]


def test_a_generation_is_mirrored_pairs_about_the_mean():
    learner = learners.create("cmaes", dim=4, start=np.full(4, 0.5), seed=3, sigma0=0.02)
    assert learner.popsize == default_popsize(4) == 8
    points = []
    for _ in range(learner.popsize):
        points.append(learner.propose())
        learner.feedback("none")
    pairs = np.array(points).reshape(-1, 2, 4)
    assert np.allclose(pairs[:, 0] + pairs[:, 1], 1.0, atol=1e-9)     # m ± σy with m = 0.5, far from the bounds
    assert np.all(np.abs(pairs[:, 0] - 0.5) > 0)


@pytest.mark.parametrize("cut", [0, 1, 9, 10, 37])
def test_restore_mid_episode_continues_identically(cut):
    labels = _labels(80, cut)
    original = learners.create("cmaes", dim=5, start=np.full(5, 0.3), seed=11)
    for label in labels[:cut]:
        original.propose()
        original.feedback(label)
    pending = cut % 2 == 1
    if pending:
        original.propose()
    state, _ = loads(dumps(original.state_dict(), "learner", 1), "learner", [1])
    restored = learners.restore(state)
    if pending:
        assert np.array_equal(restored.pending, original.pending)
        original.feedback(labels[cut])
        restored.feedback(labels[cut])
    for label in labels[cut + 1 if pending else cut:]:
        assert np.array_equal(original.propose(), restored.propose())
        original.feedback(label)
        restored.feedback(label)
    assert np.array_equal(original.best(), restored.best())


def test_numpy_global_generator_does_not_change_the_proposals():
    runs = []
    for global_seed in (1, 2):
        np.random.seed(global_seed)
        learner = learners.create("cmaes", dim=3, start=np.full(3, 0.5), seed=5)
        trace = []
        for label in _labels(60, 0):
            trace.append(learner.propose())
            learner.feedback(label)
        runs.append(np.array(trace))
    assert np.array_equal(runs[0], runs[1])


@pytest.mark.parametrize("options", [{"sigma0": 0.0}, {"popsize": 5}, {"popsize": 0},
                                     {"popsize": 2.0}])
def test_bad_options_are_refused(options):
    with pytest.raises(ValueError):
        CMAES(dim=3, start=np.full(3, 0.5), seed=0, **options)


def test_converges_under_st1_in_two_dimensions():
    steps = [run_episode("cmaes", 2, 0.0, "random", run, cap=3000).steps for run in range(8)]
    assert all(step is not None for step in steps)
    assert np.median(steps) < 300
