"""The default learner: posterior mechanics, queries, protocol, state, repair, and robustness.

No assertions on Table 6.1 numbers here (that is ``babbler bench table61``'s job).
"""

from __future__ import annotations

import numpy as np
import pytest

from babbler import learners
from babbler.learners.bisection.cuts import reachable_cuts, variance_reduction
from babbler.learners.bisection.posterior import FactorisedPosterior, Hypotheses
from babbler.learners.bisection.replay import true_labels
from babbler.learners.pbr import PBRLearner
from babbler.serialization import load, save
from babbler.teachers import NoisyChannel, ST1Teacher, TriStateJudge, draw_episode, drive


def _posterior(errors=(0.01, 0.25), dim=2):
    return FactorisedPosterior(dim, Hypotheses.standard(errors, (1.0,) * len(errors), 0.2, (0.4, 0.2, 0.4)))


def _teach(learner, teacher, steps):
    for _ in range(steps):
        learner.feedback(teacher.respond(learner.propose()).spoken)


# --- posterior ----------------------------------------------------------------------------------

def test_marginals_and_weights_are_normalised():
    posterior = _posterior()
    rng = np.random.default_rng(0)
    for _ in range(40):
        posterior.observe_cut(int(rng.integers(2)), float(rng.random()), bool(rng.random() < 0.5),
                              "bad" if rng.random() < 0.5 else "none")
        marginals = posterior.marginals()
        np.testing.assert_allclose(marginals.mass.sum(axis=1) + marginals.atom0 + marginals.atom1, 1.0)
        assert np.all(marginals.mass >= 0)
        assert posterior.hypothesis_weights().sum() == pytest.approx(1.0)


def test_a_cut_multiplies_the_two_sides_by_the_channel_likelihoods():
    posterior = FactorisedPosterior(1, Hypotheses(np.array([0.25]), np.array([1.0]), np.zeros(1), np.zeros(1),
                                                  np.ones(1), np.ones(1)))
    # The new utterance moved up across 0.3 and was called Bad: t is more likely below 0.3.
    posterior.observe_cut(0, 0.3, True, "bad")
    marginals = posterior.marginals()
    below = marginals.mass[0, marginals.edges[0, 1:] <= 0.3 + 1e-12].sum()
    density_ratio = (below / 0.3) / ((1 - below) / 0.7)
    assert density_ratio == pytest.approx(0.75 / 0.125)


def test_long_episodes_keep_the_step_function_bounded():
    posterior = _posterior(errors=(0.25,), dim=1)
    rng = np.random.default_rng(4)
    for _ in range(700):
        posterior.observe_cut(0, float(np.clip(0.3 + 0.05 * rng.standard_normal(), 0.01, 0.99)),
                              bool(rng.random() < 0.5), "bad" if rng.random() < 0.6 else "none")
    assert posterior.count[0] <= 256
    assert posterior.loglik.shape[2] <= 258 and posterior.edges.shape[1] <= 259  # the arrays stop growing too
    marginals = posterior.marginals()
    assert marginals.mass.sum() + marginals.atom0[0] + marginals.atom1[0] == pytest.approx(1.0)
    assert np.all(np.diff(posterior.edges[0, :posterior.count[0] + 1]) >= 0)


def test_variance_reduction_of_a_noiseless_median_cut():
    marginals = _posterior(errors=(0.01,), dim=1).marginals(np.array([[1.0], [0.0], [0.0]]))
    reduction = variance_reduction(marginals, np.array([[0.5, 0.25]]), error=0.0)
    assert reduction[0, 0] == pytest.approx(1 / 12 - 1 / 48)       # a uniform interval halved
    assert reduction[0, 1] < reduction[0, 0]


def test_reachable_cuts_stay_in_the_box_and_keep_a_minimum_move():
    wanted = np.array([[0.9, 0.5, 0.31]])
    cuts = reachable_cuts(wanted, np.array([0.3]), np.array([0.2]))
    # from 0.3 a move can cut anywhere in [0.15, 0.65]; a cut within 0.1 of 0.3 is pushed to 0.4
    np.testing.assert_allclose(cuts, [[0.65, 0.5, 0.4]])


