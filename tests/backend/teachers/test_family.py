"""The teacher family: rules, metrics, percepts, composition and the episode's seeding and measures."""

from __future__ import annotations

import numpy as np
import pytest

from babbler.teachers import ST1Teacher, draw_episode, family, make_teacher, run_teacher_episode
from babbler.teachers.episode import PLACEMENTS, draw, longest_repeat, worst_rise
from babbler.teachers.metrics import QuadraticMetric, anisotropic_metric, check_metric_matrix, hz_to_bark, \
    rotated_metric
from babbler.teachers.percepts import DriftingBoxPercept
from babbler.teachers.port import Judge, Utterance
from babbler.teachers.rules import BestSoFarRule, ComparativeRule, make_rule
from babbler.teachers.st1 import euclidean

# --- rules ---------------------------------------------------------------------------------------


def test_comparative_is_none_inside_the_jnd_and_good_or_bad_outside():
    rule = ComparativeRule(1.0, jnd=0.01)           # JND = 0.01 (1 % of D0)
    assert rule.judge(0.995) == "none"             # better, but by less than the JND
    assert rule.judge(1.004) == "none"             # worse by less than the JND (prev is now 0.995)
    assert rule.judge(0.98) == "good"
    assert rule.judge(0.995) == "bad"
    assert rule.judge(0.995) == "none"             # unchanged
    assert rule.goods == 1


def test_comparative_absolute_jnd_does_not_scale_with_d0():
    relative, absolute = ComparativeRule(10.0, jnd=0.05), ComparativeRule(10.0, jnd=0.05, absolute=True)
    assert relative.threshold == pytest.approx(0.5) and absolute.threshold == pytest.approx(0.05)
    assert relative.judge(9.8) == "none" and absolute.judge(9.8) == "good"


def test_best_so_far_praises_only_a_new_best_and_scolds_a_step_back():
    rule = BestSoFarRule(1.0, jnd=0.01)
    assert rule.judge(0.9) == "good"               # beats D0 by more than the JND
    assert rule.judge(0.95) == "bad"               # worse than the previous utterance
    assert rule.judge(0.91) == "none"              # better than the previous, not a new best
    assert rule.judge(0.895) == "none"             # a new best, but by less than the JND
    assert rule.judge(0.885) == "good" and rule.best == pytest.approx(0.885)


@pytest.mark.parametrize("options", [{"jnd": -0.1}, {"jnd": float("nan")}, {"absolute": 1}])
def test_rules_refuse_bad_options(options):
    with pytest.raises((ValueError, TypeError)):
        ComparativeRule(1.0, **options)


def test_make_rule_refuses_unknown_names_and_options_for_st1():
    with pytest.raises(ValueError, match="unknown rule"):
        make_rule("kind", 1.0)
    with pytest.raises(ValueError, match="no options"):
        make_rule("st1", 1.0, jnd=0.1)


# --- metrics -------------------------------------------------------------------------------------


def test_identity_metric_is_st1_distance():
    rng = np.random.default_rng(1)
    metric = QuadraticMetric(np.eye(6))
    for _ in range(20):
        x, t = rng.random(6), rng.random(6)
        assert metric(x, t) == pytest.approx(euclidean(x, t), rel=1e-12)


@pytest.mark.parametrize("condition", [1.0, 3.0, 10.0])
def test_rotated_metric_has_the_asked_condition_number_and_is_not_diagonal(condition):
    metric = rotated_metric(10, np.random.default_rng(2), condition=condition)
    assert metric.condition == pytest.approx(condition, rel=1e-9)
    assert np.allclose(metric.matrix, metric.matrix.T)
    if condition > 1:
        assert np.max(np.abs(metric.matrix - np.diag(np.diag(metric.matrix)))) > 0.01


def test_anisotropic_metric_is_diagonal_with_the_asked_condition_or_weights():
    metric = anisotropic_metric(5, np.random.default_rng(3), condition=10.0)
    assert np.count_nonzero(metric.matrix - np.diag(np.diag(metric.matrix))) == 0
    assert metric.condition == pytest.approx(10.0)
    weighted = anisotropic_metric(2, weights=[4.0, 1.0])
    assert weighted(np.array([1.0, 0.0]), np.zeros(2)) == pytest.approx(2.0)


