"""A robot's progress as the host view shows it: reward counts, recent rewards, learning curve.

:class:`Progress` is built once from the store's log (:meth:`Progress.from_log`: the
robot's applied rewards per label and its newest utterance rows) and then follows the tick
loop's events (:meth:`Progress.on_event`, a listener of
:class:`~babbler.brain.session.TeachingSession`). The curve is the reward balance (good
minus bad, applied and not undone, over all the robot's sessions) after each tick, with the
distance to the target when a synthetic teacher judged the tick's utterance. The live
server and the host view's rows of robots that are not open both read it: the curve has
one definition.
"""

from __future__ import annotations

from collections import Counter, deque
from collections.abc import Iterable, Mapping
from typing import Any

from babbler.brain.brain import RewardOutcome, TickResult
from babbler.learners.base import LABELS
from babbler.store.records import REWARD_VALUE

__all__ = ["RECENT_REWARDS", "Progress"]

RECENT_REWARDS = 12


class Progress:
    """Counts, recent rewards and curve of one robot (see the module docstring).

    Parameters
    ----------
    points : int
        Curve points kept (the newest).
    before : Mapping[str, int]
        Applied, not undone rewards per label logged before these events (the store's tally).
    """

    def __init__(self, points: int, before: Mapping[str, int] | None = None) -> None:
        if points < 1:
            raise ValueError(f"points must be >= 1, got {points}")
        self.before = Counter({label: int((before or {}).get(label, 0)) for label in LABELS})
        self.counts: Counter[str] = Counter()  # applied rewards of these events, not undone
        self.balance = 0  # of these events
        self.recent: deque[tuple[int, str, str]] = deque(maxlen=RECENT_REWARDS)  # (utterance id, label, status)
        self.curve: deque[tuple[int, int, float | None]] = deque(maxlen=points)  # (tick, balance, distance)
        self.last_distance: float | None = None

    @classmethod
    def from_log(cls, history: Iterable[Mapping[str, Any]], before: Mapping[str, int], points: int) -> "Progress":
        """Progress from the store: ``history`` the robot's utterance rows oldest first (``tick``,
        ``reward``, ``distance``: :meth:`~babbler.store.Store.utterance_history`), ``before`` its tally.

        The balance after each logged tick is today's total minus the rewards of the later ticks.
        """
        progress = cls(points, before)
        rows = list(history)
        balance = progress.total_balance
        points_back = []
        for row in reversed(rows[-points:]):
            points_back.append((int(row["tick"]), balance, row["distance"]))
            balance -= REWARD_VALUE.get(row["reward"] or "", 0)
        progress.curve.extend(reversed(points_back))
        progress.last_distance = next((row["distance"] for row in reversed(rows) if row["distance"] is not None),
                                      None)
        return progress

    @property
    def total_balance(self) -> int:
        """Good minus bad over the whole log."""
        return sum(REWARD_VALUE[label] * (self.before[label] + self.counts[label]) for label in LABELS)

    def on_event(self, event: Any) -> None:
        """Follow one tick loop event (other kinds are ignored)."""
        if isinstance(event, RewardOutcome):
            self.book(event.utterance_id, event.label, event.status)
        elif isinstance(event, TickResult):
            judgement = event.judgement
            distance = None if judgement is None else round(float(judgement.hl_distance), 6)
            if distance is not None:
                self.last_distance = distance
            self.curve.append((event.tick, self.total_balance, distance))

    def book(self, utterance_id: int, label: str, status: str) -> None:
        """A reward's outcome: recent always, counted when applied."""
        self.recent.append((utterance_id, label, status))
        if status == "applied":
            self.balance += REWARD_VALUE[label]
            self.counts[label] += 1

    def undone(self, utterance_id: int, label: str) -> None:
        """An applied reward was undone: out of the counts, marked in the recent rewards."""
        for index in range(len(self.recent) - 1, -1, -1):
            uid, recent_label, status = self.recent[index]
            if uid == utterance_id and status == "applied":
                self.recent[index] = (uid, recent_label, "undone")
                break
        self.balance -= REWARD_VALUE[label]
        self.counts[label] -= 1

    def row(self) -> dict[str, Any]:
        """The host view's part: ``reward_balance``, ``rewards`` per label, ``last_distance``, ``curve``."""
        return {
            "reward_balance": self.total_balance,
            "rewards": {label: self.before[label] + self.counts[label] for label in LABELS},
            "last_distance": self.last_distance,
            "curve": [{"tick": t, "balance": b, "distance": d} for t, b, d in list(self.curve)],
        }