def test_sampler_follows_the_posterior():
    posterior = _posterior(errors=(0.1,), dim=1)
    posterior.observe_cut(0, 0.5, True, "none")        # t above 0.5 is 9/0.05 = 18 times more likely
    rng = np.random.default_rng(1)
    for model in range(3):
        draws = posterior.sample(np.full(40_000, model), np.zeros(40_000, dtype=int), rng)[:, 0]
        assert np.mean(draws > 0.5) == pytest.approx(0.9 / 0.95, abs=0.01)
    vertex = posterior.sample(np.full(1000, 2), np.zeros(1000, dtype=int), rng)
    assert set(np.unique(vertex)) <= {0.0, 1.0}


def test_replay_agrees_with_the_teachers_judge():
    rng = np.random.default_rng(2)
    targets = rng.random((6, 3))
    utterances = rng.random((40, 3))
    utterances[15:] = targets[0] + (utterances[15:] - targets[0]) * np.geomspace(1, 1e-3, 25)[:, None]
    labels = true_labels(targets, utterances)
    codes = {"good": 0, "none": 1, "bad": 2}
    for k, target in enumerate(targets):
        judge = TriStateJudge(np.linalg.norm(utterances[0] - target))
        expected = [codes[judge.judge(np.linalg.norm(u - target))] for u in utterances[1:]]
        assert labels[k].tolist() == expected


# --- queries ------------------------------------------------------------------------------------

def test_first_query_moves_one_coordinate_across_the_prior_median():
    start = np.array([0.2, 0.7, 0.9])
    learner = PBRLearner(3, start, seed=0, open_at_middle=False)
    q = learner.propose()
    moved = np.flatnonzero(q != start)
    assert len(moved) == 1
    j = moved[0]
    assert (q[j] + start[j]) / 2 == pytest.approx(0.5)


def test_cut_queries_change_one_coordinate_and_stay_in_the_box():
    draw = draw_episode(0, 5, "random")
    learner = PBRLearner(5, draw.start, seed=draw.learner_seed)
    teacher = ST1Teacher(draw.target, draw.start, 0.25, np.random.default_rng(0))
    previous = draw.start
    single = 0
    for _ in range(60):
        x = learner.propose()
        assert np.all((x >= 0) & (x <= 1))
        single += np.count_nonzero(x != previous) == 1
        learner.feedback(teacher.respond(x).spoken)
        previous = x
    assert single >= 45                                    # the rest are probes


def test_none_label_leaves_the_posterior_unchanged():
    learner = PBRLearner(4, np.full(4, 0.3), seed=3)
    teacher = ST1Teacher(np.full(4, 0.6), np.full(4, 0.3), 0.0, np.random.default_rng(0))
    _teach(learner, teacher, 10)
    before = learner.posterior.state_dict()
    x = learner.propose()
    learner.feedback(None)
    after = learner.posterior.state_dict()
    for key in before:
        np.testing.assert_array_equal(before[key], after[key])
    np.testing.assert_array_equal(learner.point, x)        # the teacher's "previous utterance" moved on


def test_best_is_inside_the_box():
    learner = PBRLearner(3, np.full(3, 0.5), seed=0)
    teacher = ST1Teacher(np.array([0.1, 0.9, 0.5]), np.full(3, 0.5), 0.0, np.random.default_rng(0))
    _teach(learner, teacher, 30)
    best = learner.best()
    assert best.shape == (3,) and np.all((best >= 0) & (best <= 1))
    assert np.linalg.norm(best - teacher.target) < 0.1


# --- protocol and options ----------------------------------------------------------------------

@pytest.mark.parametrize("options, match", [
    ({"errors": (0.0, 0.1), "error_prior": (1, 1)}, "error rate"),
    ({"errors": (0.1, 0.2), "error_prior": (1,)}, "error_prior"),
    ({"model_prior": (0.5, 0.5, 0.5)}, "model_prior"),
    ({"probe_threshold": 0.0}, "probe_threshold"),
    ({"min_step": -1}, "min_step"),
    ({"face_atom": 0.7}, "face_atom"),
    ({"prior_width": 0.0}, "prior_width"),
    ({"prior_width": (0.1, 0.6)}, "prior_width"),
    ({"prior_width": 0.2, "prior_mass": 1.0}, "prior_mass"),
])
def test_option_validation(options, match):
    with pytest.raises(ValueError, match=match):
        PBRLearner(2, np.full(2, 0.5), seed=0, **options)


# --- state --------------------------------------------------------------------------------------

