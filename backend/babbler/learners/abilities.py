"""Optional learner abilities, declared as :class:`typing.Protocol` classes.

A learner that has an ability subclasses its Protocol explicitly (``class HCGS(Learner,
CrossContextQueue)``); callers test it with ``isinstance``, never with ``getattr``.
:func:`babbler.learners.check.check_learner` refuses a learner that has only part of an
ability's members, or all of them without declaring it.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

__all__ = ["ABILITIES", "CrossContextQueue", "PrototypeKey"]

PrototypeKey = tuple[int, int]


@runtime_checkable
class CrossContextQueue(Protocol):
    """The prototype updating queue across contexts (Joshi 2003, §5.2.5, eq. 5.19).

    The brain keeps the keys of the prototypes its contexts' learners uttered last and
    carries a rewarded prototype's fresh value along them (``Brain._feedback``).
    """

    @property
    def last_prototype(self) -> PrototypeKey | None:
        """Key of the prototype that absorbed the last uttered action, or None before any feedback."""

    def prototype_value(self, key: PrototypeKey) -> float | None:
        """Value of the prototype ``key``, or None if the key is stale."""

    def propagate(self, key: PrototypeKey, upstream: float) -> float | None:
        """Move the value of ``key`` towards ``upstream`` (eq. 5.19); the new value, or None if stale."""


# Every optional ability a learner may declare; check_learner checks each of them.
ABILITIES: tuple[type, ...] = (CrossContextQueue,)
