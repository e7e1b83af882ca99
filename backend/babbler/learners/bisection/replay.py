"""Exact ST-1 label likelihood of a whole episode for candidate targets.

Given a candidate target ``t`` the teacher is deterministic: with ``D_i = |u_i - t|``
(``u_0`` the start), the bar after ``k`` Goods is ``D_0 / 2^(k+1)``, and utterance ``i``
is Good if ``D_i <= bar``, else Bad if ``D_i > D_{i-1}``, else None (the rule of
:mod:`babbler.teachers.judge`). Replaying that rule for many candidates at once gives
what the factorised posterior leaves out: the absolute Good / not-Good information
(an Apollonius-ball constraint ``|u_i - t| <= |u_0 - t| / 2^(k+1)``), and the comparisons
of moves that changed several coordinates (probes).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

GOOD, NONE, BAD, SILENT = 0, 1, 2, -1
CODES = {"good": GOOD, "none": NONE, "bad": BAD, None: SILENT}


# Largest matrix product done in one call: above it, a multithreaded BLAS may hand the product to
# threads, which costs milliseconds on a busy machine for what is microseconds of arithmetic.
_PRODUCT_BLOCK = 400_000


def _distances(targets: np.ndarray, utterances: np.ndarray) -> np.ndarray:
    """(K, n + 1) Euclidean distances of every utterance to every candidate target."""
    columns = max(16, _PRODUCT_BLOCK // max(targets.shape[0] * targets.shape[1], 1))
    products = np.concatenate([targets @ utterances[i:i + columns].T
                               for i in range(0, len(utterances), columns)], axis=1)
    sq_t = (targets * targets).sum(axis=1)[:, None]
    sq_u = (utterances * utterances).sum(axis=1)[None, :]
    return np.sqrt(np.maximum(sq_t + sq_u - 2.0 * products, 0.0))


def _goods(distance: np.ndarray) -> np.ndarray:
    """(K, n) bool: which utterances the exact judge calls Good, for each candidate (rows of ``distance``)."""
    ratio = distance[:, 1:] / np.maximum(distance[:, :1], 1e-300)
    good = np.zeros(ratio.shape, dtype=bool)
    position = np.zeros(len(ratio), dtype=np.int64)          # first utterance the next Good may fall on
    alive = np.ones(len(ratio), dtype=bool)
    level = 0.5
    while alive.any():
        # Only utterances within the current bar of some live candidate can be its next Good.
        columns = np.flatnonzero(ratio[alive].min(axis=0) <= level)
        if len(columns) == 0:
            break
        hits = (ratio[:, columns] <= level) & (columns[None, :] >= position[:, None]) & alive[:, None]
        found = hits.any(axis=1)
        first = columns[np.argmax(hits, axis=1)]
        good[np.flatnonzero(found), first[found]] = True
        position = first + 1
        alive = found & (position < ratio.shape[1])
        level /= 2.0
    return good


def true_labels(targets: np.ndarray, utterances: np.ndarray) -> np.ndarray:
    """(K, n) the exact judge's labels (GOOD / NONE / BAD) of utterances 1..n for each candidate target.

    ``targets`` (K, dim); ``utterances`` (n + 1, dim), the start ``u_0`` first.
    """
    distance = _distances(targets, utterances)
    comparison = np.where(distance[:, 1:] > distance[:, :-1], BAD, NONE)
    return np.where(_goods(distance), GOOD, comparison)


def correction_loglik(targets: np.ndarray, errors: np.ndarray, utterances: np.ndarray, spoken: np.ndarray,
                      factorised: np.ndarray) -> np.ndarray:
    """(K,) log of the exact episode likelihood over the part the factorised posterior already holds.

    Parameters
    ----------
    targets : (K, dim) candidate targets, drawn from the factorised posterior
    errors : (K,) each candidate's error-rate hypothesis
    utterances : (n + 1, dim) start then utterances
    spoken : (n,) int codes of the heard labels (SILENT = no reward)
    factorised : (n,) bool, utterances whose Bad/None label the factorised posterior used as a cut; their
        comparison likelihood is already counted, so only a true Good there (which makes the label
        uninformative about the side) changes anything
    """
    return CorrectionTerms.replay(targets, utterances, spoken, factorised).loglik(
        np.log1p(-errors)[:, None], np.log(errors / 2.0)[:, None])


@dataclass(frozen=True)
class CorrectionTerms:
    """What the correction likelihood needs of one replay, for any error rates (K candidates).

    ``rest_match`` (K, R): whether each label the cuts did not use matches the candidate's exact label;
    ``cut_good`` (K, C) and ``cut_match`` (K, C): for the cuts on which some candidate's exact judge
    says Good, whether it does for this one, and whether the cut's comparison matches the heard label.
    """

    rest_match: np.ndarray
    cut_good: np.ndarray
    cut_match: np.ndarray

    @classmethod
    def replay(cls, targets: np.ndarray, utterances: np.ndarray, spoken: np.ndarray,
               factorised: np.ndarray) -> CorrectionTerms:
        """Replay the exact teacher once (arguments as in :func:`correction_loglik`)."""
        distance = _distances(targets, utterances)
        good = _goods(distance)
        rest = np.flatnonzero(~factorised & (spoken != SILENT))
        comparison = np.where(distance[:, rest + 1] > distance[:, rest], BAD, NONE)
        rest_match = np.where(good[:, rest], GOOD, comparison) == spoken[rest][None, :]
        cuts = np.flatnonzero(factorised & good.any(axis=0))
        cut_match = np.where(distance[:, cuts + 1] > distance[:, cuts], BAD, NONE) == spoken[cuts][None, :]
        return cls(rest_match, good[:, cuts], cut_match)

    def loglik(self, right: np.ndarray | float, wrong: np.ndarray | float) -> np.ndarray:
        """(K,) the correction log-likelihood with ``right = log(1 - e)`` and ``wrong = log(e / 2)``
        (scalars, or (K, 1) for one error rate per candidate)."""
        total = np.zeros(len(self.rest_match))
        if self.rest_match.shape[1]:
            total += np.where(self.rest_match, right, wrong).sum(axis=1)
        if self.cut_good.shape[1]:
            # a true Good on a cut: the counted comparison term gives way to a replaced label
            total += np.where(self.cut_good, wrong - np.where(self.cut_match, right, wrong), 0.0).sum(axis=1)
        return total
