"""A teaching session with a synthetic teacher: the robot's ticks on a clock, logged durably.

The session owns the *air*: in each second at most one voice sounds — the robot's own
utterance (after a tick where it spoke) or the teacher's prompt (whenever the robot was
silent). At tick ``t`` the brain hears the air of the last second; rewards scheduled for
times ``<= now`` are delivered before the tick, in arrival order.

Clock and pacing:

- ``continuous`` (the thesis's fixed ticks): a tick every ``tick_seconds``;
- ``turn-taking``: after an utterance the robot waits for its reward, at most
  ``turn_timeout`` seconds, and ticks again as soon as the reward is in (never sooner than
  the end of its own utterance).
- ``realtime`` sleeps until each tick's time; otherwise (fast mode, for headless runs and
  tests) the clock is virtual and nothing waits.

Durability: every tick and every reward is committed to the store as it happens, and a
checkpoint (brain + teacher + session state) is written every ``checkpoint_every`` ticks.
:meth:`TeachingSession.resume` loads the newest checkpoint and replays the logged ticks
after it — deterministic recomputation, checked against the log — so a killed process
loses at most the tick that was in flight.
"""

from __future__ import annotations

import heapq
import math
import time
from collections.abc import Iterable, Iterator, MutableMapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from babbler.brain.brain import Brain, TickResult
from babbler.store import Store, TickRecord
from babbler.teachers.vowel_teachers import Judgement, Teacher

PACINGS = ("continuous", "turn-taking")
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


@dataclass(frozen=True)
class Pacing:
    """How ticks follow each other.

    Attributes:
        mode: "continuous" or "turn-taking".
        tick_seconds: seconds between ticks (0.1 to 5; the thesis used 1).
        turn_timeout: turn-taking only: longest wait for a reward after an utterance (s).
        realtime: sleep until each tick (False = fast, virtual clock).
    """

    mode: str = "continuous"
    tick_seconds: float = 1.0
    turn_timeout: float = 4.0
    realtime: bool = False

    def __post_init__(self) -> None:
        if self.mode not in PACINGS:
            raise ValueError(f"pacing must be one of {PACINGS}, got {self.mode!r}")
        if not (0.1 <= self.tick_seconds <= 5.0):
            raise ValueError(f"tick_seconds must be between 0.1 and 5, got {self.tick_seconds}")
        if not (math.isfinite(self.turn_timeout) and self.turn_timeout > 0):
            raise ValueError(f"turn_timeout must be > 0 seconds, got {self.turn_timeout}")


@dataclass(frozen=True)
class DeliveredReward:
    """A scheduled reward handed to the brain: what it named, when it arrived, where it went."""

    utterance_id: int
    label: str
    arrival: float
    status: str
    context_id: int | None


@dataclass(frozen=True)
class TickReport:
    """One tick as seen from outside: the brain's result, the teacher's judgement, the time.

    ``rewards`` are the teacher's rewards delivered just before this tick, in order.
    """

    now: float
    result: TickResult
    judgement: Judgement | None
    utterance_row: int
    rewards: tuple[DeliveredReward, ...] = ()


