"""The tri-state labelling rule shared by every distance-judging teacher.

Joshi (2003, §5.1.3) splits rewards into an *absolute* ``Good`` ("close enough at
this level", after which the step size may shrink) and *relative* ``Bad`` / ``None``
("worse than" / "not worse than the previous attempt"). ST-1 makes that exact
(``/work/shared/reference/st1.md``): with ``D`` the distance of an utterance,

1. ``"good"`` if ``D <= bar``, and then ``bar <- bar / 2``;
2. ``"bad"`` if ``D > prev``;
3. ``"none"`` otherwise;

then ``prev <- D`` whatever the label. The judge starts with ``prev = D0`` (the start
point counts as utterance 0) and ``bar = D0 / 2``. It only sees distances, so any
teacher (Euclidean ST-1, a listening teacher comparing ear features) reuses it.
"""

from __future__ import annotations

import math
from typing import Any


def check_distance(name: str, value: float) -> float:
    """``value`` as a float; ValueError unless it is finite and >= 0."""
    value = float(value)
    if not math.isfinite(value) or value < 0:
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return value


class ThreeWayRule:
    """The shape of every tri-state rule: Good if :meth:`_praises`, else Bad if ``D > prev + threshold``, else None.

    ``prev <- D`` after every label. Subclasses define :meth:`_praises` (which may update
    their own standard) and list their plain state in ``_FIELDS`` (name -> type).
    """

    _FIELDS: dict[str, type] = {"prev": float, "goods": int}
    threshold = 0.0

    def __init__(self, initial_distance: float) -> None:
        self.prev = check_distance("initial_distance", initial_distance)
        self.goods = 0

    def _praises(self, distance: float) -> bool:
        raise NotImplementedError

    def judge(self, distance: float) -> str:
        """The true label of an utterance at ``distance`` (same metric as ``D0``); updates the state."""
        distance = check_distance("distance", distance)
        if self._praises(distance):
            label = "good"
            self.goods += 1
        elif distance > self.prev + self.threshold:
            label = "bad"
        else:
            label = "none"
        self.prev = distance
        return label

    def state_dict(self) -> dict[str, Any]:
        """Plain-value state: the fields named in ``_FIELDS``."""
        return {name: getattr(self, name) for name in self._FIELDS}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict`."""
        for name, kind in self._FIELDS.items():
            setattr(self, name, kind(state[name]))


class TriStateJudge(ThreeWayRule):
    """Exact Good/Bad/None judge with ST-1's bar/prev state.

    Parameters
    ----------
    initial_distance : float >= 0
        ``D0``, the distance of the start point (utterance 0) in the teacher's own metric.

    Attributes
    ----------
    bar : float
        Current Good threshold (``D0 / 2`` halved once per Good).
    prev : float
        Distance of the previous utterance.
    goods : int
        Number of Good labels given so far.
    """

    _FIELDS = {"bar": float, "prev": float, "goods": int}

    def __init__(self, initial_distance: float) -> None:
        super().__init__(initial_distance)
        self.bar = self.prev / 2.0

    def _praises(self, distance: float) -> bool:
        if distance <= self.bar:
            self.bar /= 2.0
            return True
        return False
