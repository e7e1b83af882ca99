"""The episode so far, as growable arrays: utterances, heard labels, which labels were cuts.

Bounded: the learner replays the episode only while it holds at most ``limit`` utterances
(its ``max_history``), so the arrays stop growing there — later utterances are counted in
:attr:`History.size` and not stored. A learner taught for hours keeps a fixed footprint.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from babbler.learners.bisection.replay import CODES


class History:
    """Utterance 0 (the start) and every later utterance with its heard label, up to ``limit`` of them.

    Parameters
    ----------
    start : (dim,) the start point, utterance 0
    limit : int >= 1 or None
        Store the first ``limit`` utterances (and their labels) only; None stores them all.
        :attr:`size` counts every utterance; the views hold ``min(size, limit)`` of them.
    """

    def __init__(self, start: np.ndarray, limit: int | None = None) -> None:
        if limit is not None and int(limit) < 1:
            raise ValueError(f"limit must be >= 1 or None, got {limit!r}")
        self.limit = None if limit is None else int(limit)
        capacity = self._bounded(64)
        self._utterances = np.empty((capacity, len(start)))
        self._utterances[0] = start
        self._spoken = np.empty(capacity, dtype=np.int64)
        self._factorised = np.empty(capacity, dtype=bool)
        self.size = 0

    def _bounded(self, capacity: int) -> int:
        """``capacity`` rows, but never more than the start and ``limit`` utterances need."""
        return capacity if self.limit is None else min(capacity, self.limit + 1)

    @property
    def stored(self) -> int:
        """How many utterances (after the start) the arrays hold: ``min(size, limit)``."""
        return self.size if self.limit is None else min(self.size, self.limit)

    def append(self, x: np.ndarray, label: str | None, factorised: bool) -> None:
        """Record utterance ``x`` (dim,), its heard ``label`` and whether the factorised posterior used it.

        Past ``limit`` stored utterances it only counts them.
        """
        if self.limit is not None and self.size >= self.limit:
            self.size += 1
            return
        if self.size + 2 > len(self._spoken):
            capacity = self._bounded(2 * len(self._spoken))
            self._utterances = _grown(self._utterances, capacity)
            self._spoken = _grown(self._spoken, capacity)
            self._factorised = _grown(self._factorised, capacity)
        self._utterances[self.size + 1] = x
        self._spoken[self.size] = CODES[label]
        self._factorised[self.size] = factorised
        self.size += 1

    @property
    def utterances(self) -> np.ndarray:
        """(stored + 1, dim) view: the start, then the stored utterances."""
        return self._utterances[:self.stored + 1]

    @property
    def spoken(self) -> np.ndarray:
        """(stored,) view: label codes (see :data:`~babbler.learners.bisection.replay.CODES`)."""
        return self._spoken[:self.stored]

    @property
    def factorised(self) -> np.ndarray:
        """(stored,) view: True where the label was used as an axis-aligned cut."""
        return self._factorised[:self.stored]

    def state_dict(self) -> dict[str, Any]:
        """Plain-value state (arrays, and ``size`` when utterances beyond the stored ones were counted)."""
        state: dict[str, Any] = {"utterances": self.utterances.copy(), "spoken": self.spoken.copy(),
                                 "factorised": self.factorised.copy()}
        if self.size != self.stored:
            state["size"] = self.size
        return state

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict` (a state saved unbounded is cut to ``limit``)."""
        utterances = np.asarray(state["utterances"], dtype=np.float64)
        spoken = np.asarray(state["spoken"], dtype=np.int64)
        factorised = np.asarray(state["factorised"], dtype=bool)
        if utterances.ndim != 2 or len(utterances) != len(spoken) + 1 or len(spoken) != len(factorised):
            raise ValueError("history state has inconsistent lengths")
        size = int(state.get("size", len(spoken)))
        if size < len(spoken):
            raise ValueError("history state counts fewer utterances than it stores")
        stored = len(spoken) if self.limit is None else min(len(spoken), self.limit)
        if size > stored:  # counted beyond what it stores (saved bounded): store no more than that
            self.limit = stored
        capacity = self._bounded(max(64, 2 * (stored + 1)))
        self._utterances = np.empty((capacity, utterances.shape[1]))
        self._utterances[:stored + 1] = utterances[:stored + 1]
        self._spoken = np.empty(capacity, dtype=np.int64)
        self._spoken[:stored] = spoken[:stored]
        self._factorised = np.empty(capacity, dtype=bool)
        self._factorised[:stored] = factorised[:stored]
        self.size = size


def _grown(array: np.ndarray, capacity: int) -> np.ndarray:
    """``array`` copied into a new one of ``capacity`` rows (the new rows uninitialised)."""
    grown = np.empty((capacity, *array.shape[1:]), dtype=array.dtype)
    grown[:len(array)] = array
    return grown
