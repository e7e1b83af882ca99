"""What the teacher's labels say: a label channel learned online.

Every teacher a learner may meet — ST-1's halving bar, a person comparing with the last sound,
a best-so-far critic, a listener with a just-noticeable difference — answers an utterance
``x`` heard after ``p``. Whatever its rule, its answer depends on whether ``x`` sounded
closer to what it wants than ``p`` did, or about the same. So the learner reads every label
through one 3 x 3 table ``C[bin, label] = P(label | bin)``, ``bin`` being "closer" (row 0),
"about the same" (row 1: within the teacher's just-noticeable difference) or "farther"
(row 2), and learns that table from the labels themselves, as Dawid & Skene (1979, Applied
Statistics 28) learn an annotator's confusion matrix by EM: the E-step is the posterior
probability of each past comparison's bin (:mod:`.particles`), the M-step the Dirichlet-smoothed
counts below.

So the same learner finds out that a None means "not farther" to ST-1 but "about the same"
to a comparative teacher, how often a teacher errs, and that some people say Good more than
Bad — none of which it is told.
"""

from __future__ import annotations

import numpy as np

# Label order of the table's columns (matches babbler.learners.base.LABELS).
LABEL_INDEX: dict[str, int] = {"good": 0, "none": 1, "bad": 2}

# Prior pseudo-counts: the one thing assumed of every teacher is that Good leans to "closer",
# Bad to "farther" and None to "about the same". Each row holds 6 pseudo-labels, so a dozen
# real comparisons outweigh it.
PRIOR_COUNTS = np.array([[3.0, 2.0, 1.0],
                         [1.0, 4.0, 1.0],
                         [1.0, 2.0, 3.0]])
BINS = 3
# A channel contradicting the comparisons at most this often (error_rate) is a teacher whose labels look
# reliable enough to act on beyond their side: to fit its metric, or to restart a search.
RELIABLE_ERROR_RATE = 0.1
# A Good at least this many times likelier after "closer" than after "about the same" or "farther".
CREDIBLE_ODDS = 2.0


class LabelChannel:
    """The learned table ``P(label | bin)``, shape (3, 3), rows closer / same / farther.

    Parameters
    ----------
    prior_counts : ndarray, shape (3, 3), optional
        Dirichlet pseudo-counts (default :data:`PRIOR_COUNTS`).
    """

    def __init__(self, prior_counts: np.ndarray | None = None) -> None:
        prior = PRIOR_COUNTS if prior_counts is None else np.asarray(prior_counts, dtype=np.float64)
        if prior.shape != (BINS, 3) or not np.all(np.isfinite(prior)) or np.any(prior <= 0):
            raise ValueError(f"prior_counts must be a positive ({BINS}, 3) array, got {prior!r}")
        self.prior = prior.copy()
        self.table = prior / prior.sum(axis=1, keepdims=True)

    def fit(self, labels: np.ndarray, bins: np.ndarray) -> None:
        """M-step: refit from labels (k,) int in {0, 1, 2} and bin probabilities (k, 3), rows summing to 1."""
        counts = self.prior.copy()
        for column in range(3):
            counts[:, column] += bins[labels == column].sum(axis=0)
        self.table = _ordered(counts)

    def information(self, bins: np.ndarray) -> np.ndarray:
        """Mutual information (bits) between a label and the bin, for bin probabilities ``bins`` (..., 3)."""
        bins = np.asarray(bins, dtype=np.float64)
        marginal = bins @ self.table
        h_label = -np.sum(marginal * np.log2(marginal), axis=-1)
        h_rows = -np.sum(self.table * np.log2(self.table), axis=-1)
        return h_label - bins @ h_rows

    def error_rate(self) -> float:
        """The table's rate of contradictions: the mean of P(bad | closer) and P(good | farther)."""
        return float(0.5 * (self.table[0, 2] + self.table[2, 0]))

    def praise_is_credible(self) -> bool:
        """True when a Good is at least :data:`CREDIBLE_ODDS` times likelier after "closer" than after
        "about the same" or "farther": a Good then means progress, not a slip of a noisy teacher."""
        return bool(self.table[0, 0] >= CREDIBLE_ODDS * max(self.table[1, 0], self.table[2, 0]))

    def looks_reliable(self) -> bool:
        """True when :meth:`error_rate` is below :data:`RELIABLE_ERROR_RATE`."""
        return self.error_rate() < RELIABLE_ERROR_RATE


def _ordered(counts: np.ndarray) -> np.ndarray:
    """The (3, 3) table of row-normalised ``counts``, with Good no likelier after "farther" than after
    "closer" and Bad no likelier after "closer" than after "farther".

    EM can settle with a label meaning the opposite side (label switching) after a few slips, and
    under a teacher who seldom says Good (a halving bar) the Good column of the two rows is nearly
    equal, so a few slips reverse it. The one thing assumed of a teacher forbids a reversal: a
    column that breaks it gets one value in both rows (their count-weighted mean: the constrained
    fit of that column, as in isotonic regression), the rows' other entries rescaled to sum to 1.
    So a reversed Good says nothing about the side while Bad keeps what it says, and the reverse.
    """
    totals = counts.sum(axis=1)
    table = counts / totals[:, None]
    for column, reversed_ in ((0, table[0, 0] < table[2, 0]), (2, table[0, 2] > table[2, 2])):
        if not reversed_:
            continue
        shared = (counts[0, column] + counts[2, column]) / (totals[0] + totals[2])
        for row in (0, 2):
            rest = 1.0 - table[row, column]
            others = [c for c in range(3) if c != column]
            table[row, others] *= (1.0 - shared) / rest
            table[row, column] = shared
    return table
