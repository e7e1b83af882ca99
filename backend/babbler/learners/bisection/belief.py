"""The factorised posterior corrected by the exact episode likelihood, on stratified samples.

The factorised posterior (:mod:`~babbler.learners.bisection.posterior`) keeps only the
axis-aligned comparisons. What it leaves out (:func:`~babbler.learners.bisection.replay.correction_loglik`)
matters in two ways: for the decision to probe (Good / not-Good constrains the target to
or away from a ball around an utterance; a failed probe rules its neighbourhood out), and
for the error rate: a spoken Good that is no true Good has probability ``e / 2``, so
ignoring Goods would bias ``e`` low and make the posterior overconfident.

Draws are stratified over the error hypotheses (``per_error`` draws each, the placement
model drawn from its conditional weight), so every error rate is represented however
unlikely the factorised part finds it. With ``G`` the correction likelihood of a draw,
the corrected hypothesis weights are ``W'(M, e) ∝ W(M, e) · mean G`` over the draws of
that hypothesis, and the joint posterior weight of a draw is ``∝ W(e) · G``
(self-normalised importance sampling; the proposal is the factorised posterior itself).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from babbler.learners.bisection.posterior import FactorisedPosterior
from babbler.learners.bisection.replay import correction_loglik
from babbler.learners.bisection.vertices import vertex_log_correction


@dataclass(frozen=True)
class Belief:
    """Corrected posterior summary.

    Attributes
    ----------
    log_correction : (n_M, n_e) log mean correction likelihood of each hypothesis (add it to the
        factorised log weights to correct them; stays useful for a few steps while new cuts arrive)
    targets : (K, dim) draws of the target
    draw_weights : (K,) posterior weight of each draw, sum 1
    """

    log_correction: np.ndarray
    targets: np.ndarray
    draw_weights: np.ndarray


def _group_log_mean_exp(values: np.ndarray, groups: np.ndarray, n_groups: int) -> np.ndarray:
    """(n_groups,) log of the mean of ``exp(values)`` within each group; -inf for an empty group."""
    top = values.max()
    sums = np.bincount(groups, weights=np.exp(values - top), minlength=n_groups)
    counts = np.bincount(groups, minlength=n_groups)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(counts > 0, top + np.log(sums / np.maximum(counts, 1)), -np.inf)


def corrected_belief(posterior: FactorisedPosterior, utterances: np.ndarray, spoken: np.ndarray,
                     factorised: np.ndarray, per_error: int, rng: np.random.Generator,
                     replay: bool = True, vertices: np.ndarray | None = None) -> Belief:
    """Draw ``per_error`` targets per error hypothesis and weigh them by the exact likelihood.

    ``utterances`` (n + 1, dim), ``spoken`` (n,) label codes, ``factorised`` (n,) bool: the episode so far
    (see :func:`~babbler.learners.bisection.replay.correction_loglik`). ``replay=False`` skips the
    correction (plain draws from the factorised posterior, zero log correction). ``vertices`` (2^dim, dim),
    if given: the vertex model (index 2) gets its exact correction instead of the sampled one
    (:func:`~babbler.learners.bisection.vertices.vertex_log_correction`).
    """
    weights = posterior.hypothesis_weights()
    n_models, n_errors = weights.shape
    per_model = weights / np.maximum(weights.sum(axis=0, keepdims=True), 1e-300)
    errors = np.repeat(np.arange(n_errors), per_error)
    cumulative = np.cumsum(per_model, axis=0)[:, errors]                   # (n_M, K)
    models = np.minimum((cumulative < rng.random(len(errors))[None, :]).sum(axis=0), n_models - 1)
    targets = posterior.sample(models, errors, rng)
    if replay and len(spoken):
        log_g = correction_loglik(targets, posterior.hypotheses.errors[errors], utterances, spoken, factorised)
    else:
        log_g = np.zeros(len(errors))
    stratum = _group_log_mean_exp(log_g, errors, n_errors)
    cell = _group_log_mean_exp(log_g, models * n_errors + errors, n_models * n_errors).reshape(n_models, n_errors)
    cell = np.where(np.isfinite(cell), cell, stratum[None, :])            # hypotheses no draw fell in
    if vertices is not None and replay and len(spoken):
        cell[2] = vertex_log_correction(vertices, posterior.vertex_atoms(), posterior.hypotheses.errors,
                                        utterances, spoken, factorised)
    log_w = np.log(np.maximum(weights.sum(axis=0), 1e-300))[errors] + log_g
    draw_weights = np.exp(log_w - log_w.max())
    return Belief(cell - cell.max(), targets, draw_weights / draw_weights.sum())


def corrected_weights(posterior: FactorisedPosterior, log_correction: np.ndarray) -> np.ndarray:
    """(n_M, n_e) the factorised hypothesis weights times ``exp(log_correction)``, normalised."""
    with np.errstate(divide="ignore"):
        log_w = np.log(posterior.hypothesis_weights()) + log_correction
    w = np.exp(log_w - log_w.max())
    return w / w.sum()
