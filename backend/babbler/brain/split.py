"""When one context holds two sounds: the two running centres of what is filed under it, and when to split.

The IHDR tree files a request under the nearest prototype within δ and moves that prototype
to the running mean of what it absorbs (:mod:`babbler.memory.tree`). Two sounds more than δ
apart can then share one prototype: the second arrived within δ of the first (the
normaliser's scales were younger, or it fell on the near side), the prototype moved to
between them, and from there both lie within δ of it. One learner then answers two
requests — a teacher's /e/ and /ae/ in one context, one learner pulled two ways by their
rewards, and neither vowel learned for good.

:class:`TwoSounds` keeps, per context, up to two running centres of its requests (a
sequential two-means, MacQueen 1967): the first request starts one; a request farther than
δ / 2 from it starts the second; every later request moves the nearer centre. When both
centres have absorbed at least :data:`MIN_REQUESTS` requests and lie more than δ apart — by
the tree's own rule two sounds — the context is split: the second sound becomes a new
prototype with a learner of its own, the first keeps the context and its learner. Nothing
here reads rewards; the split only applies δ to the sounds as they are now.
"""

from __future__ import annotations

from typing import Any

import numpy as np

MIN_REQUESTS = 5
# The centres follow the newest requests: their running means weigh the last CENTRE_MEMORY alike.
CENTRE_MEMORY = 20
# A saved count above this is refused (a brain that old would have ticked for 30 000 years).
MAX_COUNT = 10**12


class TwoSounds:
    """Up to two running centres (m, dim) of one context's requests, m <= 2, and their counts.

    Parameters
    ----------
    dim : int
        Context dimension (725).

    Notes
    -----
    The centres are held in float32, as the tree holds its prototypes, so that a saved brain
    restores them bit for bit and a resumed session splits where the first run did.
    """

    def __init__(self, dim: int) -> None:
        self.centres = np.zeros((0, int(dim)), dtype=np.float32)
        self.counts = np.zeros(0, dtype=np.int64)

    def observe(self, x: np.ndarray, delta: float) -> None:
        """File request ``x`` (dim,), normalised: start a centre with it, or move the nearer one."""
        x = np.asarray(x, dtype=np.float64)
        gaps = np.linalg.norm(self.centres.astype(np.float64) - x[None], axis=1)
        if len(self.centres) == 0 or (len(self.centres) == 1 and gaps[0] > delta / 2):
            self.centres = np.vstack([self.centres, x[None].astype(np.float32)])
            self.counts = np.append(self.counts, 1)
            return
        nearest = int(np.argmin(gaps))
        self.counts[nearest] += 1
        centre = self.centres[nearest].astype(np.float64)
        self.centres[nearest] = centre + (x - centre) / min(int(self.counts[nearest]), CENTRE_MEMORY)

    def holds_two(self, delta: float) -> bool:
        """True when both centres have :data:`MIN_REQUESTS` requests and lie more than ``delta`` apart."""
        return (len(self.centres) == 2 and int(self.counts.min()) >= MIN_REQUESTS
                and float(np.linalg.norm(self.centres[0].astype(np.float64) - self.centres[1])) > delta)

    def split_off(self) -> np.ndarray:
        """Remove the second centre and return it (dim,); the context keeps the first."""
        second = self.centres[1].astype(np.float64)
        self.centres, self.counts = self.centres[:1].copy(), self.counts[:1].copy()
        return second

    def state_dict(self) -> dict[str, Any]:
        """``{"centres": (m, dim) float32, "counts": (m,) int64}``, plain values."""
        return {"centres": self.centres.copy(), "counts": self.counts.copy()}

    @classmethod
    def from_state_dict(cls, state: Any, dim: int) -> "TwoSounds":
        """Inverse of :meth:`state_dict`; ValueError on anything but up to two finite centres with counts >= 1."""
        if not isinstance(state, dict) or set(state) != {"centres", "counts"}:
            raise ValueError("a context's sound centres must be a mapping with 'centres' and 'counts'")
        centres = np.asarray(state["centres"])
        counts = np.asarray(state["counts"])
        good_centres = (centres.dtype == np.float32 and centres.ndim == 2 and centres.shape[1] == dim
                        and len(centres) <= 2 and bool(np.all(np.isfinite(centres))))
        good_counts = (counts.shape == (len(centres),) and counts.dtype.kind in "iu"
                       and bool(np.all((counts >= 1) & (counts <= MAX_COUNT))))
        if not (good_centres and good_counts):
            raise ValueError(f"a context's sound centres must be up to 2 finite float32 ({dim},) rows, "
                             f"counts in [1, {MAX_COUNT}]")
        sounds = cls(dim)
        sounds.centres, sounds.counts = centres, counts.astype(np.int64)
        return sounds