def test_history_stops_storing_past_max_history_and_restores_identically():
    """Past ``max_history`` the episode is no longer replayed, so the history only counts: its arrays stay
    at ``max_history`` (+ the start) however long the robot is taught; a restore continues identically."""
    max_history = 30
    learner = learners.create("pbr", dim=4, start=np.full(4, 0.5), seed=3, max_history=max_history)
    labels = np.random.default_rng(5).choice(["good", "none", "bad", None], size=200)
    for label in labels[:120]:
        learner.propose()
        learner.feedback(label)
    history = learner.history
    assert history.size == 120
    assert history.spoken.shape == (max_history,) and history.utterances.shape == (max_history + 1, 4)
    assert len(history._spoken) <= max_history + 1 and len(history._utterances) <= max_history + 1
    state = learner.state_dict()
    assert len(state["learner"]["history"]["spoken"]) == max_history and state["learner"]["history"]["size"] == 120
    restored = learners.restore(state)
    assert restored.history.size == 120
    for label in labels[120:]:
        np.testing.assert_array_equal(learner.propose(), restored.propose())
        learner.feedback(label)
        restored.feedback(label)
    np.testing.assert_array_equal(learner.best(), restored.best())
    assert len(learner.history._spoken) <= max_history + 1 and learner.history.size == 200


def test_a_bounded_history_proposes_exactly_what_an_unbounded_one_did():
    """Stopping the history at max_history changes no proposal: the arrays past it were never read."""
    from babbler.learners.bisection.history import History

    bounded = learners.create("pbr", dim=3, start=np.full(3, 0.3), seed=11, max_history=40)
    unbounded = learners.create("pbr", dim=3, start=np.full(3, 0.3), seed=11, max_history=40)
    unbounded.history = History(unbounded.start, limit=None)
    labels = np.random.default_rng(7).choice(["good", "none", "bad", None], size=160)
    for label in labels:
        np.testing.assert_array_equal(bounded.propose(), unbounded.propose())
        bounded.feedback(label)
        unbounded.feedback(label)
    assert unbounded.history.spoken.shape == (160,) and bounded.history.spoken.shape == (40,)
    np.testing.assert_array_equal(bounded.best(), unbounded.best())


def test_an_unbounded_history_state_is_cut_on_restore():
    """A state saved before the history was bounded (every utterance stored) restores to the bound and
    continues as the learner that saved it."""
    learner = learners.create("pbr", dim=3, start=np.full(3, 0.4), seed=8, max_history=20)
    labels = np.random.default_rng(2).choice(["good", "none", "bad", None], size=90)
    for label in labels[:60]:
        learner.propose()
        learner.feedback(label)
    state = learner.state_dict()
    steps = np.random.default_rng(0).random((60, 3))
    history = state["learner"]["history"]
    history["utterances"] = np.concatenate([history["utterances"], steps[20:]])  # the old, unbounded format
    history["spoken"] = np.concatenate([history["spoken"], np.zeros(40, dtype=np.int64)])
    history["factorised"] = np.concatenate([history["factorised"], np.zeros(40, dtype=bool)])
    del history["size"]
    restored = learners.restore(state)
    assert restored.history.size == 60 and restored.history.spoken.shape == (20,)
    for label in labels[60:]:
        np.testing.assert_array_equal(learner.propose(), restored.propose())
        learner.feedback(label)
        restored.feedback(label)


# --- repair -------------------------------------------------------------------------------------

GAP = 0.05


def ordered_repair(x):
    """Sort coordinates 0..3 and space them at least GAP apart (the formant-order constraint)."""
    y = np.array(x, dtype=np.float64)
    ordered = np.sort(y[:4])
    for i in range(1, 4):
        ordered[i] = max(ordered[i], ordered[i - 1] + GAP)
    overflow = max(ordered[3] - 1.0, 0.0)
    y[:4] = ordered - overflow
    return y


def _feasible(x):
    return np.allclose(ordered_repair(x), x)


@pytest.mark.parametrize("run", range(6))
def test_repair_is_respected_and_the_learner_still_converges(run):
    rng = np.random.default_rng(100 + run)
    target = ordered_repair(rng.random(6))
    start = ordered_repair(rng.random(6))
    learner = learners.create("pbr", dim=6, start=start, seed=run, repair=ordered_repair)
    teacher = ST1Teacher(target, start, 0.1, np.random.default_rng(run), abstain=0.1)
    proposals = []
    original_propose = learner.propose

    def recording_propose():
        proposals.append(original_propose())
        return proposals[-1]

    learner.propose = recording_propose
    result = drive(learner, teacher, cap=3000)
    assert result.converged
    assert all(_feasible(x) for x in proposals)
    assert _feasible(learner.best())


# --- robustness: non-Euclidean, noisy, abstaining teachers ---------------------------------------

