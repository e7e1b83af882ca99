"""Brain utterance id -> store row id, in fixed memory: which logged utterance a reward names."""

from __future__ import annotations

from collections.abc import Iterable, Iterator, MutableMapping

import numpy as np

__all__ = ["UTTERANCE_ROWS_KEPT", "UtteranceRows"]

UTTERANCE_ROWS_KEPT = 8192  # newest brain-id -> store row entries a session keeps (rewards name recent ones)
_EMPTY = np.iinfo(np.int64).min


class UtteranceRows(MutableMapping[int, int]):
    """Brain utterance id -> store utterance row id, for the newest ``capacity`` utterances.

    A ring of two preallocated int64 arrays (written through, so resident from the start),
    slot ``id % capacity``: the brain's ids count up one by one, so a new id overwrites the
    one ``capacity`` utterances older — the oldest. Memory is fixed (16 bytes an entry) where a
    dict grew by ~0.1 KB an utterance until it was cut at each checkpoint. Iteration and
    :meth:`items` go oldest (smallest id) first.
    """

    def __init__(self, entries: Iterable[tuple[int, int]] = (), capacity: int = UTTERANCE_ROWS_KEPT) -> None:
        if capacity < 1:
            raise ValueError(f"capacity must be >= 1, got {capacity}")
        self._ids = np.full(capacity, _EMPTY, dtype=np.int64)
        self._rows = np.full(capacity, _EMPTY, dtype=np.int64)
        for uid, row in entries:
            self[uid] = row

    def __getitem__(self, uid: int) -> int:
        slot = int(uid) % len(self._ids)
        if int(self._ids[slot]) != int(uid) or int(uid) == _EMPTY:
            raise KeyError(uid)
        return int(self._rows[slot])

    def __setitem__(self, uid: int, row: int) -> None:
        slot = int(uid) % len(self._ids)
        self._ids[slot] = int(uid)
        self._rows[slot] = int(row)

    def __delitem__(self, uid: int) -> None:
        self[uid]  # KeyError when absent
        slot = int(uid) % len(self._ids)
        self._ids[slot] = self._rows[slot] = _EMPTY

    def _order(self) -> np.ndarray:
        slots = np.flatnonzero(self._ids != _EMPTY)
        return slots[np.argsort(self._ids[slots], kind="stable")]

    def __iter__(self) -> Iterator[int]:
        return iter(self._ids[self._order()].tolist())

    def __len__(self) -> int:
        return int(np.count_nonzero(self._ids != _EMPTY))

    def items(self) -> list[tuple[int, int]]:  # type: ignore[override]
        """(utterance id, row) pairs, oldest first (a list: cheap at every checkpoint)."""
        order = self._order()
        return list(zip(self._ids[order].tolist(), self._rows[order].tolist()))
