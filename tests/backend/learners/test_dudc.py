"""DUDC (Joshi 2003, §5.1): EMMP, eq. 5.5, the step-size rules, and the learner contract."""

from __future__ import annotations

import math

import numpy as np
import pytest

from babbler import learners
from babbler.learners.dudc import DUDC, emmp_direction, maturity, update_direction


def _unit(rng: np.random.Generator, d: int) -> np.ndarray:
    v = rng.standard_normal(d)
    return v / np.linalg.norm(v)


# -- EMMP (eqs. 5.1–5.4) -------------------------------------------------------------------------

def test_maturity_schedule_is_eq_5_1():
    assert maturity(0) == 0.0
    assert maturity(40) == pytest.approx(math.log(2.0))
    assert maturity(400) == pytest.approx(math.log(11.0))
    values = [maturity(i) for i in range(0, 2000, 50)]
    assert all(b > a for a, b in zip(values, values[1:]))  # maturity only grows
    with pytest.raises(ValueError):
        maturity(-1)


@pytest.mark.parametrize("d", [2, 5, 10])
def test_emmp_direction_has_unit_norm(d):
    rng = np.random.default_rng(d)
    psi = _unit(rng, d)
    for kappa in (0.0, 0.5, 3.0):
        for _ in range(20):
            out = emmp_direction(psi, kappa, rng.uniform(-1, 1, d))
            assert np.linalg.norm(out) == pytest.approx(1.0)


def test_emmp_is_eqs_5_2_to_5_4_and_matures_towards_psi():
    psi = np.array([1.0, 0.0])
    eps = np.array([0.3, -0.4])
    kappa = 2.0
    omega = eps + kappa * psi
    assert np.allclose(emmp_direction(psi, kappa, eps), omega / np.hypot(*omega))
    rng = np.random.default_rng(0)
    young = np.mean([emmp_direction(psi, maturity(0), rng.uniform(-1, 1, 2)) @ psi for _ in range(2000)])
    old = np.mean([emmp_direction(psi, maturity(4000), rng.uniform(-1, 1, 2)) @ psi for _ in range(2000)])
    assert abs(young) < 0.1  # κ = 0: pure exploration, directions uniform-ish
    assert old > 0.9  # mature: close to Ψ


def test_update_direction_is_eq_5_5_renormalised():
    psi = np.array([1.0, 0.0, 0.0])
    prime = np.array([0.0, 1.0, 0.0])
    raw = psi + 0.1 * 1.0 * (prime - psi)
    assert np.allclose(update_direction(psi, prime, 0.1, 1.0), raw / np.linalg.norm(raw))
    away = update_direction(psi, prime, 0.1, -1.0)  # Bad repels
    assert away @ prime < 0 and np.linalg.norm(away) == pytest.approx(1.0)
    assert np.allclose(update_direction(psi, prime, 0.1, 0.0), psi)


# -- the step-size rules -------------------------------------------------------------------------

def _learner(d=3, **options):
    return DUDC(d, np.full(d, 0.5), seed=1, **options)


def test_good_halves_delta_and_resets_maturity_and_bad_count():
    learner = _learner(bad_threshold=100)
    delta0 = learner.delta
    for _ in range(5):
        learner.propose()
        learner.feedback("none")
    learner.propose()
    learner.feedback("bad")
    learner.propose()  # the revert utterance
    learner.feedback("none")
    assert learner.iota == 6 and learner.bads == 1
    learner.propose()
    learner.feedback("good")
    assert learner.delta == pytest.approx(delta0 / 2)
    assert learner.iota == 0 and learner.bads == 0


def test_bad_overflow_doubles_delta_with_cap_and_restarts_emmp():
    learner = _learner(bad_threshold=3, delta0=0.3, delta_max=1.0)
    for _ in range(4):  # 4 Bads > threshold 3
        learner.propose()
        learner.feedback("bad")
        learner.propose()  # revert
        learner.feedback("none")
    assert learner.delta == pytest.approx(0.6)
    assert learner.iota == 0 and learner.bads == 0 and learner.restarts == 1
    for _ in range(8):
        learner.propose()
        learner.feedback("bad")
        learner.propose()
        learner.feedback("none")
    assert learner.delta == pytest.approx(1.0)  # capped at delta_max
    assert learner.restarts == 3


def test_revert_after_bad_reutters_the_point_and_obeys_a_good_there():
    learner = _learner()
    p = learner.point.copy()
    x = learner.propose()
    assert not np.allclose(x, p)
    learner.feedback("bad")
    assert np.allclose(learner.propose(), p)  # the move back is an utterance
    delta = learner.delta
    learner.feedback("good")
    assert learner.delta == pytest.approx(delta / 2)
    assert np.allclose(learner.point, p)


def test_none_and_good_accept_the_attempt():
    learner = _learner()
    x = learner.propose()
    learner.feedback("none")
    assert np.allclose(learner.point, x)
    y = learner.propose()
    learner.feedback("good")
    assert np.allclose(learner.point, y)


def test_no_reward_is_no_information():
    learner = _learner()
    psi, delta, iota = learner.psi.copy(), learner.delta, learner.iota
    p = learner.point.copy()
    learner.propose()
    learner.feedback(None)
    assert np.allclose(learner.psi, psi) and learner.delta == delta and learner.iota == iota
    assert np.allclose(learner.propose(), p)  # compares the next attempt with p again


def test_blocked_move_counts_as_bad():
    d = 2
    learner = DUDC(d, np.zeros(d), seed=0, delta0=0.1, bad_threshold=1000)
    learner.psi = np.array([-1.0, -1.0]) / math.sqrt(2.0)
    learner.maturity_scale = 1e-9  # κ huge: Ψ' = Ψ, pointing out of the box at the corner
    learner.iota = 10
    x = learner.propose()
    assert np.allclose(x, 0.0)  # clipped back onto the current point
    learner.feedback("none")
    assert learner.bads == 1


# -- the learner contract ------------------------------------------------------------------------

def test_registry_creates_dudc_with_options():
    learner = learners.create("dudc", dim=4, start=np.full(4, 0.2), seed=3, alpha=0.2, move="walk")
    assert isinstance(learner, DUDC) and learner.alpha == 0.2 and learner.move == "walk"
    assert learner.delta0 == pytest.approx(0.2)  # 0.1·√4


@pytest.mark.parametrize("bad", [{"alpha": 0}, {"shrink": 1.5}, {"grow": 0.5}, {"bad_threshold": 0},
                                 {"rewards": (1, 2)}, {"move": "fly"}, {"direction": "up"}])
def test_bad_options_raise(bad):
    with pytest.raises(ValueError):
        DUDC(2, np.zeros(2), seed=0, **bad)


def test_converges_noise_free_in_2d_with_a_local_teacher():
    """A tiny exact bar/prev teacher (ST-1's rule) in the test: DUDC gets 20x closer in 2-D."""
    rng = np.random.default_rng(7)
    successes = 0
    for trial in range(5):
        target, start = rng.random(2), rng.random(2)
        learner = DUDC(2, start, seed=trial)
        d0 = prev = float(np.linalg.norm(start - target))
        bar = d0 / 2
        for _ in range(2000):
            d = float(np.linalg.norm(learner.propose() - target))
            if d <= bar:
                label, bar = "good", bar / 2
            else:
                label = "bad" if d > prev else "none"
            prev = d
            learner.feedback(label)
            if d <= d0 / 20:
                successes += 1
                break
    assert successes >= 4
