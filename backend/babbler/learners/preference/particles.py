"""A particle posterior over where the teacher's wanted point lies, from pairwise comparisons.

Each labelled utterance ``x`` heard after ``p`` is a comparison. For a candidate target ``t``
it falls in one of three bins by ``delta = |t - p| - |t - x|``: "closer" (``delta > tau``),
"about the same" (``|delta| <= tau``) or "farther" (``delta < -tau``), where ``tau`` is the
teacher's just-noticeable difference, unknown and inferred with ``t``. The learned
:class:`~.channel.LabelChannel` says how likely each label is in each bin, so the posterior over
``(t, tau)`` is the prior times

    L(t, tau) = prod_k C[bin_k(t, tau), label_k]

The prior is uniform over the box for ``t`` (its bounds are all the learner knows), or a
:class:`~.prior.WindowPrior` its owner gives, and log-uniform over :data:`TAU_RANGE` for ``tau``. It is held as ``n`` weighted particles; when
their effective sample size falls below half they are resampled and moved by a few random-walk
Metropolis sweeps on the exact ``L`` (resample-move, Gilks & Berzuini 2001, JRSS B 63), the
proposal's covariance taken from the particles themselves. Weights are importance ratios
``L_now / L_then`` against the likelihood each particle was drawn under, so refitting the
channel or forgetting an old comparison reweights exactly instead of starting over.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from babbler.learners.preference.channel import BINS, LabelChannel
from babbler.learners.preference.metric import fit_metric, whitening
from babbler.learners.preference.prior import WindowPrior

_MCMC_SWEEPS = 3
# Learning rates (likelihood powers) the posterior may take, and the discount of their scores.
# A teacher is never exactly the model (a person's metric, rule and slips are not the learner's),
# and a misspecified posterior tempered by eta = 1 grows confident in the wrong place; SafeBayes
# (Grunwald & van Ommen 2017, Bayesian Analysis 12) picks the eta whose posterior has predicted the
# labels best so far.
ETAS = (1.0, 0.7, 0.5, 0.35, 0.25)
_SCORE_DISCOUNT = 0.99
_ETA_MARGIN = 3.0
_METRIC_EVERY = 5          # comparisons between refits of the teacher's metric
_METRIC_STRENGTH = 0.05    # penalty towards the identity per comparison used (see metric.fit_metric)
_METRIC_START = 2          # comparisons per dimension before the metric is fitted at all
_METRIC_EVIDENCE = 2.0     # nats of evidence a new metric must gain to replace the old one
_TARGET_ACCEPT = 0.25
_STEP_RANGE = (0.05, 3.0)         # the Metropolis step, in posterior standard deviations
_COVARIANCE_FLOOR = 1e-6          # box units squared (a standard deviation of 0.001)
_LONG_JUMPS, _LONG_JUMP_SCALE = 0.1, 5.0
TAU_RANGE = (1e-3, 0.3)  # box units: from finer than any probe to a third of the box's side
_LOG_TAU = (float(np.log(TAU_RANGE[0])), float(np.log(TAU_RANGE[1])))


class ComparisonPosterior:
    """Weighted particles over the target in ``[0, 1]^dim`` (and the tie width) and the comparisons behind them.

    Parameters
    ----------
    dim : int
        Dimension of the box.
    particles : int
        Number of particles ``n``.
    max_comparisons : int
        Comparisons kept (the newest); older ones are forgotten, which also lets a slowly
        drifting teacher be followed.
    rng : numpy.random.Generator
        Drives resampling and the Metropolis moves.
    prior : WindowPrior or None
        The target's prior; None is uniform over the box.

    Attributes
    ----------
    points : ndarray, shape (n, dim)
        Target hypotheses.
    log_tau : ndarray, shape (n,)
        Each particle's log tie width.
    weights : ndarray, shape (n,)
        Normalised importance weights.
    """

    def __init__(self, dim: int, particles: int, max_comparisons: int, rng: np.random.Generator,
                 prior: WindowPrior | None = None) -> None:
        n = int(particles)
        self.dim = int(dim)
        self.max_comparisons = int(max_comparisons)
        self.rng = rng
        self.prior = prior
        self.channel = LabelChannel()
        self.points = rng.random((n, self.dim)) if prior is None else prior.sample(n, rng)
        self.log_tau = rng.uniform(*_LOG_TAU, n)
        self.base = np.zeros(n)                      # log L each particle was drawn under
        # Each comparison's p and x, as rows of ``utterances``: one utterance is usually the x of one
        # comparison and the p of the next, so distances to it are computed once, not twice.
        self.utterances = np.zeros((0, self.dim))
        self.earlier = np.zeros(0, dtype=np.intp)    # (k,) row of p
        self.later = np.zeros(0, dtype=np.intp)      # (k,) row of x
        self.labels = np.zeros(0, dtype=np.int64)    # (k,) channel columns
        self.bins = np.zeros((n, 0), dtype=np.int8)  # (n, k): each comparison's bin for each particle
        # (n, bin, label): how many kept comparisons of each particle fall in each (bin, label) cell,
        # so that log L is 9 products per particle, not k look-ups, whenever the channel is refitted.
        self.counts = np.zeros((n, BINS, BINS))
        self.step_scale = 2.38 / np.sqrt(self.dim + 1)
        self.learn_metric = True
        self.tempering = True
        self.whiten = np.eye(self.dim)               # W: the teacher's distance is |W (a - b)|
        self.added = 0
        self.eta = 1.0
        self.scores = np.zeros(len(ETAS))           # discounted prequential log score per learning rate
        self.loglik = np.zeros(n)
        self.weights = np.full(n, 1.0 / n)

    # ------------------------------------------------------------ summaries
    def mean(self) -> np.ndarray:
        """(dim,) posterior mean of the target."""
        return self.weights @ self.points

    def spread(self) -> float:
        """Posterior RMS distance of the target from the mean (box units)."""
        centred = self.points - self.mean()
        return float(np.sqrt(self.weights @ np.einsum("ij,ij->i", centred, centred)))

    def covariance(self) -> np.ndarray:
        """(dim, dim) weighted covariance of the target particles."""
        return _covariance(self.points, self.weights)

    def tie_width(self) -> float:
        """Posterior geometric mean of the teacher's tie width (box units)."""
        return float(np.exp(self.weights @ self.log_tau))

    def ess(self) -> float:
        """Effective sample size of the weights."""
        return float(1.0 / np.sum(self.weights ** 2))

    def candidate_outlook(self, candidates: np.ndarray, previous: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For candidates (m, dim) heard after ``previous`` (dim,): the posterior probability of each
        bin, (m, 3), and the posterior mean distance from the target (learned metric), (m,)."""
        distances = self._distances(self.points, candidates)                         # (n, m)
        bins = _bins(self._distances(self.points, previous[None]) - distances, self.log_tau)
        shares = np.stack([(bins == b).T.astype(np.float64) @ self.weights for b in range(BINS)], axis=1)
        return shares, self.weights @ distances

    # ------------------------------------------------------------- learning
    def add(self, previous: np.ndarray, current: np.ndarray, label: int) -> None:
        """Add the comparison of ``current`` (dim,) heard after ``previous`` (dim,), labelled ``label``."""
        self._append_comparison(previous, current)
        column = _bins(self._distances(self.points, previous[None]) - self._distances(self.points, current[None]),
                       self.log_tau)
        self._score_learning_rates(column[:, 0], int(label))
        rows = np.arange(len(self.points))
        if len(self.labels) == self.max_comparisons:  # the oldest comparison is forgotten
            self.counts[rows, self.bins[:, 0], self.labels[0]] -= 1.0
            self.bins, self.labels = self.bins[:, 1:], self.labels[1:]
        self.counts[rows, column[:, 0], int(label)] += 1.0
        self.labels = np.append(self.labels, int(label))
        self.bins = np.hstack([self.bins, column])
        self.added += 1
        if (self.learn_metric and self.added % _METRIC_EVERY == 0 and len(self.labels) >= _METRIC_START * self.dim
                and self.channel.looks_reliable()):
            self._refit_metric()
        self._refit()
        if self.ess() < 0.5 * len(self.points):
            self._resample_move()

    def _score_learning_rates(self, bins: np.ndarray, label: int) -> None:
        """Score each learning rate by how well its posterior predicted ``label`` (bins (n,)), then take the best."""
        if not self.tempering:
            return  # the scores only choose eta
        likelihood = self.channel.table[bins, label]
        predicted = np.array([self._weights(self.loglik, eta) @ likelihood for eta in ETAS])
        self.scores = _SCORE_DISCOUNT * self.scores + np.log(np.maximum(predicted, 1e-300))
        # The largest learning rate that predicted within _ETA_MARGIN nats of the best: full
        # Bayes unless the evidence against it is clear.
        self.eta = ETAS[int(np.flatnonzero(self.scores >= self.scores.max() - _ETA_MARGIN)[0])]

    def _refit(self) -> None:
        """One EM round for the channel (Dawid & Skene 1979), then the particles' weights under it."""
        self._reweight()
        shares = np.stack([self.weights @ (self.bins == b) for b in range(BINS)], axis=1)  # (k, 3)
        self.channel.fit(self.labels, shares)
        self._reweight()

    def _loglik(self, counts: np.ndarray) -> np.ndarray:
        """(n,) log L of particles whose (bin, label) counts (n, 3, 3) are given, under the current channel."""
        return counts.reshape(len(counts), -1) @ np.log(self.channel.table).ravel()

    def _counts(self, bins: np.ndarray) -> np.ndarray:
        """(n, 3, 3) (bin, label) counts of particles whose bins (n, k) of the kept comparisons are given."""
        return _label_counts(bins, self.labels)

    def _weights(self, loglik: np.ndarray, eta: float | None = None) -> np.ndarray:
        logw = (self.eta if eta is None else eta) * loglik - self.base
        weights = np.exp(logw - logw.max())
        return weights / weights.sum()

    def _reweight(self) -> None:
        self.loglik = self._loglik(self.counts)
        self.weights = self._weights(self.loglik)

    def _distances(self, points: np.ndarray, others: np.ndarray) -> np.ndarray:
        """(n, m) distances in the learned metric between points (n, dim) and others (m, dim)."""
        return _distances(points @ self.whiten.T, others @ self.whiten.T)

    def _bins_of(self, points: np.ndarray, log_tau: np.ndarray) -> np.ndarray:
        """(n, k) bins of every kept comparison for points (n, dim) with log tie widths (n,)."""
        # Utterance-major (u, n), so the two look-ups gather whole rows, not scattered columns; C order
        # as add() leaves it, since sums over another layout round differently and a restore continues exactly.
        distances = self._distances(self.utterances, points)
        deltas = distances[self.earlier] - distances[self.later]
        return np.ascontiguousarray(_bins(deltas.T, log_tau))

    @property
    def previous(self) -> np.ndarray:
        """(k, dim) the earlier utterance of each comparison kept."""
        return self.utterances[self.earlier]

    @property
    def current(self) -> np.ndarray:
        """(k, dim) the later utterance of each comparison kept."""
        return self.utterances[self.later]

    def _append_comparison(self, previous: np.ndarray, current: np.ndarray) -> None:
        rows = [self.utterances]
        if not (len(self.utterances) and np.array_equal(self.utterances[-1], previous)):
            rows.append(previous[None])
        rows.append(current[None])
        self.utterances = np.vstack(rows)
        self.earlier = np.append(self.earlier, len(self.utterances) - 2)
        self.later = np.append(self.later, len(self.utterances) - 1)
        if len(self.earlier) > self.max_comparisons:
            self.earlier, self.later = self.earlier[1:], self.later[1:]
            first = int(self.earlier[0])
            self.utterances = self.utterances[first:]
            self.earlier, self.later = self.earlier - first, self.later - first

    def _refit_metric(self) -> None:
        """Refit the teacher's metric at the posterior mean (metric.fit_metric) and re-bin every particle."""
        odds = np.log(self.channel.table[0] / self.channel.table[2])       # per label column
        signs = np.where(odds > np.log(2.0), 1, np.where(odds < -np.log(2.0), -1, 0))[self.labels]
        metric = fit_metric(self.mean(), self.previous, self.current, signs,
                            _METRIC_STRENGTH * np.count_nonzero(signs) + 1.0)
        # Keep it only if the data find it more likely (an importance estimate of the evidence
        # ratio over the whole posterior, not just at the mean the metric was fitted at).
        old = self.whiten, self.bins, self.counts
        self.whiten = whitening(metric)
        self.bins = self._bins_of(self.points, self.log_tau)
        self.counts = self._counts(self.bins)
        gain = self._loglik(self.counts) - self._loglik(old[2])
        weights = self._weights(self._loglik(old[2]))
        if np.log(weights @ np.exp(gain - gain.max())) + gain.max() <= _METRIC_EVIDENCE:
            self.whiten, self.bins, self.counts = old

    def widen(self, radius: float) -> None:
        """If the target's spread is below ``radius`` (box units), resample-move with proposals at least that
        wide, so the particles spread wherever the comparisons do not rule them out."""
        if self.spread() < radius:
            self._resample_move(floor=radius ** 2 / self.dim)

    def _resample_move(self, floor: float = 0.0) -> None:
        n = len(self.points)
        positions = (self.rng.random() + np.arange(n)) / n
        picks = np.minimum(np.searchsorted(np.cumsum(self.weights), positions), n - 1)
        joint = np.column_stack([self.points, self.log_tau])
        # The floor keeps a cloud that has shrunk onto one point able to move again when the
        # answers say it is wrong; without it the proposals (and then the utterances) froze.
        chol = np.linalg.cholesky(_covariance(joint, self.weights)
                                  + max(_COVARIANCE_FLOOR, floor) * np.eye(self.dim + 1))
        joint, bins, counts, loglik = joint[picks], self.bins[picks], self.counts[picks], self.loglik[picks]
        for _ in range(_MCMC_SWEEPS):
            # A few proposals are long jumps, so an over-confident cloud can still find mass it left behind.
            scale = np.where(self.rng.random(n) < _LONG_JUMPS, _LONG_JUMP_SCALE, 1.0) * self.step_scale
            proposal = joint + scale[:, None] * (self.rng.standard_normal((n, self.dim + 1)) @ chol.T)
            inside = (np.all((proposal[:, :-1] >= 0.0) & (proposal[:, :-1] <= 1.0), axis=1)
                      & (proposal[:, -1] >= _LOG_TAU[0]) & (proposal[:, -1] <= _LOG_TAU[1]))
            new_bins = self._bins_of(proposal[:, :-1], proposal[:, -1])
            new_counts = self._counts(new_bins)
            new_loglik = self._loglik(new_counts)
            log_ratio = self.eta * (new_loglik - loglik)
            if self.prior is not None:
                clipped = np.clip(proposal[:, :-1], 0.0, 1.0)  # outside the box is refused by `inside` anyway
                log_ratio = log_ratio + self.prior.log_density(clipped) - self.prior.log_density(joint[:, :-1])
            accept = inside & (np.log(self.rng.random(n)) < log_ratio)
            joint[accept], bins[accept], loglik[accept] = proposal[accept], new_bins[accept], new_loglik[accept]
            counts[accept] = new_counts[accept]
            # Robbins-Monro nudge of the step towards the acceptance rate that mixes best.
            self.step_scale = float(np.clip(self.step_scale * np.exp(0.5 * (accept.mean() - _TARGET_ACCEPT)),
                                            *_STEP_RANGE))
        self.points, self.log_tau = joint[:, :-1].copy(), joint[:, -1].copy()
        self.bins, self.counts, self.loglik, self.base = bins, counts, loglik, self.eta * loglik
        self.weights = np.full(n, 1.0 / n)

    # ---------------------------------------------------------- persistence
    def state_dict(self) -> dict[str, Any]:
        """Plain values (arrays included) that :meth:`load_state_dict` restores exactly."""
        return {
            "points": self.points.copy(), "log_tau": self.log_tau.copy(), "base": self.base.copy(),
            "utterances": self.utterances.copy(), "earlier": self.earlier.copy(), "later": self.later.copy(),
            "labels": self.labels.copy(),
            "table": self.channel.table.copy(), "step_scale": self.step_scale, "whiten": self.whiten.copy(),
            "added": self.added, "eta": self.eta, "scores": self.scores.copy(),
            "loglik": self.loglik.copy(), "weights": self.weights.copy(),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict` (the RNG is restored by the owner)."""
        self.points = np.asarray(state["points"], dtype=np.float64)
        self.log_tau = np.asarray(state["log_tau"], dtype=np.float64)
        self.base = np.asarray(state["base"], dtype=np.float64)
        n = len(self.points)
        if self.points.shape != (n, self.dim) or self.log_tau.shape != (n,) or self.base.shape != (n,):
            raise ValueError(f"the saved posterior's particles do not match its dimension {self.dim}")
        self.utterances = np.asarray(state["utterances"], dtype=np.float64).reshape(-1, self.dim)
        self.earlier = np.asarray(state["earlier"], dtype=np.intp)
        self.later = np.asarray(state["later"], dtype=np.intp)
        self.labels = np.asarray(state["labels"], dtype=np.int64)
        self.channel.table = np.asarray(state["table"], dtype=np.float64)
        self.step_scale = float(state["step_scale"])
        self.whiten = np.asarray(state["whiten"], dtype=np.float64).reshape(self.dim, self.dim)
        self.added = int(state["added"])
        self.eta = float(state["eta"])
        self.scores = np.asarray(state["scores"], dtype=np.float64)
        self.bins = self._bins_of(self.points, self.log_tau)
        self.counts = self._counts(self.bins)
        self._reweight()
        if "weights" in state:  # recomputing them may differ in the last bit; a restore continues exactly
            self.loglik = np.asarray(state["loglik"], dtype=np.float64)
            self.weights = np.asarray(state["weights"], dtype=np.float64)


def _distances(points: np.ndarray, others: np.ndarray) -> np.ndarray:
    """(n, m) Euclidean distances between ``points`` (n, dim) and ``others`` (m, dim)."""
    # In place: at (800, 400) every temporary costs as much as the product itself.
    distances = points @ others.T
    distances *= -2.0
    distances += np.einsum("ij,ij->i", points, points)[:, None]
    distances += np.einsum("ij,ij->i", others, others)[None, :]
    np.maximum(distances, 0.0, out=distances)
    return np.sqrt(distances, out=distances)


def _bins(deltas: np.ndarray, log_tau: np.ndarray) -> np.ndarray:
    """(n, k) int8 bin index: 0 closer, 1 about the same, 2 farther, for deltas (n, k) and log tie widths (n,)."""
    tau = np.exp(log_tau)[:, None]
    return (deltas < tau).astype(np.int8) + (deltas < -tau)


def _label_counts(bins: np.ndarray, labels: np.ndarray) -> np.ndarray:
    """(n, 3, 3) counts of each (bin, label) pair over the k comparisons, for bins (n, k) and labels (k,)."""
    # float32 sums of 0/1 are exact far beyond any kept window (2**24), at half the memory traffic.
    one_hot = np.eye(BINS, dtype=np.float32)[labels]                          # (k, 3)
    return np.stack([(bins == b).astype(np.float32) @ one_hot for b in range(BINS)], axis=1).astype(np.float64)


def _covariance(points: np.ndarray, weights: np.ndarray) -> np.ndarray:
    centred = points - weights @ points
    return (centred * weights[:, None]).T @ centred
