"""The homing test: is the learned point better with its stray controls back at the start?

A robot's learner starts at its rest posture with a *babbling prior* (most of each
control's prior mass within a window around the start; :mod:`babbler.brain.babbling`).
A teacher who judges by ear does not judge coordinates separately: far from the vowel,
a breathier voice can sound *closer* (at the rest posture, /e/ under the listening teacher:
ag +0.3 gives 0.77 of the start distance, ap +0.3 0.86). Early answers push the glottal
controls, and in measured runs f0 and ps, out of their windows; once the resonances are
right, the answers on any one of them say "stay" (a valley a one-coordinate move cannot
leave; measured in the default learner's docstring). What it takes is one joint move:
every stray control back at once.

The test compares the estimate ``E`` with its *homed* version ``H`` (``E`` with every
control outside its window set back to the start) in three utterances, ``E, H, E``: it
passes when ``H`` after ``E`` is not worse (None or Good) *and* ``E`` after ``H`` is worse
(Bad). Under a channel of error ``e`` (ST-1's) a wrong pass needs both answers wrong,
probability ``e · e/2`` (0.03 at 25 %, where one answer would be wrong with ``e``); a right
one passes with ``(1 - e/2)(1 - e)`` (0.66).
On a pass the learner forgets what the stray controls were told (their posteriors go back
to the prior). The tests come every ``interval`` utterances; a failed test doubles the
interval, so a target that really lies outside the windows costs a few tests in all.
"""

from __future__ import annotations

from typing import Any

import numpy as np

# A failed test doubles the interval up to this factor of the initial one.
_MAX_BACKOFF = 64


class HomingTest:
    """The test's state machine (stage 0: waiting; 1, 2, 3: ``E``, ``H``, ``E`` pending).

    Parameters
    ----------
    start : (dim,) the start point (the rest posture)
    width : (dim,) half-widths of the windows around ``start``
    every : int >= 1, the first interval between tests, in utterances
    """

    def __init__(self, start: np.ndarray, width: np.ndarray, every: int) -> None:
        if int(every) < 1:
            raise ValueError(f"homing interval must be >= 1 utterance, got {every!r}")
        self.start = np.asarray(start, dtype=np.float64)
        self.width = np.asarray(width, dtype=np.float64)
        self.every = int(every)
        self.interval = self.every
        self.since = 0
        self.stage = 0
        self.estimate: np.ndarray | None = None
        self.home: np.ndarray | None = None
        self.home_label: str | None = None

    def propose(self, estimate: np.ndarray) -> np.ndarray | None:
        """The test's next utterance (starting a test if one is due and ``estimate`` (dim,) has stray
        controls), or None."""
        if self.stage == 0:
            stray = np.abs(estimate - self.start) > self.width
            if self.since < self.interval or not stray.any():
                return None
            self.estimate = np.asarray(estimate, dtype=np.float64).copy()
            self.home = np.where(stray, self.start, self.estimate)
            self.stage = 1
        return (self.home if self.stage == 2 else self.estimate).copy()

    def observe(self, label: str | None) -> np.ndarray | None:
        """The label of the last utterance; returns the stray controls' indices when a test passes."""
        if self.stage == 0:
            self.since += 1
            return None
        if self.stage == 1:
            self.stage = 2
            return None
        if self.stage == 2:
            self.home_label = label
            self.stage = 3
            return None
        passed = self.home_label in ("none", "good") and label == "bad"
        stray = np.flatnonzero(self.home != self.estimate)
        heard = self.home_label is not None and label is not None
        if passed:
            self.interval = self.every
        elif heard:   # a silent teacher is no evidence: retry at the same interval
            self.interval = min(2 * self.interval, _MAX_BACKOFF * self.every)
        self.stage, self.since, self.home_label = 0, 0, None
        self.estimate = self.home = None
        return stray if passed else None

    def state_dict(self) -> dict[str, Any]:
        return {"interval": self.interval, "since": self.since, "stage": self.stage,
                "estimate": None if self.estimate is None else self.estimate.copy(),
                "home": None if self.home is None else self.home.copy(), "home_label": self.home_label}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        stage = int(state["stage"])
        if stage not in (0, 1, 2, 3) or (stage > 0 and (state["estimate"] is None or state["home"] is None)):
            raise ValueError(f"homing state is inconsistent (stage {stage!r})")
        self.interval = int(state["interval"])
        self.since = int(state["since"])
        self.stage = stage
        self.estimate = None if state["estimate"] is None else np.asarray(state["estimate"], dtype=np.float64).copy()
        self.home = None if state["home"] is None else np.asarray(state["home"], dtype=np.float64).copy()
        label = state["home_label"]
        if label not in (None, "good", "none", "bad"):
            raise ValueError(f"homing state has an unknown label {label!r}")
        self.home_label = label