@pytest.mark.parametrize("matrix, message", [
    (np.array([[1.0, 0.5], [0.0, 1.0]]), "symmetric"),
    (np.array([[1.0, 2.0], [2.0, 1.0]]), "positive definite"),
    (np.array([[1.0, np.inf], [np.inf, 1.0]]), "finite"),
    (np.ones(3), "square"),
])
def test_metric_matrix_validation(matrix, message):
    with pytest.raises(ValueError, match=message):
        check_metric_matrix(matrix)


def test_metric_matrix_of_the_wrong_dimension_is_refused():
    with pytest.raises(ValueError, match="shape"):
        check_metric_matrix(np.eye(3), dim=4)


def test_bark_scale_values():
    # Traunmüller (1990): 1000 Hz -> 8.53 Bark; the low-end correction applies below 2 Bark.
    assert float(hz_to_bark(1000.0)) == pytest.approx(26.81 * 1000 / 2960 - 0.53)
    low = 26.81 * 100 / 2060 - 0.53
    assert float(hz_to_bark(100.0)) == pytest.approx(low + 0.15 * (2 - low))
    assert np.all(np.diff(hz_to_bark(np.linspace(50, 5000, 100))) > 0)


# --- percepts and composition --------------------------------------------------------------------


def test_drifting_target_moves_slowly_inside_the_box_and_restores():
    percept = DriftingBoxPercept(euclidean, np.array([0.0, 0.5, 1.0]), np.random.default_rng(4), rate=0.01)
    utterance = Utterance(1, np.full(3, 0.5))
    for _ in range(50):
        percept.distance(utterance)
    state = percept.state_dict()
    assert np.all((percept.target >= 0) & (percept.target <= 1))
    moved = np.linalg.norm(percept.target - np.array([0.0, 0.5, 1.0]))
    assert 0.0 < moved < 0.3
    after = [percept.distance(utterance) for _ in range(5)]
    percept.load_state_dict(state)
    assert [percept.distance(utterance) for _ in range(5)] == after


def test_family_st1_gives_st1_teachers_verdicts_bit_for_bit():
    episode = draw_episode(7, 5, "random")
    reference = ST1Teacher(episode.target, episode.start, 0.25, np.random.default_rng(episode.noise_seed))
    teacher = make_teacher("st1", episode.target, episode.start, 0.25, np.random.default_rng(episode.noise_seed),
                           np.random.default_rng(0))
    assert isinstance(teacher, Judge)
    rng = np.random.default_rng(8)
    for step in range(1, 300):
        x = episode.start + rng.normal(0, 0.3, 5)
        expected = reference.respond(x)
        verdict = teacher.judge(Utterance(step, x))
        assert (verdict.label, verdict.true_label, verdict.distance) == (expected.spoken, expected.true,
                                                                          expected.distance)


def test_make_teacher_refuses_unknown_names_and_options():
    target, start = np.full(3, 0.2), np.full(3, 0.6)
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="unknown teacher"):
        make_teacher("strict", target, start, 0.0, rng, rng)
    with pytest.raises(ValueError, match="does not take"):
        make_teacher("st1", target, start, 0.0, rng, rng, condition=3.0)
    with pytest.raises(ValueError, match="no options"):
        make_teacher("comparative", target, start, 0.0, rng, rng, rule="st1", jnd=0.1)


def test_a_rule_can_be_swapped_on_any_percept():
    target, start = np.full(3, 0.2), np.full(3, 0.6)
    teacher = make_teacher("rotated", target, start, 0.0, np.random.default_rng(0), np.random.default_rng(1),
                           rule="comparative", jnd=0.05)
    assert isinstance(teacher.rule, ComparativeRule)
    assert teacher.rule.threshold == pytest.approx(0.05 * teacher.initial_distance)


# --- episodes ------------------------------------------------------------------------------------


@pytest.mark.parametrize("placement", ["center", "boundary", "random", "face"])
def test_episode_draw_extends_st1s_draw(placement):
    ours, st1 = draw(3, 5, placement), draw_episode(3, 5, placement)
    assert np.array_equal(ours.target, st1.target) and np.array_equal(ours.start, st1.start)
    assert ours.learner_seed == st1.learner_seed
    assert np.array_equal(np.random.default_rng(ours.noise_seed).random(9),
                          np.random.default_rng(st1.noise_seed).random(9))


