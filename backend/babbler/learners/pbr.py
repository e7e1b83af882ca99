"""PBR, probabilistic bisection by reflection: noisy one-coordinate bisection plus probes.

Each utterance differs from the previous one in one coordinate ``j``, so Bad / None says on
which side of the midpoint of ``p_j`` and ``q_j`` the target's ``t_j`` lies, whatever the metric
does to the other coordinates. The per-coordinate posterior is exact
(:mod:`~babbler.learners.bisection.posterior`) and mixed over error rates and placement models
(interior, faces, vertex, central); what cuts leave out (absolute Goods, probes) is restored by
replaying the teacher for posterior draws (:mod:`~babbler.learners.bisection.belief`). Each
utterance is the cut of largest expected variance reduction (:mod:`~babbler.learners.bisection.cuts`),
a probe once convergence is likely enough, a corner query while the vertex model dominates
(:mod:`~babbler.learners.bisection.vertices`), or with ``home_every`` a homing test
(:mod:`~babbler.learners.bisection.homing`).

The default learner before the preference learner; robots keep it. Design, pilot figures and
known limits: ``docs/decisions/pbr-learner.md``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from babbler.learners.base import Label, Learner, Repair, check_flag, clip_to_box
from babbler.learners.bisection.belief import Belief, corrected_belief, corrected_weights
from babbler.learners.bisection.cuts import reachable_cuts, variance_reduction
from babbler.learners.bisection.history import History
from babbler.learners.bisection.homing import HomingTest
from babbler.learners.bisection.posterior import (CENTRAL_MASS, CENTRAL_WINDOW, FactorisedPosterior, Hypotheses,
                                                  Marginals)
from babbler.learners.bisection.vertices import MAX_DIM as CORNER_MAX_DIM
from babbler.learners.bisection.vertices import best_corner_query, corner_belief, corners

# Candidate cuts: these quantiles of each coordinate's posterior (then moved to where one move can cut).
_LEVELS = np.array([0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8])
# The convergence criterion the learner aims at (ST-1 and Joshi 2003 §6.1: a 20-fold distance reduction).
_CONVERGENCE_FACTOR = 20.0
_FEASIBLE_TOLERANCE = 1e-9
# With a repair: shorter moves toward the same cuts, tried when the full move is infeasible.
_SHRINKS = (0.5, 0.25)
# After the corner search has ended once, the vertex model needs this weight to restart it (noisy weight
# estimates hovering near corner_threshold would otherwise toggle it, each time far from the estimate).
_REENTRY = 0.5
# Model weights are normalised float sums: a prior weight equal to corner_threshold must not enter by rounding.
_WEIGHT_TOLERANCE = 1e-9


def _check(name: str, value: float, low: float, high: float, low_open: bool = False) -> float:
    value = float(value)
    if not math.isfinite(value) or value > high or value < low or (low_open and value == low):
        bound = f"({low}, {high}]" if low_open else f"[{low}, {high}]"
        raise ValueError(f"{name} must lie in {bound}, got {value!r}")
    return value


class PBRLearner(Learner):
    """Noisy probabilistic bisection by one-coordinate moves, with replay-calibrated probes and corner search.

    Parameters
    ----------
    dim, start, seed, repair
        See :class:`~babbler.learners.base.Learner`.
    errors : tuple of float in (0, 0.6], default (0.01, 0.05, 0.1, 0.17, 0.25, 0.33, 0.45)
        Hypothesised label error rates.
    error_prior : tuple of float > 0, default (4, 3, 2, 1.5, 1, 1, 1)
        Prior weights of ``errors`` (normalised).
    face_atom : float in [0, 0.49], default 0.2
        Mass on each face of a coordinate under the faces model.
    model_prior : 3 or 4 floats summing to 1, default (0.2, 0.1, 0.3, 0.4)
        Prior weights of the models (interior, faces, vertex[, central]).
    central_window : float in (0, 0.5), default 0.1
        Half-width (box units) of the central model's window around 0.5.
    central_mass : float in (2 central_window, 1), default 0.85
        Share of the central model's density inside its window.
    probe_threshold : float in (0, 1], default 0.3
        Probe when the estimated probability of converging reaches this.
    min_step, step_gain : float > 0 and float >= 0, default 0.5 and 3
        Shortest move, ``min_step (1 + step_gain e) sd``, in posterior standard deviations of the
        moved coordinate, ``e`` the posterior mean error rate.
    draws_per_error, refresh_every : int >= 1, default 20 and 5
        Posterior draws per error rate for the replay; redraw at least every ``refresh_every`` steps.
    gate : float in (0, 1], default 0.5
        Consider a probe only when an upper bound on the convergence probability reaches
        ``gate * probe_threshold``.
    max_history : int >= 1, default 600
        Stop replaying the episode beyond this many utterances.
    prior_width : float in (0, 0.5], (dim,) such floats, or None, default None
        None: a uniform prior over the box. Otherwise the babbling prior: ``prior_mass`` of each
        coordinate's interior density within ``start_j ± prior_width_j`` (:mod:`babbler.brain.babbling`).
    prior_mass : float in (0, 1), default 0.8
        See ``prior_width``.
    corner_threshold : float in (0, 1] or None, default 0.3
        Search the corners while the vertex model's weight is strictly above this (None: never).
    corner_exit : float in [0, 1], default 0.1
        Stop a corner search below ``corner_exit * corner_threshold``.
    open_at_middle : bool, default True
        Utter the box's middle first (only without a repair and with the central model).
    home_every : int >= 1 or None, default None
        Utterances between homing tests, doubling after each failed one; needs ``prior_width``.
    """

    name = "pbr"

    def __init__(self, dim: int, start: np.ndarray, seed: int, repair: Repair | None = None, *,
                 errors: tuple[float, ...] = (0.01, 0.05, 0.1, 0.17, 0.25, 0.33, 0.45),
                 error_prior: tuple[float, ...] = (4, 3, 2, 1.5, 1, 1, 1),
                 face_atom: float = 0.2, model_prior: tuple[float, ...] = (0.2, 0.1, 0.3, 0.4),
                 central_window: float = CENTRAL_WINDOW, central_mass: float = CENTRAL_MASS,
                 probe_threshold: float = 0.3, min_step: float = 0.5, step_gain: float = 3.0,
                 draws_per_error: int = 20, refresh_every: int = 5, gate: float = 0.5,
                 max_history: int = 600, prior_width: float | tuple[float, ...] | None = None,
                 prior_mass: float = 0.8, corner_threshold: float | None = 0.3, corner_exit: float = 0.1,
                 home_every: int | None = None, open_at_middle: bool = True) -> None:
        super().__init__(dim, start, seed, repair)
        self.errors = tuple(_check("each error rate", e, 0.0, 0.6, low_open=True) for e in errors)
        self.error_prior = tuple(_check("each error_prior weight", w, 0.0, math.inf, low_open=True)
                                 for w in error_prior)
        self.face_atom = _check("face_atom", face_atom, 0.0, 0.49)
        self.model_prior = tuple(_check("each model_prior weight", w, 0.0, 1.0) for w in model_prior)
        if len(self.model_prior) not in (3, 4) or not math.isclose(sum(self.model_prior), 1.0):
            raise ValueError("model_prior must be 3 or 4 weights (interior, faces, vertex[, central]) summing to 1, "
                             f"got {model_prior}")
        self.central_window = _check("central_window", central_window, 0.0, 0.5, low_open=True)
        self.central_mass = _check("central_mass", central_mass, 2.0 * self.central_window, 1.0, low_open=True)
        self.probe_threshold = _check("probe_threshold", probe_threshold, 0.0, 1.0, low_open=True)
        self.min_step = _check("min_step", min_step, 0.0, 10.0, low_open=True)
        self.step_gain = _check("step_gain", step_gain, 0.0, 100.0)
        self.draws_per_error = int(_check("draws_per_error", draws_per_error, 1, 10_000))
        self.refresh_every = int(_check("refresh_every", refresh_every, 1, 10_000))
        self.gate = _check("gate", gate, 0.0, 1.0, low_open=True)
        self.max_history = int(_check("max_history", max_history, 1, 1_000_000))
        self.prior_width = None if prior_width is None else tuple(
            _check("each prior_width", w, 0.0, 0.5, low_open=True)
            for w in np.broadcast_to(np.asarray(prior_width, dtype=np.float64), (self.dim,)))
        self.prior_mass = _check("prior_mass", prior_mass, 0.0, 1.0, low_open=True)
        self.corner_threshold = None if corner_threshold is None else _check(
            "corner_threshold", corner_threshold, 0.0, 1.0, low_open=True)
        self.corner_exit = _check("corner_exit", corner_exit, 0.0, 1.0)
        if self.prior_mass >= 1.0:
            raise ValueError(f"prior_mass must lie in (0, 1), got {prior_mass!r}")
        self.open_at_middle = check_flag("open_at_middle", open_at_middle)
        self.home_every = None if home_every is None else int(_check("home_every", home_every, 1, 1_000_000))
        if self.home_every is not None and self.prior_width is None:
            raise ValueError("home_every needs a babbling prior (prior_width): homing returns controls to its windows")
        hypotheses = Hypotheses.standard(self.errors, self.error_prior, self.face_atom, self.model_prior,
                                         self.central_window, self.central_mass)
        self.posterior = FactorisedPosterior(self.dim, hypotheses)
        if self.prior_width is not None:
            for j in range(self.dim):
                self._observe_babbling_prior(j)
        self.history = History(self.start, limit=self.max_history)
        self.rng = np.random.default_rng(self.seed)
        self.point = self.start.copy()
        self.log_correction = np.zeros((len(self.model_prior), len(self.errors)))
        self.cuts_since_probe = 0
        self.since_refresh = 0
        self.stale = False
        self.probing = False      # the pending proposal is a probe (not a cut)
        self.blocked = False      # the last cut query was changed by the repair
        # Corner search (see _corner_query) runs without a repair only: corners rarely satisfy one.
        searchable = self.corner_threshold is not None and self.repair is None and self.dim <= CORNER_MAX_DIM \
            and self.model_prior[2] > 0
        self.corners = corners(self.dim) if searchable else None
        self.cornering = False    # corner search is on (see _corner_query)
        self.returning = False    # the search just ended: return to the estimate first
        self.corner_exits = 0
        # The opening utterance (see _propose): only where the central model competes with the vertex model.
        self.opens_at_middle = self.open_at_middle and self.repair is None and len(self.model_prior) == 4 \
            and self.model_prior[3] > 0
        self.homing = None if self.home_every is None else \
            HomingTest(self.start, np.asarray(self.prior_width), self.home_every)

    # --- beliefs -----------------------------------------------------------------------------

    def _refresh(self) -> Belief:
        """Fresh draws; re-estimate the hypothesis correction unless the episode is too long to replay."""
        replay = self.history.size <= self.max_history
        belief = corrected_belief(self.posterior, self.history.utterances, self.history.spoken,
                                  self.history.factorised, self.draws_per_error, self.rng, replay=replay,
                                  vertices=self.corners)
        if replay:
            self.log_correction = belief.log_correction
        self.since_refresh = 0
        self.stale = False
        return belief

    def _summary(self) -> tuple[np.ndarray, Marginals, np.ndarray, np.ndarray, np.ndarray]:
        weights = corrected_weights(self.posterior, self.log_correction)
        marginals = self.posterior.marginals(weights)
        mean, var = marginals.moments()
        estimate = np.where(marginals.atom0 > 0.5, 0.0, np.where(marginals.atom1 > 0.5, 1.0, mean))
        return weights, marginals, mean, var, estimate

    # --- decisions ---------------------------------------------------------------------------

    def _convergence_bound(self, marginals: Marginals, estimate: np.ndarray) -> float:
        """Upper bound on P(|estimate - t| <= |start - t| / 20) under the factorised marginals.

        ``|e - t| <= |s - t| / 20`` implies ``|e - t| <= |s - e| / 19``, which puts every coordinate of
        ``t`` within ``rho = |s - e| / 19`` of the estimate's.
        """
        rho = np.linalg.norm(self.start - estimate) / (_CONVERGENCE_FACTOR - 1.0)
        return float(np.prod(marginals.interval_mass(estimate - rho, estimate + rho)))

    def _best_probe(self, belief: Belief, estimate: np.ndarray) -> tuple[np.ndarray, float]:
        """The probe most likely to converge among a few candidates, and that probability."""
        targets, w = belief.targets, belief.draw_weights
        radius = np.linalg.norm(targets - self.start, axis=1) / _CONVERGENCE_FACTOR
        mean = w @ targets
        snapped = np.where(w @ (targets == 0.0) > 0.5, 0.0, np.where(w @ (targets == 1.0) > 0.5, 1.0, mean))
        candidates = np.stack([estimate, snapped, targets[np.argmax(w)]])
        if self.repair is not None:
            candidates = np.stack([clip_to_box(c, self.repair) for c in candidates])
        distance = np.linalg.norm(candidates[:, None, :] - targets[None, :, :], axis=2)
        p = (distance <= radius[None, :]).astype(np.float64) @ w
        k = int(np.argmax(p))
        return candidates[k], float(p[k])

    def _spread(self, marginals: Marginals, var: np.ndarray) -> np.ndarray:
        """(dim,) the scale of the shortest move: the posterior sd, or with a babbling prior the smaller
        of the sd and the quartile range's normal-equivalent sd (the prior's thin tail over the whole box
        inflates the sd several-fold; the moves should follow where the mass is)."""
        sd = np.sqrt(var)
        if self.prior_width is None:
            return sd
        quartiles = marginals.quantile(np.array([0.25, 0.75]))
        return np.minimum(sd, (quartiles[:, 1] - quartiles[:, 0]) / 1.349)

    def _cut_query(self, weights: np.ndarray, marginals: Marginals, var: np.ndarray) -> np.ndarray:
        """Move one coordinate across the cut with the largest expected variance reduction.

        With a ``repair``, a move the repair would change (it would move several coordinates and teach the
        factorised posterior nothing) is avoided: shorter moves toward the same cuts are candidates too, and
        the best feasible candidate is taken if it scores at least half the best one; otherwise the best
        move is made anyway (the repair then relocates the point, which opens new feasible moves) — but
        never twice in a row, so that at least every other cut teaches the factorised posterior.
        """
        error = float(weights.sum(axis=0) @ self.posterior.hypotheses.errors)
        step = self.min_step * (1.0 + self.step_gain * error) * self._spread(marginals, var)
        wanted = marginals.quantile(_LEVELS)
        if self.repair is not None:
            here = self.point[:, None]
            wanted = np.concatenate([wanted] + [here + shrink * (wanted - here) for shrink in _SHRINKS], axis=1)
        cuts = reachable_cuts(wanted, self.point, step)
        scores = np.nan_to_num(variance_reduction(marginals, cuts, error), nan=-np.inf)
        order = np.argsort(-scores, axis=None, kind="stable")

        def move(flat: int) -> np.ndarray:
            j, k = divmod(int(flat), cuts.shape[1])
            q = self.point.copy()
            q[j] = 2.0 * cuts[j, k] - self.point[j]
            return q

        if self.repair is None:
            return move(order[0])
        enough = -np.inf if self.blocked else 0.5 * scores.flat[order[0]]
        for flat in order:
            if scores.flat[flat] < enough or not np.isfinite(scores.flat[flat]):
                break
            q = move(flat)
            if np.max(np.abs(clip_to_box(q, self.repair) - q)) <= _FEASIBLE_TOLERANCE:
                return q
        return move(order[0])

    def _corner_query(self, weights: np.ndarray) -> np.ndarray | None:
        """When the vertex model holds more than ``corner_threshold`` of the weight: the corner whose answer
        tells most about which corner the target is (:mod:`~babbler.learners.bisection.vertices`), from
        the exact replay of the episode for every corner; else None."""
        if self.corners is None or self.history.size > self.max_history:
            return None
        # Hysteresis: a few noisy answers must not toggle the search on and off.
        vertex = float(weights[2].sum())
        was_cornering = self.cornering
        if self.cornering:
            level = self.corner_exit * self.corner_threshold
        else:   # once it has left the corners, the vertex model must be likelier to call it back
            level = self.corner_threshold if self.corner_exits == 0 else max(self.corner_threshold, _REENTRY)
        self.cornering = vertex > level + _WEIGHT_TOLERANCE
        if not self.cornering:
            if was_cornering:
                self.returning = True
                self.corner_exits += 1
            return None
        errors = self.posterior.hypotheses.errors
        corner = corner_belief(self.corners, errors, self.posterior.hypotheses.error_prior,
                               self.history.utterances, self.history.spoken)
        query, _ = best_corner_query(self.corners, corner, errors)
        return query

    def _propose(self) -> np.ndarray:
        due = self.stale or self.since_refresh >= self.refresh_every
        belief = self._refresh() if due and self.history.size <= self.max_history else None
        if self.opens_at_middle and self.history.size == 0:
            # Good iff D <= D0 / 2: likely in a central world, impossible in a vertex world (the middle is
            # sqrt(dim) / 2 from every corner, and D0 <= sqrt(dim)); one answer moves weight between the two
            # models that the corner search and the cuts disagree on most, before either has spent a step.
            self.probing = True
            return np.full(self.dim, 0.5)
        weights, marginals, _, var, estimate = self._summary()
        homing = None if self.homing is None else self.homing.propose(estimate)
        if homing is not None:
            self.probing = True
            return homing
        corner = self._corner_query(weights)
        if corner is not None:
            self.probing = True
            return corner
        if self.returning:
            # Back from the corners: cuts from a corner reach only half of each coordinate's range.
            self.returning = False
            self.probing = True
            return estimate
        if self.cuts_since_probe >= 1 and \
                self._convergence_bound(marginals, estimate) >= self.gate * self.probe_threshold:
            if belief is None:
                belief = self._refresh()
                weights, marginals, _, var, estimate = self._summary()
            probe, p = self._best_probe(belief, estimate)
            if p >= self.probe_threshold:
                self.cuts_since_probe = 0
                self.probing = True
                return probe
        self.probing = False
        return self._cut_query(weights, marginals, var)

    def _feedback(self, x: np.ndarray, label: Label) -> None:
        stray = None if self.homing is None else self.homing.observe(label)
        if stray is not None:   # the homing test passed: forget what pushed these controls out
            for j in stray:
                self.posterior.reset(int(j))
                self._observe_babbling_prior(int(j))
            self.stale = True
        moved = np.flatnonzero(np.abs(x - self.point) > 1e-12)
        cut = len(moved) == 1 and label in ("bad", "none")
        if cut:
            j = int(moved[0])
            self.posterior.observe_cut(j, 0.5 * (x[j] + self.point[j]), bool(x[j] > self.point[j]), label)
            self.cuts_since_probe += 1
        elif label is not None:
            self.stale = True
        self.blocked = not self.probing and len(moved) != 1
        self.history.append(x, label, cut)
        self.point = x.copy()
        self.since_refresh += 1

    def _observe_babbling_prior(self, j: int) -> None:
        width = self.prior_width[j]
        self.posterior.observe_prior(j, self.start[j] - width, self.start[j] + width, self.prior_mass)

    def best(self) -> np.ndarray:
        *_, estimate = self._summary()
        return clip_to_box(estimate, self.repair)

    # --- state -------------------------------------------------------------------------------

    def _state(self) -> dict[str, Any]:
        return {"posterior": self.posterior.state_dict(), "history": self.history.state_dict(),
                "rng": self.rng.bit_generator.state, "point": self.point.copy(),
                "log_correction": self.log_correction.copy(), "cuts_since_probe": self.cuts_since_probe,
                "since_refresh": self.since_refresh, "stale": self.stale, "probing": self.probing,
                "blocked": self.blocked, "cornering": self.cornering, "returning": self.returning,
                "corner_exits": self.corner_exits,
                "homing": None if self.homing is None else self.homing.state_dict()}

    def _load_state(self, state: dict[str, Any]) -> None:
        self.posterior.load_state_dict(state["posterior"])
        self.history.load_state_dict(state["history"])
        self.rng.bit_generator.state = state["rng"]
        self.point = np.asarray(state["point"], dtype=np.float64).copy()
        log_correction = np.asarray(state["log_correction"], dtype=np.float64)
        if log_correction.shape != self.log_correction.shape:
            raise ValueError("log_correction state does not match this learner's hypothesis grid")
        self.log_correction = log_correction.copy()
        self.cuts_since_probe = int(state["cuts_since_probe"])
        self.since_refresh = int(state["since_refresh"])
        self.stale = bool(state["stale"])
        self.probing = bool(state["probing"])
        self.blocked = bool(state["blocked"])
        # absent from states saved before corner search
        self.cornering = bool(state.get("cornering", False))
        self.returning = bool(state.get("returning", False))
        self.corner_exits = int(state.get("corner_exits", 0))
        if self.homing is not None and state.get("homing") is not None:   # older states: a fresh test cycle
            self.homing.load_state_dict(state["homing"])
