"""Factorised posterior over the target from axis-aligned noisy cuts.

**Why axis-aligned cuts.** Two consecutive utterances ``p`` then ``q`` that differ in
coordinate ``j`` only are compared by the teacher: ``q`` is farther (Bad) exactly when
``t_j`` lies on ``p``'s side of ``c = (p_j + q_j) / 2``, whatever the other
coordinates are, for the Euclidean distance and for any distance that weighs
coordinates separately or is transformed monotonically. So each coordinate's
likelihood is a step function with a breakpoint at each of its cuts, kept here exactly
(probabilistic bisection: Horstein 1963, "Sequential transmission using noiseless
feedback", IEEE Trans. Inf. Theory 9; Waeber, Frazier & Henderson 2013, "Bisection
search with noisy responses", SIAM J. Control Optim. 51).

**Hypotheses.** A hypothesis is a pair (placement model ``M``, label error rate ``e``).
``M`` gives every coordinate the prior "mass ``atom0`` exactly at 0, ``atom1`` exactly at
1, ``density`` spread inside" (interior, faces, vertex, central), the interior part
uniform except that a model may put ``window_mass`` of it on the central window
``[0.5 - window, 0.5 + window]`` (every row has breakpoints there, so each segment lies
wholly inside or outside the window and stays uniform under every model); ``e`` is the
probability that a spoken label is wrong (ST-1: wrong labels split evenly). Given a
hypothesis the coordinates are independent; hypotheses are weighted by their evidence
(Bayesian model averaging), so neither the placement nor ``e`` has to be known.

**Layout.** All coordinates share padded arrays: ``edges`` (dim, S + 1), ``loglik``
(dim, n_e, S) relative to ``offset`` (dim, n_e), ``count`` (dim,) live segments per
coordinate; padding segments have zero width. The face atoms share the first and the
last live segment's likelihood (no cut is placed exactly on a face).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

_MIN_GAP = 1e-12
_MAX_SEGMENTS = 256
# The central placement model's defaults (the default learner's; the reasons are in its docstring).
CENTRAL_WINDOW = 0.1
CENTRAL_MASS = 0.85
# Contraction orders of the optimised einsums, by subscripts and operand shapes (a few shapes per episode).
_EINSUM_PATHS: dict[tuple[Any, ...], list[Any]] = {}


def _optimised_einsum(subscripts: str, *operands: np.ndarray) -> np.ndarray:
    """``np.einsum(subscripts, *operands, optimize=True)``, its greedy contraction order searched once per shape.

    The search depends on the shapes alone and cost more than the contraction; handing einsum the order
    it would have found runs the same contractions, so the result is the same to the bit.
    """
    key = (subscripts, *(operand.shape for operand in operands))
    path = _EINSUM_PATHS.get(key)
    if path is None:
        path = _EINSUM_PATHS[key] = np.einsum_path(subscripts, *operands, optimize=True)[0]
    return np.einsum(subscripts, *operands, optimize=path)


@dataclass(frozen=True)
class Hypotheses:
    """The hypothesis grid.

    Attributes
    ----------
    errors : (n_e,) error rates in (0, 2/3)
    error_prior : (n_e,) prior weights, sum 1
    atom0, atom1, density : (n_M,) per-model prior masses; ``atom0 + atom1 + density == 1``
    model_prior : (n_M,) prior weights, sum 1
    window : float in [0, 0.5), half-width of the central window (0: no window)
    window_mass : (n_M,) share of each model's interior density inside the window, or None
        (uniform: ``2 * window`` for every model)
    """

    errors: np.ndarray
    error_prior: np.ndarray
    atom0: np.ndarray
    atom1: np.ndarray
    density: np.ndarray
    model_prior: np.ndarray
    window: float = 0.0
    window_mass: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.errors.ndim != 1 or len(self.errors) == 0 or np.any(self.errors <= 0) or np.any(self.errors >= 2 / 3):
            raise ValueError(f"error rates must be a non-empty list in (0, 2/3), got {self.errors}")
        for name in ("error_prior", "model_prior"):
            weights = getattr(self, name)
            if np.any(weights < 0) or not np.isclose(weights.sum(), 1.0):
                raise ValueError(f"{name} must be non-negative and sum to 1, got {weights}")
        masses = np.stack([self.atom0, self.atom1, self.density])
        if np.any(masses < 0) or not np.allclose(masses.sum(axis=0), 1.0):
            raise ValueError("each model's atom0, atom1 and density must be >= 0 and sum to 1")
        if not 0.0 <= self.window < 0.5:
            raise ValueError(f"window must lie in [0, 0.5), got {self.window!r}")
        if self.window_mass is not None and (self.window == 0.0 or self.window_mass.shape != self.density.shape
                                             or np.any(self.window_mass <= 0) or np.any(self.window_mass >= 1)):
            raise ValueError("window_mass needs a window and one share in (0, 1) per model")

    def segment_factor(self, edges: np.ndarray) -> np.ndarray | None:
        """(n_M, dim, S) each model's interior density on each segment of ``edges`` (dim, S + 1), relative
        to uniform (1 everywhere outside a window model); None when no model has a window."""
        if self.window_mass is None:
            return None
        middle = 0.5 * (edges[:, :-1] + edges[:, 1:])
        inside = np.abs(middle - 0.5) < self.window
        share = 2.0 * self.window
        in_factor = self.window_mass / share
        out_factor = (1.0 - self.window_mass) / (1.0 - share)
        return np.where(inside[None], in_factor[:, None, None], out_factor[:, None, None])

    @classmethod
    def standard(cls, errors: tuple[float, ...], error_prior: tuple[float, ...], face_atom: float,
                 model_prior: tuple[float, ...], central_window: float = CENTRAL_WINDOW,
                 central_mass: float = CENTRAL_MASS) -> Hypotheses:
        """Models (interior, faces with ``face_atom`` on each face, vertex[, central]); ``error_prior`` over
        ``errors``. A fourth ``model_prior`` weight adds the central model: ``central_mass`` of the
        density within ``central_window`` of the box's middle."""
        if not 0.0 <= face_atom < 0.5:
            raise ValueError(f"face_atom must lie in [0, 0.5), got {face_atom!r}")
        errors_array = np.asarray(errors, dtype=np.float64)
        prior = np.asarray(error_prior, dtype=np.float64)
        if prior.shape != errors_array.shape:
            raise ValueError(f"error_prior needs one weight per error rate ({len(errors_array)}), got {len(prior)}")
        models = np.asarray(model_prior, dtype=np.float64)
        atom = [0.0, face_atom, 0.5, 0.0][:len(models)]
        density = [1.0, 1.0 - 2.0 * face_atom, 0.0, 1.0][:len(models)]
        window, window_mass = 0.0, None
        if len(models) == 4:
            if not 0.0 < central_window < 0.5 or not 2.0 * central_window < central_mass < 1.0:
                raise ValueError("the central model needs a window in (0, 0.5) holding more than its width's "
                                 f"share and less than all of the density, got {central_window!r}, {central_mass!r}")
            window = float(central_window)
            window_mass = np.array([2.0 * window, 2.0 * window, 2.0 * window, central_mass])
        return cls(errors=errors_array, error_prior=prior / prior.sum(), atom0=np.array(atom),
                   atom1=np.array(atom), density=np.array(density), model_prior=models, window=window,
                   window_mass=window_mass)


