"""HCGS — High-dimensional Conjugate Gradient Search (Joshi 2003, §5.2).

The learner orchestrates five small pieces, each in its own module:

- :mod:`~babbler.learners.micro_clusters` — amnesic VQ of the actions taken into at most
  ``clusters`` micro-clusters (§5.2.1, eqs. 5.6–5.7), each carrying a Q value;
- :mod:`~babbler.learners.dski` — the Q surface interpolated over the nearest micro-clusters
  (§5.2.2, eqs. 5.8–5.10);
- :mod:`~babbler.learners.conjugate_gradient` — Polak–Ribière CG with the modified secant line
  search (§5.2.3–5.2.4) on −Q, i.e. on the learner's model, never on the teacher;
- Q-learning with the prototype updating queue (§5.2.5, eqs. 2.1 and 5.19) — :func:`q_update`;
- :mod:`~babbler.learners.boltzmann` — the Boltzmann choice (eq. 2.2) between CG exploitation
  and a random action in the exploration region (§5.2.6).

One round: ``propose`` draws exploit-or-explore; ``feedback`` quantises the uttered action into
its micro-cluster, updates the Q values along the queue, and runs the reorganisation rule:
``"none"`` (§5.2.1–5.2.6 alone), ``"thesis"`` (§5.2.7's first approach, on a clock) or
``"fixed"`` (the default: a trust region that follows the CG result and halves on each Good,
with the micro-clusters recycled). Why the fix, its ablations, and the choices where the thesis
is silent: ``docs/decisions/hcgs-reorganisation.md``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from babbler.learners.abilities import CrossContextQueue
from babbler.learners._rng import load_rng_state, make_rng, rng_state
from babbler.learners.base import Label, Learner, Repair, check_flag
from babbler.learners.boltzmann import boltzmann_choice
from babbler.learners.conjugate_gradient import polak_ribiere
from babbler.learners.dski import dski_value_gradient, dski_weights
from babbler.learners.micro_clusters import MicroClusters

__all__ = ["HCGS", "q_update"]

_REORGANISE = ("none", "thesis", "fixed")
_FOLLOW = ("exploit", "best", "none")
_MIN_RADIUS = 1e-9  # floor of the "fixed" region's half-width (spurious Goods could halve it to 0)


def q_update(q: np.ndarray, queue: list[int], reward: float, alpha: float, gamma: float) -> None:
    """Q-learning over the prototype updating queue, in place (§5.2.5).

    ``queue`` lists micro-cluster indices, most recent first. The most recent gets
    eq. 2.1 with ``max_A Q`` taken over all of ``q`` (the context is its own successor)::

        Q[j0] ← (1 − α) Q[j0] + α (r + γ max Q)

    and each older entry eq. 5.19 with the freshly updated value of the entry before it::

        Q[jk] ← (1 − α) Q[jk] + α γ Q[j(k−1)]
    """
    if not queue:
        return
    first = queue[0]
    q[first] = (1.0 - alpha) * q[first] + alpha * (reward + gamma * float(q.max()))  # eq. 2.1
    previous = q[first]
    for index in queue[1:]:
        q[index] = (1.0 - alpha) * q[index] + alpha * (gamma * previous)  # eq. 5.19
        previous = q[index]


def _number(name: str, value: Any, low: float, high: float = math.inf, *, integer: bool = False,
            open_low: bool = False, open_high: bool = False) -> Any:
    """Validate one option: a finite number (or integer) in the interval; returns it as float (int)."""
    ok = isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)) if integer else \
        isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))
    number = float(value) if ok else math.nan
    if (not ok or not math.isfinite(number) or number < low or number > high or (open_low and number == low)
            or (open_high and number == high)):
        kind = "an integer" if integer else "a number"
        raise ValueError(f"{name} must be {kind} in {'(' if open_low else '['}{low}, {high}{')' if open_high else ']'}, "
                         f"got {value!r}")
    return int(value) if integer else number


class HCGS(Learner, CrossContextQueue):
    """High-dimensional Conjugate Gradient Search (Joshi 2003, §5.2), an ask/tell :class:`Learner`.

    Parameters
    ----------
    dim, start, seed, repair : see :class:`~babbler.learners.base.Learner`
    clusters, neighbours : int >= 1, default 30, 15
        Micro-clusters per context, and how many the DSKI interpolation uses (thesis §5.2.1).
    kernel_factor : float > 0, default 0.5
        DSKI kernel variance factor (eq. 5.9).
    threshold : float > 0 or None, default 0.1·√dim
        Distance above which a new action opens a micro-cluster while the list is not full.
    n1, n2, m : amnesic parameters (eq. 5.6), default 20, 2000, 1000
    alpha, gamma : Q-learning rate and discount, default 0.1, 0.9
    queue : int >= 1, default 3
        Length of the prototype updating queue (eq. 5.19).
    rewards : (3,) floats, default (1, 0, -1)
        Q reward for Good, None, Bad.
    temperature : float > 0, default 0.2
        Boltzmann temperature θ0 (decays with maturity).
    min_clusters, cg_iterations, line_iterations : int >= 1, default 3, 3, 3
        Explore until this many micro-clusters; conjugate-gradient and line-search iterations.
    reorganise : "none" | "thesis" | "fixed", default "fixed"
        Micro-cluster reorganisation (``docs/decisions/hcgs-reorganisation.md``); under "thesis"
        every ``reorganise_every`` (1000) steps, the exploration box shrinking by ``shrink`` (0.75).
    radius0, follow, recycle, bad_threshold
        "fixed" only: the region's initial half-width (0.2); what its centre follows between
        Goods ("exploit", "best" or "none"); whether a far action re-seeds the stalest
        micro-cluster of a full list (True); Bads since the last Good after which the region
        returns to the last Good action with its width doubled (None: never).

    Attributes
    ----------
    micro : MicroClusters
        The micro-clusters (:class:`~babbler.learners.micro_clusters.MicroClusters`).
    lo, hi : (dim,) float arrays
        Corners of the exploration region, in box units.
    radius : float
        Half-width ρ of the "fixed" region, in box units.
    reorganisations, exploits : int
        Reorganisations (levels) so far; CG exploitations so far.
    """

    name = "hcgs"

    def __init__(self, dim: int, start: np.ndarray, seed: int, repair: Repair | None = None, *,
                 clusters: int = 30, neighbours: int = 15, kernel_factor: float = 0.5,
                 threshold: float | None = None, n1: float = 20.0, n2: float = 2000.0, m: float = 1000.0,
                 alpha: float = 0.1, gamma: float = 0.9, queue: int = 3,
                 rewards: tuple[float, float, float] | list[float] = (1.0, 0.0, -1.0),
                 temperature: float = 0.2, min_clusters: int = 3, cg_iterations: int = 3,
                 line_iterations: int = 3, reorganise: str = "fixed", reorganise_every: int = 1000,
                 shrink: float = 0.75, radius0: float = 0.2, follow: str = "exploit", recycle: bool = True,
                 bad_threshold: int | None = None) -> None:
        super().__init__(dim, start, seed, repair)
        self.clusters = _number("clusters", clusters, 1, integer=True)
        self.neighbours = _number("neighbours", neighbours, 1, integer=True)
        self.kernel_factor = _number("kernel_factor", kernel_factor, 0.0, open_low=True)
        self.threshold = _number("threshold", 0.1 * math.sqrt(self.dim) if threshold is None else threshold, 0.0,
                                 open_low=True)
        self.n1 = _number("n1", n1, 0.0)
        self.n2 = _number("n2", n2, self.n1, open_low=True)
        self.m = _number("m", m, 0.0, open_low=True)
        self.alpha = _number("alpha", alpha, 0.0, 1.0, open_low=True)
        self.gamma = _number("gamma", gamma, 0.0, 1.0, open_high=True)
        self.queue = _number("queue", queue, 1, integer=True)
        values = [float(v) for v in rewards]
        if len(values) != 3 or not all(math.isfinite(v) for v in values):
            raise ValueError(f"rewards must be three finite numbers (good, none, bad), got {rewards!r}")
        self.rewards = {"good": values[0], "none": values[1], "bad": values[2]}
        self.temperature = _number("temperature", temperature, 0.0, open_low=True)
        self.min_clusters = _number("min_clusters", min_clusters, 1, integer=True)
        self.cg_iterations = _number("cg_iterations", cg_iterations, 1, integer=True)
        self.line_iterations = _number("line_iterations", line_iterations, 1, integer=True)
        if reorganise not in _REORGANISE:
            raise ValueError(f"reorganise must be one of {_REORGANISE}, got {reorganise!r}")
        self.reorganise = reorganise
        self.reorganise_every = _number("reorganise_every", reorganise_every, 1, integer=True)
        self.shrink = _number("shrink", shrink, 0.0, 1.0, open_low=True, open_high=True)
        self.radius0 = _number("radius0", radius0, 0.0, 0.5, open_low=True)
        if follow not in _FOLLOW:
            raise ValueError(f"follow must be one of {_FOLLOW}, got {follow!r}")
        self.follow = follow
        self.recycle = check_flag("recycle", recycle)
        self.bad_threshold = None if bad_threshold is None else _number("bad_threshold", bad_threshold, 1,
                                                                        integer=True)

        self._rng = make_rng(self.seed)
        self.micro = MicroClusters(self.dim, self.clusters, self.threshold, self.n1, self.n2, self.m)
        self.lo = np.zeros(self.dim)  # the exploration region ("search space" of §5.2.7)
        self.hi = np.ones(self.dim)
        self.centre = np.full(self.dim, 0.5)
        self.radius = 0.5
        self.anchor = self.start.copy()  # the last Good action (the start before any Good)
        if self.reorganise == "fixed":
            self._set_region(self.start, self.radius0)
        self._queue: list[int] = []
        self._last_index: int | None = None  # the micro-cluster of the last uttered action
        self.since_reorganise = 0
        self.bads = 0
        self.reorganisations = 0
        self.exploits = 0
        self._last_exploit = False
        self._version = 0  # bumped whenever the model changes (invalidates the best() cache)
        self._best_cache: tuple[int, np.ndarray] | None = None
        self._points = self.micro.centres
        self._values = self.micro.q

    # -- the model ---------------------------------------------------------------------------
    def _objective(self, x: np.ndarray) -> tuple[float, np.ndarray]:
        """−Q interpolated by DSKI (eqs. 5.8–5.10) and its gradient: the CG objective."""
        g, grad = dski_value_gradient(x, self._points, self._values, self.neighbours, self.kernel_factor)
        return -g, -grad

    def _exploit(self) -> np.ndarray:
        """CG (§5.2.4) on the DSKI surface of −Q from the best micro-cluster, inside the region."""
        self._points, self._values = self.micro.centres, self.micro.q
        q, counts = self._values, self.micro.counts
        top = np.flatnonzero(q == q.max())
        start = self._points[top[np.argmax(counts[top])]]
        _, _, sigma2 = dski_weights(start, self._points, self.neighbours, self.kernel_factor)
        step = math.sqrt(sigma2) if sigma2 > 0 else self.micro.threshold  # density-based step (§5.2.4)
        if not step > 1e-12:  # every neighbour at one point: no step scale, nothing to search
            return start.copy()
        result = polak_ribiere(self._objective, start, sigma=step, max_iter=self.cg_iterations,
                               line_iter=self.line_iterations, max_step=step, bounds=(self.lo, self.hi))
        return result.x

    def _explore(self) -> np.ndarray:
        """A random action, uniform in the exploration region (``propose`` applies the feasibility repair)."""
        return self._rng.uniform(self.lo, self.hi)

    def exploit_probability(self) -> float:
        """P(exploit) of the Boltzmann choice now (eq. 2.2 over [status, 0]; 0 below ``min_clusters``)."""
        if self.micro.size < self.min_clusters:
            return 0.0
        status, theta = self._boltzmann_inputs()
        return 1.0 / (1.0 + math.exp(-min(status / theta, 700.0)))

    def _boltzmann_inputs(self) -> tuple[float, float]:
        status = float(np.count_nonzero(self.micro.q > 0.0)) / self.clusters
        theta = self.temperature / (1.0 + math.log1p(self.since_reorganise / 40.0))  # maturity, eq. 5.1
        return status, theta

    # -- the ask/tell steps ------------------------------------------------------------------
    def _propose(self) -> np.ndarray:
        exploit = False
        if self.micro.size >= self.min_clusters:
            status, theta = self._boltzmann_inputs()
            exploit = boltzmann_choice(self._rng, np.array([status, 0.0]), theta) == 0  # eq. 2.2
        self._last_exploit = exploit
        if exploit:
            self.exploits += 1
            return self._exploit()
        return self._explore()

    def _feedback(self, x: np.ndarray, label: Label) -> None:
        self._version += 1
        index = self.micro.observe(x, recycle=self.reorganise == "fixed" and self.recycle)  # eqs. 5.6–5.7
        self._last_index = index
        if index in self._queue:
            self._queue.remove(index)
        self._queue.insert(0, index)
        del self._queue[self.queue:]
        if label is not None:
            q_update(self.micro._q[: self.micro.size], self._queue, self.rewards[label], self.alpha,
                     self.gamma)  # eqs. 2.1, 5.19
        self.since_reorganise += 1
        if self.reorganise == "thesis":
            if self.since_reorganise >= self.reorganise_every:
                self._reorganise_thesis()
        elif self.reorganise == "fixed":
            self._fixed_rule(x, label)

    # -- §5.2.7 reorganisations --------------------------------------------------------------
    def _reorganise_thesis(self) -> None:
        """§5.2.7, first approach: pull towards the visit-weighted mean, shrink the box, re-initialise."""
        micro = self.micro
        counts = micro.counts.astype(np.float64)
        mean = counts @ micro.centres / counts.sum()
        pull = 1.0 - counts / counts.max()
        micro._centres[: micro.size] += pull[:, None] * (mean - micro.centres)
        half = self.shrink * (self.hi - self.lo) / 2.0
        self.lo = np.clip(mean - half, 0.0, 1.0)
        self.hi = np.clip(mean + half, 0.0, 1.0)
        micro._counts[: micro.size] = 1
        micro._q[: micro.size] = 0.0
        self._queue.clear()
        self.since_reorganise = 0
        self.reorganisations += 1

    def _fixed_rule(self, x: np.ndarray, label: Label) -> None:
        """The stagnation fix (module docstring): coarse-to-fine on Good, region following the model."""
        if label == "good":
            self.anchor = x.copy()
            self._set_region(x, max(self.radius * 0.5, _MIN_RADIUS))
            self._restart_list(x, self.rewards["good"])
            self.bads = 0
            return
        if label == "bad" and self.bad_threshold is not None:
            self.bads += 1
            if self.bads > self.bad_threshold:
                self._set_region(self.anchor, min(0.5, self.radius * 2.0))
                self._restart_list(self.anchor, 0.0)
                self.bads = 0
                return
        if self.follow == "exploit" and self._last_exploit:
            self._set_region(x, self.radius)
        elif self.follow == "best" and self.micro.size >= self.min_clusters:
            q = self.micro.q
            top = np.flatnonzero(q == q.max())
            self._set_region(self.micro.centres[top[np.argmax(self.micro.counts[top])]], self.radius)

    def _set_region(self, centre: np.ndarray, radius: float) -> None:
        self.centre = np.array(centre, dtype=np.float64)
        self.radius = float(radius)
        self.lo = np.clip(self.centre - self.radius, 0.0, 1.0)
        self.hi = np.clip(self.centre + self.radius, 0.0, 1.0)
        self.micro.threshold = self.threshold * min(1.0, 2.0 * self.radius)

    def _restart_list(self, action: np.ndarray, q: float) -> None:
        """Clear the micro-clusters but one at ``action`` (value ``q``); a new level starts."""
        self.micro.remove(np.zeros(self.micro.size, dtype=bool))
        self.micro.add(action, q=q)
        self._queue = [0]
        self.since_reorganise = 0
        self.reorganisations += 1

    # -- the brain's queue across contexts ------------------------------------------------------
    # Thesis §5.2.5: the prototype updating queue holds the *recent prototypes*, whichever context
    # they belong to. This learner's own queue covers its context; the brain chains the others
    # through these three methods (:class:`~babbler.learners.abilities.CrossContextQueue`). A key is (reorganisation count, micro-cluster index): a
    # reorganisation renumbers the clusters, so older keys go stale and stop the chain.

    @property
    def last_prototype(self) -> tuple[int, int] | None:
        """Key of the micro-cluster that absorbed the last uttered action (after its feedback)."""
        if self._last_index is None:
            return None
        return (self.reorganisations, int(self._last_index))

    def prototype_value(self, key: tuple[int, int]) -> float | None:
        """Q of the micro-cluster ``key``, or None if the key is stale."""
        generation, index = key
        if generation != self.reorganisations or not 0 <= index < self.micro.size:
            return None
        return float(self.micro._q[index])

    def propagate(self, key: tuple[int, int], upstream: float) -> float | None:
        """Eq. 5.19 for micro-cluster ``key``: ``Q ← (1 − α) Q + α γ upstream``; the new Q, or None if stale."""
        if self.prototype_value(key) is None:
            return None
        index = key[1]
        self.micro._q[index] = (1.0 - self.alpha) * self.micro._q[index] + self.alpha * self.gamma * float(upstream)
        self._version += 1
        return float(self.micro._q[index])

    # -- estimate, options and state --------------------------------------------------------
    def best(self) -> np.ndarray:
        """The CG exploitation result on the current model (``start`` while fewer than ``min_clusters``)."""
        if self.micro.size < self.min_clusters:
            return self.start.copy()
        if self._best_cache is None or self._best_cache[0] != self._version:
            x = np.clip(self._exploit(), 0.0, 1.0)
            if self.repair is not None:
                x = np.clip(np.asarray(self.repair(x), dtype=np.float64), 0.0, 1.0)
            self._best_cache = (self._version, x)
        return self._best_cache[1].copy()

    def options(self) -> dict[str, Any]:
        """The constructor's options (the base class's), with ``rewards`` as the list (good, none, bad)."""
        return {**super().options(), "rewards": [self.rewards["good"], self.rewards["none"], self.rewards["bad"]]}

    def _state(self) -> dict[str, Any]:
        return {
            "rng": rng_state(self._rng), "micro": self.micro.state_dict(), "lo": self.lo.copy(),
            "hi": self.hi.copy(), "centre": self.centre.copy(), "radius": self.radius, "anchor": self.anchor.copy(),
            "queue": list(self._queue), "since_reorganise": self.since_reorganise, "bads": self.bads,
            "reorganisations": self.reorganisations, "exploits": self.exploits, "last_exploit": self._last_exploit,
            "last_index": self._last_index,
        }

    def _load_state(self, state: dict[str, Any]) -> None:
        load_rng_state(self._rng, state["rng"])
        self.micro.load_state_dict(state["micro"])
        self.lo = np.asarray(state["lo"], dtype=np.float64).copy()
        self.hi = np.asarray(state["hi"], dtype=np.float64).copy()
        self.centre = np.asarray(state["centre"], dtype=np.float64).copy()
        self.radius = float(state["radius"])
        self.anchor = np.asarray(state["anchor"], dtype=np.float64).copy()
        self._queue = [int(i) for i in state["queue"]]
        self.since_reorganise = int(state["since_reorganise"])
        self.bads = int(state["bads"])
        self.reorganisations = int(state["reorganisations"])
        self.exploits = int(state["exploits"])
        self._last_exploit = bool(state["last_exploit"])
        last = state.get("last_index")  # absent in states saved before the brain's queue existed
        self._last_index = None if last is None else int(last)
        self._version += 1
        self._best_cache = None