@dataclass
class TeachingSession:
    """Drives a brain with a synthetic teacher, logging to a store.

    Use :meth:`start` for a new session or :meth:`resume` after a crash.
    ``checkpoint_every`` 0 leaves checkpoints to the caller.
    """

    brain: Brain
    teacher: Teacher
    store: Store
    robot_id: int
    session_id: int
    pacing: Pacing = field(default_factory=Pacing)
    checkpoint_every: int = 25
    now: float = 0.0
    air: np.ndarray | None = None
    air_is_self: bool = False
    air_cue: np.ndarray | None = None
    rewards: list[tuple[float, int, int, str]] = field(default_factory=list)  # heap: (time, seq, utterance, label)
    reward_seq: int = 0
    utterance_rows: MutableMapping[int, int] = field(default_factory=UtteranceRows)  # brain id -> store row id
    replay: list[Any] = field(default_factory=list)  # logged ticks still to recompute (resume)

    # --------------------------------------------------------------- running
    def step(self) -> TickReport:
        """Run one tick: deliver due rewards, hear the last second, act, let the teacher react."""
        if self.pacing.realtime:
            time.sleep(max(0.0, self.now - self._wall_now()))
        delivered = self._deliver_due_rewards()
        ear = self._hear()
        result = self.brain.tick(ear, self.now, hearing_self=self.air_is_self)
        judgement = None
        if result.action is not None:
            audio = self.brain.body.utter(result.action, seed=result.utterance_id)
            judgement = self.teacher.judge(result.action, audio, context=result.context_id)
            self.air, self.air_is_self, self.air_cue = audio, self.teacher.ear_on, None
            if judgement.label is not None:
                arrival = self.now + self.brain.body.utterance_seconds + judgement.delay
                heapq.heappush(self.rewards, (arrival, self.reward_seq, result.utterance_id, judgement.label))
                self.reward_seq += 1
        if result.action is None or not self.teacher.ear_on:
            # With the ear off (stage 1) the robot cannot hear itself: the teacher's cue is
            # the whole context, shown every tick.
            prompt = self.teacher.prompt()
            self.air, self.air_is_self, self.air_cue = prompt.audio, False, prompt.cue
        row = self._log_tick(result, judgement)
        if result.utterance_id is not None:
            self.utterance_rows[result.utterance_id] = row
        report = TickReport(self.now, result, judgement, row, tuple(delivered))
        self.now = self._next_tick_time(result)
        if self.checkpoint_every and self.brain.tick_count % self.checkpoint_every == 0:
            self.checkpoint()
        return report

    def _wall_now(self) -> float:
        if not hasattr(self, "_wall_origin"):
            self._wall_origin = time.monotonic() - self.now
        return time.monotonic() - self._wall_origin

    def _hear(self) -> np.ndarray:
        """(715,) what the brain hears: rounded to float32, as the log keeps it, so that a replay
        of the logged contexts (the live server's restore) recomputes the very same ticks."""
        body = self.brain.body
        if not self.teacher.ear_on:
            ear = self.air_cue if self.air_cue is not None else body.silence_features
        elif self.air is None:
            ear = body.silence_features
        else:
            ear = body.hear(self.air, body.sample_rate)
        return np.asarray(ear, dtype=np.float32).astype(np.float64)

    def _deliver_due_rewards(self) -> list[DeliveredReward]:
        delivered = []
        while self.rewards and self.rewards[0][0] <= self.now:
            arrival, _, utterance_id, label = heapq.heappop(self.rewards)
            outcome = self.brain.reward(utterance_id, label, arrival)
            delivered.append(DeliveredReward(utterance_id, label, arrival, outcome.status, outcome.context_id))
            row = self.utterance_rows.get(utterance_id)
            if row is not None and not any(r.received_at == arrival for r in self.store.rewards_for(row)):
                self.store.record_reward(row, label, source=self.teacher.name, received_at=arrival,
                                         applied=outcome.status == "applied",
                                         note=None if outcome.status == "applied" else outcome.status)
        return delivered

    def _next_tick_time(self, result: TickResult) -> float:
        if self.pacing.mode == "continuous" or result.action is None:
            return self.now + self.pacing.tick_seconds
        earliest = self.now + max(self.pacing.tick_seconds, self.brain.body.utterance_seconds)
        latest = self.now + max(self.pacing.turn_timeout, self.pacing.tick_seconds)
        mine = [t for t, _, uid, _ in self.rewards if uid == result.utterance_id]
        return min(max(earliest, mine[0]) if mine else latest, latest)

    def _log_tick(self, result: TickResult, judgement: Judgement | None) -> int:
        """Commit the tick; while resuming, check the recomputed tick against the log instead."""
        if not self.replay:
            return self.store.record_tick(self._tick_record(result, judgement))
        logged = self.replay.pop(0)
        same_action = (logged.action is None and result.action is None) or (
            logged.action is not None and result.action is not None and np.array_equal(logged.action, result.action))
        if logged.tick != result.tick or not same_action:
            raise RuntimeError(f"resume diverged from the log at tick {logged.tick}: the run is not reproducible")
        return logged.id

    def _tick_record(self, result: TickResult, judgement: Judgement | None) -> TickRecord:
        body = self.brain.body
        return TickRecord(
            session_id=self.session_id,
            robot_id=self.robot_id,
            tick=result.tick,
            context_id=result.context_id,
            is_new_context=result.is_new_context,
            context=result.raw_context,
            action=result.action,
            hl=None if result.action is None else body.hl_values(result.action),
            teacher=self.teacher.name,
            target=judgement.vowel if judgement else None,
            distance=judgement.hl_distance if judgement else None,
            created_at=self.now,
        )

    # ----------------------------------------------------------- durability
    def state_dict(self) -> dict[str, Any]:
        """Session state beyond the brain (clock, air, scheduled rewards), as plain values."""
        return {
            "now": self.now,
            "air": self.air,
            "air_is_self": self.air_is_self,
            "air_cue": self.air_cue,
            "rewards": [list(entry) for entry in self.rewards],
            "reward_seq": self.reward_seq,
            "utterance_rows": [[uid, row] for uid, row in self.utterance_rows.items()],
        }

    def checkpoint(self) -> None:
        """Write brain, teacher and session state to the store (one transaction)."""
        self.store.save_checkpoint(self.robot_id, self.brain.tick_count, {
            "brain": self.brain.state_dict(),
            "teacher": self.teacher.state_dict(),
            "session": self.state_dict(),
            "session_id": self.session_id,
        })
        self.store.update_robot_stats(self.robot_id, ticks=self.brain.tick_count, contexts=len(self.brain.learners))

    def _load_session_state(self, state: dict[str, Any]) -> None:
        self.now = float(state["now"])
        self.air = state["air"]
        self.air_is_self = bool(state["air_is_self"])
        self.air_cue = state["air_cue"]
        self.rewards = [(float(t), int(s), int(u), str(l)) for t, s, u, l in state["rewards"]]
        heapq.heapify(self.rewards)
        self.reward_seq = int(state["reward_seq"])
        self.utterance_rows = UtteranceRows((int(uid), int(row)) for uid, row in state["utterance_rows"])


def resume_session(session: TeachingSession, checkpoint_tree: dict[str, Any], logged_ticks: list[Any]) -> int:
    """Bring a freshly built ``session`` to where the killed one stopped; returns ticks replayed.

    ``checkpoint_tree`` is what :meth:`TeachingSession.checkpoint` saved; ``logged_ticks`` are
    the store's rows of the ticks logged after it, in order. They are recomputed (the whole
    run is deterministic) and checked against the log, without writing them again.
    """
    session.brain = Brain.from_state_dict(checkpoint_tree["brain"])
    session.teacher.body = session.brain.body
    session.teacher.load_state_dict(checkpoint_tree["teacher"])
    session._load_session_state(checkpoint_tree["session"])
    session.replay = list(logged_ticks)
    replayed = 0
    while session.replay:
        session.step()
        replayed += 1
    return replayed