def test_outer_placement_keeps_targets_out_of_the_central_region():
    assert "outer" in PLACEMENTS
    targets = np.array([draw(run, 10, "outer").target for run in range(50)])
    assert np.all((targets <= 0.2) | (targets >= 0.8))
    assert 0.3 < np.mean(targets < 0.5) < 0.7


def test_worst_rise_on_a_hand_made_sequence():
    flat = np.full(100, 1.0)
    assert worst_rise(flat, 1.0) == 0.0
    falling = np.linspace(1.0, 0.1, 100)
    assert worst_rise(falling, 1.0) == 0.0
    # Falls to 0.2, then climbs back to 0.6 for good: the rolling median rises by 0.4 D0 (D0 = 2 -> 0.2).
    sequence = np.concatenate([np.full(40, 0.2), np.full(60, 0.6)])
    assert worst_rise(sequence, 2.0) == pytest.approx(0.2)
    # A spike shorter than half the window never moves the median.
    spiky = np.full(100, 0.5)
    spiky[50:54] = 5.0
    assert worst_rise(spiky, 1.0) == 0.0


def test_longest_repeat_ignores_repeats_of_a_praised_sound():
    distances = np.array([1.0, 0.9, 0.9, 0.9, 0.8, 0.7, 0.7, 0.7, 0.7, 0.6])
    labels = ["none", "good", "none", "none", "none", "none", "none", "none", "none", "none"]
    assert longest_repeat(distances, labels) == 3          # 0.7 x4 (the 0.9 run follows a Good)
    labels[5] = "good"
    assert longest_repeat(distances, labels) == 0


def test_run_teacher_episode_pairs_learners_on_the_same_draw_and_is_deterministic():
    first = run_teacher_episode("default", "rotated", 5, 0.2, "outer", 1, cap=300)
    again = run_teacher_episode("default", "rotated", 5, 0.2, "outer", 1, cap=300)
    other = run_teacher_episode("dudc", "rotated", 5, 0.2, "outer", 1, cap=300)
    assert first.steps == again.steps and np.array_equal(first.distances, again.distances)
    assert first.d0 == other.d0                              # same target, start and rotation
    assert len(first.distances) == (first.steps or 300) == len(first.labels)
    if first.converged:
        assert first.distances[-1] <= first.d0 / 20 < first.distances[:-1].min()


def test_every_registered_teacher_runs_an_episode():
    for name in family.names():
        result = run_teacher_episode("dudc", name, 5, 0.0, "random", 0, cap=30)
        assert result.d0 > 0 and np.all(np.isfinite(result.distances)) and np.all(result.distances >= 0)


def test_rotated_teacher_takes_any_positive_definite_matrix():
    matrix = np.array([[2.0, 0.5, 0.0], [0.5, 1.0, 0.0], [0.0, 0.0, 3.0]])
    target, start = np.full(3, 0.2), np.array([0.6, 0.3, 0.9])
    teacher = make_teacher("rotated", target, start, 0.0, np.random.default_rng(0), np.random.default_rng(1),
                           matrix=matrix)
    delta = start - target
    assert teacher.initial_distance == pytest.approx(float(np.sqrt(delta @ matrix @ delta)))
    with pytest.raises(ValueError, match="not both"):
        make_teacher("rotated", target, start, 0.0, np.random.default_rng(0), np.random.default_rng(1),
                     matrix=matrix, condition=3.0)
    with pytest.raises(ValueError, match="positive definite"):
        make_teacher("rotated", target, start, 0.0, np.random.default_rng(0), np.random.default_rng(1),
                     matrix=-matrix)


@pytest.mark.parametrize("name, options", [("rotated", {"matrix": np.eye(4)}), ("drifting", {"rate": 0.0}),
                                           ("silent", {"abstain": 0.0}), ("anisotropic", {"weights": np.ones(4)})])
def test_family_members_reduce_to_st1_when_their_difference_is_switched_off(name, options):
    episode = draw(2, 4, "random")

    def rngs():
        return np.random.default_rng(episode.noise_seed), np.random.default_rng(episode.teacher_seed)

    st1 = make_teacher("st1", episode.target, episode.start, 0.2, *rngs())
    other = make_teacher(name, episode.target, episode.start, 0.2, *rngs(), **options)
    walk = np.random.default_rng(3)
    for step in range(1, 200):
        utterance = Utterance(step, np.clip(episode.start + walk.normal(0, 0.2, 4), 0, 1))
        assert other.judge(utterance) == st1.judge(utterance)