def _episode_under(distance_factory, run, dim=10, error=0.05, abstain=0.1, cap=3000):
    draw = draw_episode(run, dim, "random")
    rng = np.random.default_rng(run)
    teacher = ST1Teacher(draw.target, draw.start, error, np.random.default_rng(draw.noise_seed), abstain=abstain,
                         distance=distance_factory(rng, dim))
    learner = learners.create("pbr", dim=dim, start=draw.start, seed=draw.learner_seed)
    return drive(learner, teacher, cap)


def anisotropic(rng, dim):
    """Coordinates weighted from 0.3 to 3 (a 10:1 spread), in random order."""
    weights = np.geomspace(0.3, 3.0, dim)[rng.permutation(dim)]
    return lambda x, t: float(np.linalg.norm(weights * (x - t)))


def transformed_and_noisy(rng, dim):
    """sqrt of the distance, blurred by 2% log-normal noise on every judgement."""
    return lambda x, t: float(np.sqrt(np.linalg.norm(x - t)) * np.exp(0.02 * rng.standard_normal()))


@pytest.mark.parametrize("distance", [anisotropic, transformed_and_noisy], ids=["anisotropic", "noisy-monotone"])
def test_converges_under_a_non_euclidean_abstaining_teacher(distance):
    results = [_episode_under(distance, 30_000 + run) for run in range(40)]
    assert sum(r.converged for r in results) >= 38


def test_channel_abstention_alone_does_not_stall():
    draw = draw_episode(1, 5, "center")
    teacher = ST1Teacher(draw.target, draw.start, 0.0, np.random.default_rng(1), abstain=0.5)
    learner = learners.create("pbr", dim=5, start=draw.start, seed=1)
    assert drive(learner, teacher, cap=2000).converged


def test_channel_is_the_teachers():
    assert isinstance(ST1Teacher(np.zeros(1), np.ones(1), 0.0, np.random.default_rng(0)).channel, NoisyChannel)


# --- the developmental (babbling) prior ---------------------------------------------------------

def test_babbling_prior_puts_its_mass_around_the_start():
    start = np.array([0.3, 0.0, 0.9])
    learner = PBRLearner(3, start, seed=0, prior_width=(0.1, 0.2, 0.05), prior_mass=0.8,
                             model_prior=(0.4, 0.2, 0.4))  # a robot's placement models
    marginals = learner.posterior.marginals()
    lo, hi = np.array([0.2, 0.0, 0.85]), np.array([0.4, 0.2, 0.95])
    inside = marginals.interval_mass(lo, hi)
    # Under the interior model exactly 0.8 of the density lies in the window; the face atoms of the
    # other models share their end segment's factor (coordinate 1 starts on its face: it gains).
    only_interior = np.zeros((len(learner.model_prior), len(learner.errors)))
    only_interior[0, 0] = 1.0
    interior = learner.posterior.marginals(only_interior)
    np.testing.assert_allclose(interior.interval_mass(lo, hi), 0.8, atol=1e-12)
    assert inside[1] > 0.8 and np.all(inside > 0.5)
    for j in range(3):
        assert marginals.mass[j].sum() + marginals.atom0[j] + marginals.atom1[j] == pytest.approx(1.0)


def test_babbling_prior_keeps_the_first_moves_near_the_start():
    start = np.full(10, 0.5)
    narrow = PBRLearner(10, start, seed=0, prior_width=0.05, prior_mass=0.9)
    wide = PBRLearner(10, start, seed=0, open_at_middle=False)   # the cuts, not the opening
    for learner in (narrow, wide):
        moves, previous = [], start
        for label in ["bad", "none"] * 5:
            x = learner.propose()
            moves.append(np.max(np.abs(x - previous)))
            previous = x
            learner.feedback(label)
        learner.moves = moves
    assert max(narrow.moves) < 0.1 < min(wide.moves)


def test_babbling_prior_survives_save_and_restore(tmp_path):
    learner = learners.create("pbr", dim=4, start=np.full(4, 0.4), seed=2, prior_width=(0.1, 0.1, 0.2, 0.05))
    for label in ("bad", "none", "good", "bad"):
        learner.propose()
        learner.feedback(label)
    path = tmp_path / "learner.babbler"
    save(path, learner.state_dict(), kind="learner", version=1)
    restored = learners.restore(load(path, kind="learner", versions=[1])[0])
    assert restored.prior_width == learner.prior_width
    np.testing.assert_array_equal(restored.propose(), learner.propose())
