"""Labelling rules: how a teacher turns the distances it perceives into Good / None / Bad.

A rule sees one number per utterance, the distance in the teacher's own metric, and keeps
its own state; it never sees the learner. Every rule is built from ``D0``, the distance of
the start point (utterance 0), and has ``judge(distance) -> label``, ``state_dict`` and
``load_state_dict``.

- ``"st1"`` — :class:`~babbler.teachers.judge.TriStateJudge`, ST-1's halving bar (Joshi 2003 §5.1.3).
- ``"comparative"`` — :class:`ComparativeRule`: better / worse than the previous utterance
  by more than a just-noticeable difference, as people reward relative to the learner's
  current behaviour (MacGlashan et al. 2017, COACH) and cannot hear smaller changes
  (Kewley-Port & Watson 1994).
- ``"best_so_far"`` — :class:`BestSoFarRule`: praise only a new best (by a JND), scold a
  step back from the previous utterance; praise grows rarer as the learner improves
  (Thomaz & Breazeal 2008).

:func:`make_rule` builds one by name (:data:`RULES` lists the names).
"""

from __future__ import annotations

import math
from typing import Any

from babbler.teachers.judge import ThreeWayRule, TriStateJudge

DEFAULT_JND = 0.01


class _JNDRule(ThreeWayRule):
    """A rule with a just-noticeable difference: Bad only when worse than ``prev`` by more than it."""

    _FIELDS = {"threshold": float, "prev": float, "goods": int}

    def __init__(self, initial_distance: float, jnd: float = DEFAULT_JND, absolute: bool = False) -> None:
        super().__init__(initial_distance)
        jnd = float(jnd)
        if not math.isfinite(jnd) or jnd < 0:
            raise ValueError(f"jnd must be a finite number >= 0, got {jnd!r}")
        if not isinstance(absolute, bool):
            raise TypeError(f"absolute must be a bool, got {type(absolute).__name__}")
        self.threshold = jnd if absolute else jnd * self.prev


class ComparativeRule(_JNDRule):
    """Good if ``D < prev - jnd``, Bad if ``D > prev + jnd``, None otherwise; then ``prev <- D``.

    Parameters
    ----------
    initial_distance : float >= 0
        ``D0``; ``prev`` starts there.
    jnd : float >= 0, default 0.01
        The just-noticeable difference: a fraction of ``D0``, or a distance if ``absolute``.
    absolute : bool, default False
    """

    def _praises(self, distance: float) -> bool:
        return distance < self.prev - self.threshold


class BestSoFarRule(_JNDRule):
    """Good if ``D < best - jnd`` (then ``best <- D``), else Bad if ``D > prev + jnd``, else None; ``prev <- D``.

    ``best`` is the standard the teacher holds: ``D0`` at first, then the distance of the
    last utterance it praised (improvements smaller than the JND add up until one beats it).
    Parameters as :class:`ComparativeRule`.
    """

    _FIELDS = {**_JNDRule._FIELDS, "best": float}

    def __init__(self, initial_distance: float, jnd: float = DEFAULT_JND, absolute: bool = False) -> None:
        super().__init__(initial_distance, jnd, absolute)
        self.best = self.prev

    def _praises(self, distance: float) -> bool:
        if distance < self.best - self.threshold:
            self.best = distance
            return True
        return False


RULES: dict[str, type] = {"st1": TriStateJudge, "comparative": ComparativeRule, "best_so_far": BestSoFarRule}


def make_rule(name: str, initial_distance: float, **options: Any) -> Any:
    """The rule ``name`` (a key of :data:`RULES`) started at ``D0 = initial_distance``; ``options`` go to it."""
    if name not in RULES:
        raise ValueError(f"unknown rule {name!r}; choose one of {', '.join(RULES)}")
    if name == "st1" and options:
        raise ValueError(f"the st1 rule takes no options, got {sorted(options)}")
    return RULES[name](initial_distance, **options)
