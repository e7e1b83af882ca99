"""The default learner's central placement model and its corner search: mechanics, not benchmark numbers."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from babbler import learners
from babbler.brain.babbling import learner_options
from babbler.learners.bisection import posterior as posterior_module
from babbler.learners.bisection.posterior import FactorisedPosterior, Hypotheses
from babbler.learners.bisection.replay import BAD, GOOD, NONE, correction_loglik, true_labels
from babbler.learners.bisection.vertices import (CornerBelief, best_corner_query, corner_belief, corners,
                                                 vertex_log_correction)
from babbler.learners.pbr import PBRLearner
from babbler.serialization import load, save
from babbler.teachers import ST1Teacher, TriStateJudge, draw_episode

ERRORS = (0.05, 0.25)


def _central(dim=1, window=0.15, mass=0.85):
    return FactorisedPosterior(dim, Hypotheses.standard(ERRORS, (1.0, 1.0), 0.2, (0.2, 0.1, 0.3, 0.4),
                                                        central_window=window, central_mass=mass))


def _only(model, n_models=4):
    weights = np.zeros((n_models, len(ERRORS)))
    weights[model, 0] = 1.0
    return weights


# --- the central model --------------------------------------------------------------------------

def test_every_row_has_the_window_edges_and_each_model_its_own_density():
    posterior = _central(dim=2)
    for j in range(2):
        np.testing.assert_allclose(posterior.edges[j, :4], [0.0, 0.35, 0.65, 1.0])
    lo, hi = np.full(2, 0.35), np.full(2, 0.65)
    np.testing.assert_allclose(posterior.marginals(_only(3)).interval_mass(lo, hi), 0.85)
    np.testing.assert_allclose(posterior.marginals(_only(0)).interval_mass(lo, hi), 0.30)   # uniform
    marginals = posterior.marginals()
    np.testing.assert_allclose(marginals.mass.sum(axis=1) + marginals.atom0 + marginals.atom1, 1.0)


def test_the_central_model_gains_weight_when_cuts_close_in_on_the_middle():
    posterior = _central()
    before = posterior.hypothesis_weights()[3].sum()
    for c, new_above, label in [(0.3, True, "none"), (0.7, False, "none"), (0.4, True, "none")]:
        posterior.observe_cut(0, c, new_above, label)       # t above 0.3, below 0.7, above 0.4
    assert posterior.hypothesis_weights()[3].sum() > before
    far = _central()
    far.observe_cut(0, 0.2, True, "bad")                     # t below 0.2
    assert far.hypothesis_weights()[3].sum() < before


def test_the_remembered_contraction_order_gives_the_searched_einsum_to_the_bit():
    posterior = _central(dim=3)
    rng = np.random.default_rng(5)
    for _ in range(40):   # enough cuts for the segment arrays to grow: new shapes, new searches
        posterior.observe_cut(int(rng.integers(3)), float(rng.random()), bool(rng.random() < 0.5),
                              str(rng.choice(["bad", "none"])))
        h = posterior.hypotheses
        operands = (posterior._component_scale(posterior.hypothesis_weights()), h.density,
                    h.segment_factor(posterior.edges), np.exp(posterior.loglik))
        searched = np.einsum("dme,m,mds,des->ds", *operands, optimize=True)
        for _ in range(2):   # the first call searches (or finds the order of an earlier shape), the second finds it
            assert np.array_equal(posterior_module._optimised_einsum("dme,m,mds,des->ds", *operands), searched)


def test_sampling_follows_the_central_density():
    posterior = _central()
    rng = np.random.default_rng(3)
    draws = posterior.sample(np.full(40_000, 3), np.zeros(40_000, dtype=int), rng)[:, 0]
    assert np.mean(np.abs(draws - 0.5) < 0.15) == pytest.approx(0.85, abs=0.01)


def test_coarsening_never_merges_across_the_window_edges():
    posterior = _central()
    rng = np.random.default_rng(5)
    for _ in range(700):
        posterior.observe_cut(0, float(np.clip(0.36 + 0.05 * rng.standard_normal(), 0.01, 0.99)),
                              bool(rng.random() < 0.5), "bad" if rng.random() < 0.6 else "none")
    row = posterior.edges[0, :posterior.count[0] + 1]
    assert posterior.count[0] <= 256
    assert np.min(np.abs(row - 0.35)) < 1e-12 and np.min(np.abs(row - 0.65)) < 1e-12
    np.testing.assert_allclose(posterior.marginals(_only(3)).mass.sum() + 0.0, 1.0)


@pytest.mark.parametrize("window, mass", [(0.5, 0.9), (0.15, 0.2), (0.15, 1.0)])
def test_central_model_options_are_checked(window, mass):
    with pytest.raises(ValueError):
        _central(window=window, mass=mass)


def test_three_model_priors_still_work_and_have_no_window():
    posterior = FactorisedPosterior(2, Hypotheses.standard(ERRORS, (1.0, 1.0), 0.2, (0.4, 0.2, 0.4)))
    assert posterior.hypotheses.segment_factor(posterior.edges) is None
    assert posterior.count.tolist() == [1, 1]


def test_a_robot_keeps_three_placement_models():
    for babbling in (True, False):
        options = learner_options("pbr", babbling)
        learner = learners.create("pbr", dim=10, start=np.full(10, 0.5), seed=0, **options)
        assert len(learner.model_prior) == 3


# --- corner search --------------------------------------------------------------------------------

def test_corners_enumerates_the_box_corners():
    v = corners(3)
    assert v.shape == (8, 3) and len({tuple(row) for row in v}) == 8 and set(np.unique(v)) == {0.0, 1.0}
    with pytest.raises(ValueError):
        corners(9)                     # beyond MAX_DIM = 8
    assert PBRLearner(9, np.full(9, 0.2), seed=0).corners is None
    assert PBRLearner(8, np.full(8, 0.2), seed=0).corners.shape == (256, 8)


def test_the_vertex_correction_is_the_exact_mean_over_corners():
    """vertex_log_correction == log sum_v P(v | e) G(v, e), written out corner by corner."""
    rng = np.random.default_rng(3)
    posterior = FactorisedPosterior(3, Hypotheses.standard(ERRORS, (1.0, 1.0), 0.2, (0.2, 0.1, 0.3, 0.4)))
    posterior.observe_cut(0, 0.5, True, "none")              # t_0 likely above 0.5
    posterior.observe_cut(2, 0.4, False, "bad")              # t_2 likely above 0.4
    utterances = np.vstack([rng.random((4, 3)), corners(3)[[6, 3]]])
    spoken = np.array([NONE, BAD, GOOD, NONE, BAD])
    factorised = np.array([True, False, False, True, False])
    vertices = corners(3)
    atoms = posterior.vertex_atoms()
    errors = np.array(ERRORS)
    got = vertex_log_correction(vertices, atoms, errors, utterances, spoken, factorised)
    for k, e in enumerate(errors):
        total = 0.0
        for v in vertices:
            prior = np.prod([atoms[j, k] if v[j] == 0 else 1 - atoms[j, k] for j in range(3)])
            g = correction_loglik(v[None], np.array([e]), utterances, spoken, factorised)[0]
            total += prior * np.exp(g)
        assert got[k] == pytest.approx(np.log(total))
    # the atoms follow the cuts: P(t_0 = 0) small, t_1 untouched
    assert atoms[0, 0] < 0.1 and atoms[1, 0] == pytest.approx(0.5)


def test_the_opening_utterance_is_the_middle_only_with_the_central_model_and_no_repair():
    start = np.array([0.1, 0.8, 0.3])
    np.testing.assert_array_equal(PBRLearner(3, start, seed=0).propose(), [0.5, 0.5, 0.5])
    for options in ({"open_at_middle": False}, {"model_prior": (0.4, 0.2, 0.4)}, {"repair": lambda x: x}):
        first = PBRLearner(3, start, seed=0, **options).propose()
        assert not np.allclose(first, 0.5)                     # a cut or a corner, as before
    with pytest.raises(ValueError, match="open_at_middle"):
        PBRLearner(3, start, seed=0, open_at_middle="yes")


def test_corner_belief_replays_the_teacher_exactly():
    rng = np.random.default_rng(7)
    vertices = corners(3)
    target = vertices[5]
    utterances = np.vstack([rng.random(3), rng.random((6, 3)), vertices[[5, 4, 5]]])
    judge = TriStateJudge(np.linalg.norm(utterances[0] - target))
    codes = {"good": GOOD, "none": NONE, "bad": BAD}
    spoken = np.array([codes[judge.judge(np.linalg.norm(u - target))] for u in utterances[1:]])
    belief = corner_belief(vertices, np.array(ERRORS), np.array([0.5, 0.5]), utterances, spoken)
    assert belief.weights.sum() == pytest.approx(1.0) and belief.error_weights.sum() == pytest.approx(1.0)
    assert int(np.argmax(belief.weights)) == 5
    np.testing.assert_allclose(belief.previous, np.linalg.norm(vertices - utterances[-1], axis=1))
    assert belief.bar[5] == pytest.approx(judge.bar)
    # Each corner's likelihood counts its agreements with the spoken labels under each error rate.
    agree = (true_labels(vertices, utterances) == spoken[None, :]).sum(axis=1)
    n = len(spoken)
    log_joint = agree[:, None] * np.log1p(-np.array(ERRORS)) + (n - agree)[:, None] * np.log(
        np.array(ERRORS) / 2)
    expected = np.exp(log_joint - log_joint.max())
    np.testing.assert_allclose(belief.error_weights, expected / expected.sum())


def _mutual_information(labels_of_candidate, weights, error):
    """Brute force I(target; heard label) for one candidate, one error rate."""
    total = 0.0
    joint = np.zeros((len(weights), 3))
    for v, h in itertools.product(range(len(weights)), range(3)):
        joint[v, h] = weights[v] * ((1 - error) if labels_of_candidate[v] == h else error / 2)
    heard = joint.sum(axis=0)
    for v, h in itertools.product(range(len(weights)), range(3)):
        if joint[v, h] > 0:
            total += joint[v, h] * np.log(joint[v, h] / (weights[v] * heard[h]))
    return total


def test_corner_query_separates_two_likely_corners_and_its_gain_is_the_mutual_information():
    vertices = corners(2)                                    # (0,0), (0,1), (1,0), (1,1)
    weights = np.array([0.5, 0.0, 0.5, 0.0])                 # the target is (0, 0) or (1, 0)
    error = 0.1
    previous = np.linalg.norm(vertices - np.array([0.5, 0.5]), axis=1)     # last utterance: the middle
    belief = CornerBelief(weights, weights[:, None] * np.ones((1, 1)), previous, np.full(4, 0.01))
    query, gain = best_corner_query(vertices, belief, np.array([error]))
    distance = np.linalg.norm(vertices - query, axis=1)
    labels = np.where(distance <= 0.01, GOOD, np.where(distance > previous, BAD, NONE))
    assert labels[0] != labels[2]                             # its answer tells the two apart
    assert gain == pytest.approx(_mutual_information(labels, weights, error))
    assert gain > 0


def test_corner_search_runs_on_corners_and_not_with_a_repair():
    draw = draw_episode(3, 5, "boundary")
    learner = PBRLearner(5, draw.start, seed=0)
    teacher = ST1Teacher(draw.target, draw.start, 0.0, np.random.default_rng(0))
    seen_corner = False
    for _ in range(12):
        x = learner.propose()
        seen_corner |= learner.cornering and bool(np.all((x == 0.0) | (x == 1.0)))
        learner.feedback(teacher.respond(x).spoken)
    assert seen_corner
    repaired = PBRLearner(5, draw.start, seed=0, repair=lambda x: np.clip(x, 0.0, 1.0))
    assert repaired.corners is None
    assert PBRLearner(5, draw.start, seed=0, corner_threshold=None).corners is None


def test_corner_search_needs_the_vertex_weight_strictly_above_its_threshold():
    start = np.full(5, 0.3)
    at_threshold = PBRLearner(5, start, seed=0, open_at_middle=False)   # vertex prior 0.3 = threshold
    at_threshold.propose()
    assert not at_threshold.cornering
    above = PBRLearner(5, start, seed=0, open_at_middle=False, model_prior=(0.2, 0.1, 0.4, 0.3))
    x = above.propose()
    assert above.cornering and np.all((x == 0.0) | (x == 1.0))


def test_corner_search_ends_below_corner_exit_times_its_threshold():
    learner = PBRLearner(5, np.full(5, 0.3), seed=0, open_at_middle=False, corner_exit=0.5,
                             model_prior=(0.2, 0.1, 0.4, 0.3))
    weights = np.zeros((4, len(learner.errors)))
    weights[2, 0], weights[0, 0] = 0.16, 0.84                 # above 0.5 x 0.3: the search goes on
    learner.cornering = True
    assert learner._corner_query(weights) is not None and learner.cornering
    weights[2, 0], weights[0, 0] = 0.14, 0.86                 # below: it ends, and the estimate comes next
    assert learner._corner_query(weights) is None
    assert not learner.cornering and learner.returning and learner.corner_exits == 1


def test_restore_mid_corner_search_continues_identically(tmp_path):
    draw = draw_episode(1, 5, "boundary")
    original = learners.create("pbr", dim=5, start=draw.start, seed=draw.learner_seed)
    teacher = ST1Teacher(draw.target, draw.start, 0.25, np.random.default_rng(draw.noise_seed))
    for _ in range(15):                                      # into the corner search
        original.feedback(teacher.respond(original.propose()).spoken)
        if original.cornering:
            break
    path = tmp_path / "learner.babbler"
    save(path, original.state_dict(), kind="learner", version=1)
    state, _ = load(path, kind="learner", versions=[1])
    restored = learners.restore(state)
    assert original.cornering and restored.cornering
    for label in np.random.default_rng(2).choice(["good", "none", "bad", None], size=20):
        np.testing.assert_array_equal(original.propose(), restored.propose())
        original.feedback(label)
        restored.feedback(label)