@dataclass(frozen=True)
class Marginals:
    """Every coordinate's posterior, collapsed over hypotheses.

    Attributes
    ----------
    edges : (dim, S + 1) segment edges (padding segments have zero width)
    mass : (dim, S) probability of each open segment (uniform inside it)
    atom0, atom1 : (dim,) probability of exactly 0 and of exactly 1
    """

    edges: np.ndarray
    mass: np.ndarray
    atom0: np.ndarray
    atom1: np.ndarray

    def moments(self) -> tuple[np.ndarray, np.ndarray]:
        """(mean, variance), each (dim,)."""
        lo, hi = self.edges[:, :-1], self.edges[:, 1:]
        mean = (self.mass * (lo + hi) / 2.0).sum(axis=1) + self.atom1
        second = (self.mass * (lo * lo + lo * hi + hi * hi) / 3.0).sum(axis=1) + self.atom1
        return mean, np.maximum(second - mean * mean, 0.0)

    def moments_below(self, cuts: np.ndarray) -> np.ndarray:
        """(3, dim, k) zeroth, first and second moments of the mass below each cut ``cuts`` (dim, k)."""
        lo, hi = self.edges[:, None, :-1], self.edges[:, None, 1:]
        widths = hi - lo
        density = np.divide(self.mass[:, None, :], widths, out=np.zeros_like(widths), where=widths > 0)
        c = np.clip(cuts[:, :, None], lo, hi)
        out = np.stack([(density * (c - lo)).sum(-1),
                        (density * (c * c - lo * lo) / 2.0).sum(-1),
                        (density * (c ** 3 - lo ** 3) / 3.0).sum(-1)])
        out[0] += self.atom0[:, None]
        return out

    def interval_mass(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """(dim,) probability that ``lo[j] <= t_j <= hi[j]`` (atoms included), for ``lo``, ``hi`` (dim,)."""
        moments = self.moments_below(np.stack([lo, hi], axis=1))[0]        # mass below lo, below hi
        inside = moments[:, 1] - moments[:, 0] + np.where(lo <= 0.0, self.atom0, 0.0)
        return inside + np.where(hi >= 1.0, self.atom1, 0.0)

    def quantile(self, levels: np.ndarray) -> np.ndarray:
        """(dim, k) inverse cdf at ``levels`` (k,) in (0, 1); levels inside an atom map to 0 or 1."""
        cumulative = np.concatenate([np.zeros((len(self.mass), 1)), np.cumsum(self.mass, axis=1)], axis=1)
        targets = levels[None, :] - self.atom0[:, None]
        index = (cumulative[:, None, 1:-1] <= targets[:, :, None]).sum(-1)       # segment holding each level
        rows = np.arange(len(self.mass))[:, None]
        seg_mass = self.mass[rows, index]
        fraction = np.clip(np.divide(targets - cumulative[rows, index], seg_mass,
                                     out=np.ones_like(targets), where=seg_mass > 0), 0.0, 1.0)
        return self.edges[rows, index] + fraction * (self.edges[rows, index + 1] - self.edges[rows, index])


class FactorisedPosterior:
    """Mixture over :class:`Hypotheses` of product posteriors on ``[0, 1]^dim``.

    Parameters
    ----------
    dim : int >= 1
    hypotheses : Hypotheses
    """

    def __init__(self, dim: int, hypotheses: Hypotheses) -> None:
        self.dim = dim
        self.hypotheses = hypotheses
        n_e = len(hypotheses.errors)
        self.edges = np.ones((dim, 9))
        self.loglik = np.zeros((dim, n_e, 8))
        self.offset = np.zeros((dim, n_e))
        self.count = np.ones(dim, dtype=np.int64)
        self.log_evidence = np.zeros((dim, len(hypotheses.model_prior), n_e))
        for j in range(dim):
            self._blank(j)
        self._refresh_evidence(np.arange(dim))

    # --- updates -----------------------------------------------------------------------------

    def label_loglik(self, label: str) -> tuple[np.ndarray, np.ndarray]:
        """(near, far): log-likelihoods (n_e,) of a comparison ``label`` ("bad"/"none") when ``t`` is on the
        new utterance's side of the cut (near) or on the previous utterance's side (far)."""
        e = self.hypotheses.errors
        right, wrong = np.log1p(-e), np.log(e / 2.0)
        return (right, wrong) if label == "none" else (wrong, right)

    def observe_cut(self, j: int, c: float, new_above: bool, label: str) -> None:
        """A ``"bad"``/``"none"`` label for a move of coordinate ``j`` across ``c`` (upwards if ``new_above``)."""
        near, far = self.label_loglik(label)
        below, above = (far, near) if new_above else (near, far)
        index = self._split_at(j, c)
        self.loglik[j, :, :index] += below[:, None]
        self.loglik[j, :, index:self.count[j]] += above[:, None]
        live = self.loglik[j, :, :self.count[j]]
        shift = live.max(axis=1)
        live -= shift[:, None]
        self.offset[j] += shift
        if self.count[j] > _MAX_SEGMENTS:
            self._coarsen(j)
        self._refresh_evidence(np.array([j]))

    def reset(self, j: int) -> None:
        """Coordinate ``j`` as new: one segment (split at the central window's edges, if any) and no
        observations, its prior factor included (call :meth:`observe_prior` again to restore that)."""
        self._blank(j)
        self._refresh_evidence(np.array([j]))

    def _blank(self, j: int) -> None:
        self.edges[j] = 1.0
        self.edges[j, 0] = 0.0
        self.loglik[j] = 0.0
        self.offset[j] = 0.0
        self.count[j] = 1
        if self.hypotheses.window > 0.0:
            self._split_at(j, 0.5 - self.hypotheses.window)
            self._split_at(j, 0.5 + self.hypotheses.window)

    def observe_prior(self, j: int, lo: float, hi: float, mass_inside: float) -> None:
        """Make coordinate ``j``'s prior put ``mass_inside`` of its interior density on ``[lo, hi]``.

        A piecewise-constant prior factor, added to every hypothesis's log-likelihood like a
        pseudo-observation (so cuts, coarsening and sampling treat it as data); the face atoms
        share the factor of the end segments they sit on. Call it before any cut.
        """
        lo, hi = max(float(lo), 0.0), min(float(hi), 1.0)
        width = hi - lo
        if not 0.0 < mass_inside < 1.0 or width <= 0.0 or width >= 1.0:
            return
        log_inside = np.log(mass_inside / width)
        log_outside = np.log((1.0 - mass_inside) / (1.0 - width))
        first = self._split_at(j, lo) if lo > 0.0 else 0
        last = self._split_at(j, hi) if hi < 1.0 else int(self.count[j])
        n = int(self.count[j])
        self.loglik[j, :, :n] += log_outside
        self.loglik[j, :, first:last] += log_inside - log_outside
        shift = self.loglik[j, :, :n].max(axis=1)
        self.loglik[j, :, :n] -= shift[:, None]
        self.offset[j] += shift
        self._refresh_evidence(np.array([j]))

    def _split_at(self, j: int, c: float) -> int:
        """Index of the first segment above ``c`` in row ``j``, inserting a breakpoint at ``c`` if needed."""
        n = int(self.count[j])
        row = self.edges[j, :n + 1]
        index = int(np.searchsorted(row, c))
        if min(abs(row[index] - c), abs(row[index - 1] - c)) <= _MIN_GAP:
            return int(np.argmin(np.abs(row - c)))
        if n + 1 > self.loglik.shape[2]:
            self._grow()
        self.edges[j, index + 1:n + 2] = self.edges[j, index:n + 1].copy()
        self.edges[j, index] = c
        self.loglik[j, :, index:n + 1] = self.loglik[j, :, index - 1:n].copy()
        self.count[j] = n + 1
        return index

    def _grow(self) -> None:
        # Double, but never past what a row can hold (coarsening keeps count <= _MAX_SEGMENTS + 1, and a
        # split needs one more): long episodes then stop growing at ~145 KB per learner, not twice that.
        size = self.loglik.shape[2]
        extra = min(size, _MAX_SEGMENTS + 2 - size)
        self.edges = np.concatenate([self.edges, np.ones((self.dim, extra))], axis=1)
        self.loglik = np.concatenate([self.loglik, np.zeros((self.dim, self.loglik.shape[1], extra))], axis=2)

    def _coarsen(self, j: int) -> None:
        """Merge the interior neighbours holding the least likelihood mass until row ``j`` is 3/4 full.

        Keeps long episodes bounded in memory and time; the merged segments carry a negligible share of
        the posterior under every hypothesis, so decisions are unaffected."""
        while self.count[j] > _MAX_SEGMENTS * 3 // 4:
            n = int(self.count[j])
            widths = np.diff(self.edges[j, :n + 1])
            mass = (np.exp(self.loglik[j, :, :n]) * widths).max(axis=0)
            pair = mass[1:-2] + mass[2:-1]
            window = self.hypotheses.window
            if window > 0.0:  # nor across the central window's edges (each segment stays in or out of it)
                shared = self.edges[j, 2:n - 1]
                pair = np.where(np.abs(np.abs(shared - 0.5) - window) <= _MIN_GAP, np.inf, pair)
            i = int(np.argmin(pair)) + 1                              # never merge into the face segments
            w = widths[i:i + 2]
            merged = np.log((np.exp(self.loglik[j, :, i:i + 2]) * w).sum(axis=1) / w.sum() + 1e-300)
            self.loglik[j, :, i] = merged
            self.loglik[j, :, i + 1:n - 1] = self.loglik[j, :, i + 2:n].copy()
            self.edges[j, i + 1:n] = self.edges[j, i + 2:n + 1].copy()
            self.edges[j, n] = 1.0
            self.loglik[j, :, n - 1] = 0.0
            self.count[j] = n - 1

    def _refresh_evidence(self, rows: np.ndarray) -> None:
        h = self.hypotheses
        lik = np.exp(self.loglik[rows])                                  # (r, n_e, S)
        widths = np.diff(self.edges[rows], axis=1)                        # (r, S)
        factor = h.segment_factor(self.edges[rows])
        if factor is None:
            inside = np.einsum("res,rs->re", lik, widths)[:, None, :]        # (r, 1, n_e)
        else:
            inside = np.einsum("res,mrs,rs->rme", lik, factor, widths)      # (r, n_M, n_e)
        at0 = lik[:, :, 0]
        at1 = lik[np.arange(len(rows)), :, self.count[rows] - 1]
        terms = (h.atom0[None, :, None] * at0[:, None, :] + h.atom1[None, :, None] * at1[:, None, :]
                 + h.density[None, :, None] * inside)
        with np.errstate(divide="ignore"):
            self.log_evidence[rows] = np.log(terms) + self.offset[rows][:, None, :]

    # --- summaries ---------------------------------------------------------------------------

    def vertex_atoms(self) -> np.ndarray:
        """(dim, n_e) ``P(t_j = 0)`` under the vertex model (its two face atoms), per error rate."""
        lik = np.exp(self.loglik)
        at0 = lik[:, :, 0]
        at1 = lik[np.arange(self.dim), :, self.count - 1]
        return at0 / (at0 + at1)

    def hypothesis_weights(self) -> np.ndarray:
        """(n_M, n_e) posterior probability of each hypothesis."""
        h = self.hypotheses
        with np.errstate(divide="ignore"):
            log_w = np.log(h.model_prior)[:, None] + np.log(h.error_prior)[None, :] + self.log_evidence.sum(axis=0)
        log_w -= log_w.max()
        w = np.exp(log_w)
        return w / w.sum()

    def _component_scale(self, weights: np.ndarray) -> np.ndarray:
        """(dim, n_M, n_e): hypothesis weight over its coordinate evidence, times exp(offset), row-normalised."""
        with np.errstate(divide="ignore"):
            log_scale = np.log(weights)[None] - self.log_evidence + self.offset[:, None, :]
        log_scale = np.where(np.isfinite(log_scale), log_scale, -np.inf)
        return np.exp(log_scale - log_scale.max(axis=(1, 2), keepdims=True))

    def marginals(self, weights: np.ndarray | None = None) -> Marginals:
        """Every coordinate's posterior collapsed over hypotheses (``weights`` from :meth:`hypothesis_weights`)."""
        h = self.hypotheses
        scale = self._component_scale(self.hypothesis_weights() if weights is None else weights)
        lik = np.exp(self.loglik)                                          # (dim, n_e, S)
        widths = np.diff(self.edges, axis=1)
        factor = h.segment_factor(self.edges)
        if factor is None:
            density = np.einsum("dme,m->de", scale, h.density)
            mass = np.einsum("de,des->ds", density, lik) * widths
        else:
            mass = _optimised_einsum("dme,m,mds,des->ds", scale, h.density, factor, lik) * widths
        rows = np.arange(self.dim)
        atom0 = np.einsum("dme,m,de->d", scale, h.atom0, lik[:, :, 0])
        atom1 = np.einsum("dme,m,de->d", scale, h.atom1, lik[rows, :, self.count - 1])
        total = mass.sum(axis=1) + atom0 + atom1
        return Marginals(self.edges.copy(), mass / total[:, None], atom0 / total, atom1 / total)

    def sample(self, models: np.ndarray, errors: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """(n, dim) draws of ``t``, draw ``i`` from the product posterior of hypothesis
        (``models[i]``, ``errors[i]``) (indices into the hypothesis grid, each (n,))."""
        h = self.hypotheses
        n_errors = len(h.errors)
        used, model_row = np.unique(models, return_inverse=True)          # only the models drawn
        lik = np.exp(self.loglik)                                           # (dim, n_e, S)
        widths = np.diff(self.edges, axis=1)
        rows = np.arange(self.dim)
        # per coordinate and hypothesis: masses of [atom0, segments..., atom1], as a cdf in [0, 1]
        factor = h.segment_factor(self.edges)
        interior = (lik * widths[:, None, :])[:, None]                      # (dim, 1, n_e, S)
        if factor is not None:
            interior = interior * np.transpose(factor[used], (1, 0, 2))[:, :, None, :]
        masses = np.concatenate([
            h.atom0[used][None, :, None, None] * lik[:, None, :, :1],
            h.density[used][None, :, None, None] * interior,
            h.atom1[used][None, :, None, None] * lik[rows, :, self.count - 1][:, None, :, None]], axis=3)
        cdf = np.cumsum(masses, axis=3)
        width = cdf.shape[3]
        total = cdf[..., -1:]
        # A hypothesis whose likelihood underflowed everywhere gets no draws; keep its row a valid cdf.
        cdf = np.where(total > 0, cdf / np.where(total > 0, total, 1.0), np.linspace(1.0 / width, 1.0, width))
        # one sorted array for all (coordinate, hypothesis) rows: row r's cdf shifted by r
        row = (rows[:, None, None] * len(used) + np.arange(len(used))[None, :, None]) * n_errors \
            + np.arange(n_errors)[None, None, :]
        flat = (cdf + row[..., None]).ravel()
        query_rows = (rows[None, :] * len(used) + model_row[:, None]) * n_errors + errors[:, None]   # (n, dim)
        uniforms = rng.random((2, len(models), self.dim))
        position = np.searchsorted(flat, query_rows + uniforms[0], side="right")
        index = np.minimum(position - query_rows * width, width - 1)       # 0 = atom0, S + 1 = atom1
        segment = np.clip(index - 1, 0, widths.shape[1] - 1)
        value = self.edges[rows[None, :], segment] + uniforms[1] * widths[rows[None, :], segment]
        return np.where(index == 0, 0.0, np.where(index == width - 1, 1.0, value))

    def state_dict(self) -> dict[str, Any]:
        """Plain-value state (arrays)."""
        return {"edges": self.edges.copy(), "loglik": self.loglik.copy(), "offset": self.offset.copy(),
                "count": self.count.copy()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict`."""
        self.edges = np.array(state["edges"], dtype=np.float64)
        self.loglik = np.array(state["loglik"], dtype=np.float64)
        self.offset = np.array(state["offset"], dtype=np.float64)
        self.count = np.array(state["count"], dtype=np.int64)
        if self.edges.shape[0] != self.dim or self.loglik.shape[:2] != (self.dim, len(self.hypotheses.errors)):
            raise ValueError("posterior state does not match this learner's dim or error grid")
        self._refresh_evidence(np.arange(self.dim))
