"""Exact search over the box's corners, for when the answers say the target is one.

Under the vertex placement model (:mod:`~babbler.learners.bisection.posterior`) the target
is one of the ``2^dim`` corners of the box. Replaying the exact teacher for every corner
(:func:`~babbler.learners.bisection.replay.true_labels`) gives each corner's exact episode
likelihood under each error rate, and so the posterior over corners, which the factorised
posterior only approximates (it cannot use the comparisons of moves that changed several
coordinates, nor the Good bar).

The query is then the corner with the largest expected information about which corner is
the target (a one-step lookahead; Lindley 1956, "On a measure of the information provided
by an experiment", Ann. Math. Statist. 27): a move between corners changes the Hamming
distance of the target by the number of coordinates it gets right minus those it gets
wrong, so a move of several coordinates at once tests several bits in one answer, and the
corner most likely to be the target is among the candidates, so a query is a probe too.

With ``D`` the candidate's distance to corner ``v``, ``prev`` and ``bar`` the teacher's state
had ``v`` been the target, the exact judge's label is Good if ``D <= bar``, Bad if
``D > prev``, else None; the channel keeps it with probability ``1 - e`` and says each
other label with ``e / 2`` (ST-1).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from babbler.learners.bisection.replay import BAD, GOOD, NONE, SILENT, CorrectionTerms, true_labels

# 2^dim corners are enumerated and replayed at every step: beyond this many dimensions the search is not
# offered. Measured on pilot runs 10000-10099 at d = 10, 0 % error, with the search allowed there: random
# targets 68.5 steps (53.5 without: futile corner searches), vertex targets 10.6 (14.2 without; the
# issue's bound is 89).
MAX_DIM = 8
# Candidate queries: the most probable corners (all of them up to MAX_DIM).
MAX_CANDIDATES = 256


def corners(dim: int) -> np.ndarray:
    """(2^dim, dim) every corner of ``[0, 1]^dim`` (``dim <= MAX_DIM``)."""
    if not 1 <= dim <= MAX_DIM:
        raise ValueError(f"corner search enumerates 2^dim corners, so dim must lie in [1, {MAX_DIM}], got {dim}")
    return np.array(list(itertools.product((0.0, 1.0), repeat=dim)))


@dataclass(frozen=True)
class CornerBelief:
    """The posterior over corners and each corner's teacher state after the episode.

    Attributes
    ----------
    weights : (V,) probability of each corner being the target (given the vertex model), sum 1
    error_weights : (V, n_e) joint probability of (corner, error rate), sum 1
    previous : (V,) distance of the last utterance to each corner (the teacher's ``prev``)
    bar : (V,) each corner's current Good bar
    """

    weights: np.ndarray
    error_weights: np.ndarray
    previous: np.ndarray
    bar: np.ndarray


def corner_belief(vertices: np.ndarray, errors: np.ndarray, error_prior: np.ndarray, utterances: np.ndarray,
                  spoken: np.ndarray) -> CornerBelief:
    """Exact posterior over ``vertices`` (V, dim) from the episode ``utterances`` (n + 1, dim, the start
    first) and the heard label codes ``spoken`` (n,), under error rates ``errors`` (n_e,) with prior
    ``error_prior`` (n_e,)."""
    labels = true_labels(vertices, utterances)                                 # (V, n)
    heard = spoken != SILENT
    matches = (labels[:, heard] == spoken[heard][None, :]).sum(axis=1)          # (V,)
    misses = int(heard.sum()) - matches
    log_w = (np.log(error_prior)[None, :] + matches[:, None] * np.log1p(-errors)[None, :]
             + misses[:, None] * np.log(errors / 2.0)[None, :])
    joint = np.exp(log_w - log_w.max())
    joint /= joint.sum()
    distance = np.linalg.norm(vertices[:, None, :] - utterances[[0, -1]][None, :, :], axis=2)
    bar = distance[:, 0] / 2.0 ** ((labels == GOOD).sum(axis=1) + 1)
    return CornerBelief(joint.sum(axis=1), joint, distance[:, 1], bar)


def vertex_log_correction(vertices: np.ndarray, vertex_atoms: np.ndarray, errors: np.ndarray,
                          utterances: np.ndarray, spoken: np.ndarray, factorised: np.ndarray) -> np.ndarray:
    """(n_e,) the vertex model's exact log mean correction likelihood under each error rate.

    The Monte-Carlo correction of :func:`~babbler.learners.bisection.belief.corrected_belief` averages
    the correction likelihood ``G`` over a few draws per hypothesis; under the vertex model the target is
    one of ``V = 2^dim`` corners, so the mean is a finite sum: ``log Σ_v P(v | e) G(v, e)``, with
    ``P(v | e) = Π_j P(t_j = v_j | e)`` the factorised vertex posterior (``vertex_atoms`` (dim, n_e):
    ``P(t_j = 0 | e)``). A few draws miss the one corner the answers point at, and the weight of the
    model then swings with the draws.

    ``vertices`` (V, dim); ``utterances``, ``spoken``, ``factorised`` as in
    :func:`~babbler.learners.bisection.replay.correction_loglik`.
    """
    with np.errstate(divide="ignore"):
        log_prior = np.where(vertices[:, :, None] == 0.0, np.log(vertex_atoms)[None],
                             np.log1p(-vertex_atoms)[None]).sum(axis=1)                       # (V, n_e)
    terms = CorrectionTerms.replay(vertices, utterances, spoken, factorised)       # one replay for every e
    log_g = np.stack([terms.loglik(np.log1p(-e), np.log(e / 2.0)) for e in errors], axis=1)
    total = log_prior + log_g
    top = total.max(axis=0)
    return top + np.log(np.exp(total - top).sum(axis=0))


def best_corner_query(vertices: np.ndarray, belief: CornerBelief, errors: np.ndarray) -> tuple[np.ndarray, float]:
    """The corner whose answer tells most about the target corner, and that expected gain (nats); the
    candidates are the :data:`MAX_CANDIDATES` most probable corners.

    Each candidate ``c`` gives, for each target corner ``v``, an exact label ``L[c, v]``; the heard
    label's probability is ``a_v + b_v [L = h]`` with ``a_v = sum_e W(v, e) e / 2`` and
    ``b_v = sum_e W(v, e) (1 - 3e/2)``, summed over ``v`` for the predictive. The gain is the
    mutual information between the heard label and the target corner.
    """
    candidates = vertices[np.argsort(-belief.weights, kind="stable")[:MAX_CANDIDATES]]
    distance = np.linalg.norm(candidates[:, None, :] - vertices[None, :, :], axis=2)    # (candidate, target)
    labels = np.where(distance <= belief.bar[None, :], GOOD,
                      np.where(distance > belief.previous[None, :], BAD, NONE))
    a = belief.error_weights @ (errors / 2.0)                                           # (V,)
    b = belief.error_weights @ (1.0 - 1.5 * errors)
    gain = np.zeros(len(candidates))
    for label in (GOOD, NONE, BAD):
        q = a[None, :] + b[None, :] * (labels == label)                                  # (C, V) joint
        total = q.sum(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            # sum_v q log(q / (p_v * total)): the label's share of the mutual information
            terms = np.where(q > 0, q * np.log(q / (belief.weights[None, :] * total[:, None])), 0.0)
        gain += np.nan_to_num(terms.sum(axis=1))
    best = int(np.argmax(gain))
    return candidates[best].copy(), float(gain[best])
