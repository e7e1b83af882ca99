"""The preference learner: the project's default, built to learn from people.

It assumes of its teacher only what a person offers: each label says, more or less reliably,
whether this utterance sounded closer to what they want than the one before. Everything
else — how reliable, what None means, how often Good comes — it learns
(:class:`~.channel.LabelChannel`). Its prior is uniform over the action box: the bounds are the
only thing the action space states, and any other prior (a centre, faces, corners) would be
a guess about where teachers put their targets, which the learner has no right to know.

Each round it utters, among candidates drawn around its posterior (:mod:`.particles`), the one
whose comparison with the previous utterance tells it the most (mutual information between the
label and the target's side, under the learned channel), as in information-directed dueling
(Houlsby et al. 2011, "Bayesian active learning by disagreement"; Gonzalez et al. 2017,
preferential Bayesian optimisation). Candidates are kept within a trust region of the posterior,
so what it says closes in on the target as the posterior shrinks: a listener hears it improve.
The candidates are reflections of the previous utterance through the posterior mean along
directions drawn from the posterior's covariance (an equidistant pair is the most informative
comparison, and the covariance makes the search rotation-invariant, as in CMA-ES), posterior
draws, and the mean itself.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from babbler.learners.base import Label, Learner, Repair, check_flag
from babbler.learners.preference.channel import LABEL_INDEX
from babbler.learners.preference.particles import ComparisonPosterior
from babbler.learners.preference.prior import WindowPrior


# A robot must never settle on a sound its teacher does not reward: when its last SEARCH_AFTER
# utterances all sound the same (within _SAME_SOUND box units of their mean, or twice the teacher's
# tie width as the posterior sees it) and none of the labels since the last Good was a Good, the
# learner searches wider, its least move doubling every SEARCH_AFTER more labels without a Good, up to
# _SEARCH_MAX box units. Rare Goods alone are no reason: under a halving bar (ST-1) they grow rare
# while the learner is closing in, and its moves are then not the same sound.
SEARCH_AFTER = 10
_SEARCH_MAX = 0.25
_SAME_SOUND = 0.01
# A posterior still sure of one unpraised sound after more than RESTART_SEARCHES searches at
# _SEARCH_MAX and RESTART_AFTER labels without a Good, from a teacher whose labels look reliable
# (LabelChannel.looks_reliable), sits on a local optimum of the teacher's sense of distance: a
# listener's formant tracker makes many (where two formants merge it hears the next one in their
# place). The learner then starts its posterior over from the prior, keeping what it learned of the
# teacher (the label channel): the restart strategy of local search (Auger & Hansen 2005,
# IPOP-CMA-ES). From an unreliable teacher (slips, or two teachers' wishes heard in one context) the
# same answers are no such evidence, and it keeps searching where it is.
RESTART_SEARCHES = 3
RESTART_AFTER = 100
# From any teacher, reliable or not: RESTART_AFTER_UNPRAISED labels without a credible Good
# (LabelChannel.praise_is_credible) while the last SEARCH_AFTER utterances are one sound. A noisy
# teacher's slips include Goods, which end every drought before the search grows wide; only a far
# longer wait tells a local optimum from a slow approach under noise.
RESTART_AFTER_UNPRAISED = 600


class PreferenceLearner(Learner):
    """Information-directed comparisons on a particle posterior with a learned label channel.

    Parameters
    ----------
    dim, start, seed, repair
        See :class:`babbler.learners.base.Learner`.
    particles : int, default 800
        Posterior particles (cost per round grows linearly).
    max_comparisons : int, default 400
        Newest comparisons kept.
    candidates : int, default 24
        Reflection candidates per round (as many posterior draws again, plus the mean).
    trust : float, default 1.5
        Candidates stay within ``trust`` posterior spreads of the mean.
    learn_metric : bool, default False
        Fit the teacher's Mahalanobis metric from its comparisons (:mod:`.metric`). Off by
        default: under label noise the fit chases the noise (``docs/decisions/preference-learner.md``).
    tempering : bool, default False
        Temper the likelihood by the SafeBayes learning rate (:data:`.particles.ETAS`).
    prior_width : tuple of ``dim`` floats in (0, 1], optional
        Half-widths of a :class:`~.prior.WindowPrior` around ``start`` (box units). None (the
        default) keeps the uniform prior; a body that babbles near its rest posture gives one
        (:mod:`babbler.brain.babbling`).
    prior_mass : float in (0, 1), default 0.9
        The window's share of the prior (with ``prior_width``).
    """

    name = "preference"

    def __init__(self, dim: int, start: np.ndarray, seed: int, repair: Repair | None = None, *,
                 particles: int = 800, max_comparisons: int = 400, candidates: int = 24,
                 trust: float = 1.5, learn_metric: bool = False, tempering: bool = False,
                 prior_width: tuple[float, ...] | None = None, prior_mass: float = 0.9) -> None:
        super().__init__(dim, start, seed, repair)
        for option, value, low in (("particles", particles, 50), ("max_comparisons", max_comparisons, 10),
                                   ("candidates", candidates, 1)):
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < low:
                raise ValueError(f"{option} must be an integer >= {low}, got {value!r}")
        if not (isinstance(trust, (int, float)) and np.isfinite(trust) and trust > 0):
            raise ValueError(f"trust must be a number > 0, got {trust!r}")
        self.n_particles, self.max_comparisons = int(particles), int(max_comparisons)
        self.n_candidates, self.trust = int(candidates), float(trust)
        self.rng = np.random.default_rng(self.seed)
        self.learn_metric = check_flag("learn_metric", learn_metric)
        self.tempering = check_flag("tempering", tempering)
        self.prior_width = None if prior_width is None else tuple(float(w) for w in np.ravel(prior_width))
        if isinstance(prior_mass, bool) or not (isinstance(prior_mass, (int, float)) and 0.0 < prior_mass < 1.0):
            raise ValueError(f"prior_mass must be a number in (0, 1), got {prior_mass!r}")
        self.prior_mass = float(prior_mass)
        self.posterior = self._new_posterior()
        self.previous = self.start.copy()
        self.drought = 0  # labelled utterances since the last Good
        self.recent = np.zeros((0, self.dim))  # the last SEARCH_AFTER utterances
        self.wide_searches = 0  # rounds searched at _SEARCH_MAX since the last Good or restart
        self.restarts = 0
        self.unpraised = 0  # labelled utterances since the last credible Good
        # What best() says while a restarted search has earned no Good: the posterior's mean before it.
        self.fallback: np.ndarray | None = None

    def _new_posterior(self) -> ComparisonPosterior:
        prior = None if self.prior_width is None else \
            WindowPrior(self.start, np.array(self.prior_width), self.prior_mass)
        posterior = ComparisonPosterior(self.dim, self.n_particles, self.max_comparisons, self.rng, prior)
        posterior.learn_metric, posterior.tempering = self.learn_metric, self.tempering
        return posterior

    def options(self) -> dict[str, Any]:
        return {"particles": self.n_particles, "max_comparisons": self.max_comparisons,
                "candidates": self.n_candidates, "trust": self.trust, "learn_metric": self.learn_metric,
                "tempering": self.tempering, "prior_width": self.prior_width, "prior_mass": self.prior_mass}

    # ----------------------------------------------------------- the round
    def _candidates(self) -> np.ndarray:
        post = self.posterior
        mean = post.mean()
        chol = np.linalg.cholesky(post.covariance() + 1e-12 * np.eye(self.dim))
        directions = self.rng.standard_normal((self.n_candidates, self.dim)) @ chol.T
        directions /= np.maximum(np.linalg.norm(directions, axis=1, keepdims=True), 1e-300)
        lever = (self.previous - mean) @ directions.T
        reflections = self.previous - 2.0 * lever[:, None] * directions
        draws = post.points[self.rng.choice(len(post.points), size=self.n_candidates, p=post.weights)]
        # Never narrower than twice the teacher's tie width as the posterior sees it: a smaller
        # move would be "about the same" to the teacher whatever the target, and tell nothing.
        radius = max(self.trust * post.spread(), 2.0 * post.tie_width())
        offsets = np.vstack([reflections, draws]) - mean
        norms = np.linalg.norm(offsets, axis=1, keepdims=True)
        near = mean + offsets * np.minimum(1.0, radius / np.maximum(norms, 1e-300))
        candidates = np.vstack([near, mean])
        return np.clip(candidates, 0.0, 1.0)

    def _one_sound(self) -> float:
        """The "same sound" size if the last :data:`SEARCH_AFTER` utterances all lie within it of their
        mean (box units: 0.01, or twice the posterior's tie width), else 0."""
        if len(self.recent) < SEARCH_AFTER:
            return 0.0
        same = max(_SAME_SOUND, 2.0 * self.posterior.tie_width())
        return same if np.max(np.linalg.norm(self.recent - self.recent.mean(axis=0), axis=1)) < same else 0.0

    def search_radius(self) -> float:
        """The least move (box units) from the previous utterance when the learner is stuck on one
        unrewarded sound (see :data:`SEARCH_AFTER`); 0 otherwise."""
        if self.drought < SEARCH_AFTER:
            return 0.0
        same = self._one_sound()
        if same == 0.0:
            return 0.0
        return float(min(_SEARCH_MAX, 2.0 * same * 2.0 ** ((self.drought - SEARCH_AFTER) / SEARCH_AFTER)))

    def _pushed_out(self, candidates: np.ndarray, radius: float) -> np.ndarray:
        """``candidates`` moved away from the previous utterance to at least ``radius`` (box units)."""
        offsets = candidates - self.previous
        norms = np.linalg.norm(offsets, axis=1, keepdims=True)
        still = norms[:, 0] < 1e-12
        offsets[still] = self.rng.standard_normal((int(still.sum()), self.dim))
        norms = np.linalg.norm(offsets, axis=1, keepdims=True)
        return np.clip(self.previous + offsets * np.maximum(1.0, radius / norms), 0.0, 1.0)

    def _stuck_for_good(self, radius: float) -> bool:
        """Whether to restart (:data:`RESTART_SEARCHES`, :data:`RESTART_AFTER_UNPRAISED`), given this round's
        search radius."""
        if radius >= _SEARCH_MAX and self.wide_searches > RESTART_SEARCHES and self.drought >= RESTART_AFTER \
                and self.posterior.channel.looks_reliable():
            return True
        return self.unpraised >= RESTART_AFTER_UNPRAISED and self._one_sound() > 0.0

    def _restart(self) -> None:
        """Start the posterior over from the prior, keeping the learned label channel (see :data:`RESTART_SEARCHES`)."""
        self.fallback = self.best()
        channel = self.posterior.channel
        self.posterior = self._new_posterior()
        self.posterior.channel = channel
        self.drought = self.wide_searches = self.unpraised = 0
        self.restarts += 1

    def _propose(self) -> np.ndarray:
        radius = self.search_radius()
        if radius >= _SEARCH_MAX:
            self.wide_searches += 1
        if self._stuck_for_good(radius):
            self._restart()
            radius = 0.0
        if radius > 0.0:
            # The posterior is sure of a point the teacher does not praise: let it spread as far as
            # the comparisons allow before choosing, so the choice can be informative again.
            self.posterior.widen(radius)
        candidates = self._candidates()
        if radius > 0.0:
            candidates = self._pushed_out(candidates, radius)
        if self.repair is not None:
            candidates = np.array([np.clip(self.repair(c), 0.0, 1.0) for c in candidates])
        shares, distance = self.posterior.candidate_outlook(candidates, self.previous)
        info = self.posterior.channel.information(shares)
        # A sound compared with itself tells nothing, and a person hearing it again and again would
        # think the robot stuck: never the previous utterance again.
        info[np.all(np.abs(candidates - self.previous) < 1e-9, axis=1)] = -np.inf
        # Most informative first; among near-equals (within 0.01 bit) the one that sounds closest.
        near_best = info >= info.max() - 0.01
        return candidates[np.flatnonzero(near_best)[np.argmin(distance[near_best])]]

    def _feedback(self, x: np.ndarray, label: Label) -> None:
        if label is not None:
            self.posterior.add(self.previous, x, LABEL_INDEX[label])
            if label == "good":
                self.drought, self.wide_searches, self.fallback = 0, 0, None
            else:
                self.drought += 1
            credible = label == "good" and self.posterior.channel.praise_is_credible()
            self.unpraised = 0 if credible else self.unpraised + 1
        self.previous = x
        self.recent = np.vstack([self.recent, x[None]])[-SEARCH_AFTER:]

    def best(self) -> np.ndarray:
        if self.fallback is not None:
            return self.fallback.copy()
        mean = self.posterior.mean()
        return np.clip(self.repair(mean), 0.0, 1.0) if self.repair is not None else np.clip(mean, 0.0, 1.0)

    # ----------------------------------------------------------- persistence
    def _state(self) -> dict[str, Any]:
        return {"rng": self.rng.bit_generator.state, "previous": self.previous.copy(),
                "posterior": self.posterior.state_dict(), "drought": self.drought, "recent": self.recent.copy(),
                "wide_searches": self.wide_searches, "restarts": self.restarts, "unpraised": self.unpraised,
                "fallback": None if self.fallback is None else self.fallback.copy()}

    def _load_state(self, state: dict[str, Any]) -> None:
        self.rng.bit_generator.state = state["rng"]
        self.previous = self._saved_point(state["previous"], "previous utterance")
        self.posterior.load_state_dict(state["posterior"])
        # States saved before the search rule had neither.
        self.drought = int(state.get("drought", 0))
        self.recent = np.asarray(state.get("recent", np.zeros((0, self.dim))), dtype=np.float64).reshape(-1, self.dim)
        # ... and states saved before restarts, none of these.
        self.wide_searches = int(state.get("wide_searches", 0))
        self.restarts = int(state.get("restarts", 0))
        self.unpraised = int(state.get("unpraised", 0))
        fallback = state.get("fallback")
        self.fallback = None if fallback is None else self._saved_point(fallback, "fallback")
