"""The robot's one tick loop: a brain, a teacher, one clock, one pacing rule, logged durably.

Every teacher — synthetic (:mod:`babbler.teachers.vowel_teachers`) or the person at the
page (:mod:`babbler.teachers.human`) — is a :class:`~babbler.teachers.port.RobotTeacher`,
and ``babbler train``, the benchmarks and the live server all drive this same loop.

One tick at time ``now`` (:meth:`TeachingSession.step`):

1. the teacher's rewards that arrived by ``now`` are delivered, in arrival order
   (:meth:`Brain.reward`), each committed to the store;
2. the brain hears the *air* of the last second — the robot's own utterance after a tick
   where it spoke (when the teacher's ear is on), else the teacher's prompt — and ticks;
3. an utterance is rendered once and heard by the teacher (``hear``); when the robot was
   silent, or the teacher's ear is off, the teacher prompts for the coming second;
4. the tick is committed, and the next tick's time set by the pacing;
5. every ``checkpoint_every`` ticks a checkpoint (:mod:`.checkpoint`) is written.

Pacing (:class:`Pacing`):

- ``continuous`` (the thesis's fixed ticks): a tick every ``tick_seconds``;
- ``turn-taking``: after an utterance the robot waits for its reward, at most
  ``max(turn_timeout, tick_seconds)``; a reward for that utterance ends the wait at once
  (a synthetic teacher's arrives ``delay`` after the end of the utterance; the person's
  when they click). If the tick that follows meets a new context — the robot keeps silent
  in a situation it never met, and now knows it — it takes its turn with one more tick at
  once. Otherwise a silent tick is followed by one ``tick_seconds`` later.

Clock (:mod:`.clock`): virtual (it jumps to each due tick: headless runs, tests) or real
(``Pacing.realtime``, the live server). Every brain call and every log row uses it.

Events. Each tick, each delivered reward (:class:`~babbler.brain.brain.RewardOutcome`),
each new context (:class:`NewContext`) and each checkpoint (:class:`Checkpointed`) is
passed to the callables in :attr:`TeachingSession.listeners` as it happens (in the thread
that runs the loop): the server broadcasts them, the host view's progress
(:mod:`.progress`) and the metrics read them.

Resume (:meth:`TeachingSession.resume`, the one path for every teacher): the newest
checkpoint, then the store's events after it in log order. A tick row is ticked again on
its logged ear and time, the teacher hearing and prompting as it did (so its state and its
scheduled rewards come out as they were); a reward row is delivered from the log; the
recomputed context and action are checked against the logged ones (:attr:`mismatches`).
A killed process loses at most the tick that was in flight.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Iterable, MutableMapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from babbler.brain.brain import Brain, BrainConfig, RewardOutcome, TickResult
from babbler.brain.checkpoint import checkpoint_tree, read_checkpoint
from babbler.brain.clock import RealClock, VirtualClock
from babbler.brain.context import EAR_DIM
from babbler.brain.rows import UTTERANCE_ROWS_KEPT, UtteranceRows
from babbler.store import RewardRow, RewardUndo, Session, Store, TickRecord, TickRow
from babbler.store.records import as_logged
from babbler.teachers.human import HumanTeacher
from babbler.teachers.port import Reward, RobotTeacher, SchedulesRewards, Utterance
from babbler.teachers.robot import DEFAULT_VOICE_RMS, build_teacher
from babbler.teachers.vowel_teachers import Prompt

__all__ = ["PACINGS", "UTTERANCE_ROWS_KEPT", "Checkpointed", "NewContext", "Pacing", "TeachingSession",
           "UtteranceRows"]

log = logging.getLogger(__name__)

PACINGS = ("continuous", "turn-taking")


@dataclass(frozen=True)
class Pacing:
    """How ticks follow each other (see the module docstring).

    Attributes
    ----------
    mode
        "continuous" or "turn-taking".
    tick_seconds
        seconds between ticks (0.1 to 5; the thesis used 1).
    turn_timeout
        turn-taking only: longest wait for a reward after an utterance (s).
    realtime
        a real clock (sleep until each tick) rather than a virtual one.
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

    def to_dict(self) -> dict[str, Any]:
        """Mode, tick and timeout as plain values (the checkpoint's ``pacing``)."""
        return {"mode": self.mode, "tick_seconds": self.tick_seconds, "turn_timeout": self.turn_timeout}


@dataclass(frozen=True)
class NewContext:
    """Event: tick ``tick`` stored context ``context_id`` as new, at ``time`` (s)."""

    tick: int
    context_id: int
    time: float


@dataclass(frozen=True)
class Checkpointed:
    """Event: a checkpoint was committed after ``tick`` ticks, at ``time`` (s)."""

    tick: int
    time: float


class TeachingSession:
    """The tick loop of one robot with one teacher, logging to ``store`` (see the module docstring).

    Parameters
    ----------
    brain : Brain
    teacher : RobotTeacher
    store : Store
    robot_id, session_id : int
        The robot and its running store session.
    pacing : Pacing
    checkpoint_every : int
        Ticks between checkpoints (0: the caller checkpoints).
    clock : VirtualClock or RealClock, optional
        By default a virtual clock, or a real one when ``pacing.realtime``.
    utterance_rows : MutableMapping[int, int], optional
        Brain utterance id -> store row id so far.
    teacher_options : dict, optional
        What ``teacher`` was built with (:func:`~babbler.teachers.robot.build_teacher`), saved
        in checkpoints.
    """

    def __init__(self, brain: Brain, teacher: RobotTeacher, store: Store, robot_id: int, session_id: int | None,
                 pacing: Pacing | None = None, checkpoint_every: int = 25,
                 clock: VirtualClock | RealClock | None = None,
                 utterance_rows: MutableMapping[int, int] | None = None,
                 teacher_options: dict[str, Any] | None = None) -> None:
        if checkpoint_every < 0:
            raise ValueError(f"checkpoint_every must be >= 0, got {checkpoint_every}")
        self.brain = brain
        self.teacher = teacher
        self.teacher_options: dict[str, Any] = dict(teacher_options or {})
        self.store = store
        self.robot_id = robot_id
        self.session_id = session_id
        self.pacing = pacing or Pacing()
        self.checkpoint_every = checkpoint_every
        self.clock = clock or (RealClock() if self.pacing.realtime else VirtualClock())
        self.next_at = self.clock.now()
        self.latest = self.next_at  # the newest time the loop has seen (s)
        self.utterance_rows: MutableMapping[int, int] = UtteranceRows() if utterance_rows is None else utterance_rows
        self.air: np.ndarray | None = None
        self.air_is_self = False
        self.air_cue: np.ndarray | None = None
        self._live_prompt: Any = None  # a prompt read when heard (the microphone), not saved
        self.awaiting: int | None = None
        self.turn = False
        self.ticks_since_checkpoint = 0
        self.listeners: list[Callable[[Any], None]] = []
        self.replayed = 0
        self.mismatches = 0
        self.named_teacher: str | None = None  # the teacher a resumed robot's checkpoint or log named
        self._replay: TickRow | None = None  # the logged tick being recomputed (resume)
        self._air_from_teacher()

    @property
    def now(self) -> float:
        """When the next tick is due (s)."""
        return self.next_at

    @now.setter
    def now(self, value: float) -> None:
        self.next_at = float(value)

    # --------------------------------------------------------------- ticking
    def step(self, checkpoint: bool = True) -> TickResult:
        """Run the tick that is due (waiting for it on a real clock); returns it.

        ``checkpoint`` False leaves a due checkpoint to the caller (:attr:`checkpoint_due`).
        """
        now = self.clock.wait_until(self.next_at)
        return self._tick(now, None, checkpoint)

    def _tick(self, now: float, heard: tuple[np.ndarray, bool] | None, checkpoint: bool) -> TickResult:
        delivered = () if heard is not None else tuple(self._deliver(self.teacher.rewards(now)))
        ear, hearing_self = self._hear() if heard is None else heard
        result = self.brain.tick(ear, now, hearing_self=hearing_self)
        body = self.brain.body
        ear_on = getattr(self.teacher, "ear_on", True)
        audio = hl = judgement = prompt_audio = None
        if result.action is not None:
            hl = body.hl_values(result.action)
            if heard is None or self._judges_by_audio():
                audio = body.utter(result.action, seed=result.utterance_id)
            judgement = self.teacher.hear(Utterance(result.utterance_id, result.action, audio, body.sample_rate,
                                                    result.context_id, now))
            self._set_air(audio, ear_on)
        if result.action is None or not ear_on:
            prompt = self.teacher.prompt(now)
            self._set_air(prompt.audio, False, prompt)
            prompt_audio = prompt.audio
        tick = replace(result, time=now, audio=audio, hl=hl, prompt=prompt_audio, judgement=judgement,
                       rewards=delivered)
        tick = replace(tick, row=self._log(tick))
        if tick.utterance_id is not None:
            self.utterance_rows[tick.utterance_id] = tick.row
        self.latest = max(self.latest, now)
        self.next_at = self._next_tick_time(tick)
        self.ticks_since_checkpoint += 1
        if tick.is_new_context and tick.context_id is not None:
            self._emit(NewContext(tick.tick, tick.context_id, now))
        self._emit(tick)
        if checkpoint and self.checkpoint_due:
            self.checkpoint()
        return tick

    def _judges_by_audio(self) -> bool:
        """While resuming, render an utterance only for a teacher that hears or judges it."""
        return getattr(self.teacher, "ear_on", True) or isinstance(self.teacher, SchedulesRewards)

    def _set_air(self, audio: np.ndarray | None, is_self: bool, prompt: Any = None) -> None:
        self.air, self.air_is_self = audio, is_self
        fixed = prompt is None or isinstance(prompt, Prompt)
        self.air_cue = prompt.cue if prompt is not None and fixed else None
        self._live_prompt = None if fixed else prompt

    def _hear(self) -> tuple[np.ndarray, bool]:
        """(715,) what the brain hears, and whether it is its own voice. Rounded to float32, as
        the log keeps it, so that a resume recomputes the very same ticks from the log."""
        body = self.brain.body
        if not getattr(self.teacher, "ear_on", True):
            cue = self._live_prompt.cue if self._live_prompt is not None else self.air_cue
            ear = body.silence_features if cue is None else cue
        elif self.air is None:
            ear = body.silence_features
        else:
            ear = body.hear(self.air, body.sample_rate)
        return np.asarray(ear, dtype=np.float32).astype(np.float64), self.air_is_self

    # --------------------------------------------------------------- rewards
    def deliver(self) -> list[RewardOutcome]:
        """Deliver the teacher's rewards that have arrived by now (between ticks: the page's)."""
        return self._deliver(self.teacher.rewards(self.clock.now()))

    def _deliver(self, rewards: Iterable[Reward]) -> list[RewardOutcome]:
        return [self._apply(reward) for reward in rewards]

    def _apply(self, reward: Reward) -> RewardOutcome:
        """Give ``reward`` to the brain and commit it (not while resuming: it is in the log)."""
        uid, label = reward.utterance_id, reward.label
        row = self.utterance_rows.get(uid)
        if row is None:
            # Not an utterance of this robot's log (never spoken, or too old to be mapped): the brain only
            # closes its due reward windows. The store keeps the event with raw_utterance_id = -(the id it
            # named), which no utterance row can have.
            self.brain.expire(reward.arrival)
            outcome = RewardOutcome(uid, label, "unknown", arrival=reward.arrival)
            target, note = -uid, "unknown utterance"
        else:
            outcome = self.brain.reward(uid, label, reward.arrival)
            target, note = row, None if outcome.status == "applied" else outcome.status
        reward_id = None
        if self._replay is None and not self.replaying:
            reward_id = self.store.record_reward(target, label, source=reward.source, received_at=reward.arrival,
                                                 applied=outcome.status == "applied", note=note,
                                                 robot_id=self.robot_id)
        outcome = replace(outcome, source=reward.source, reward_id=reward_id)
        if outcome.status == "applied" and uid == self.awaiting and self.pacing.mode == "turn-taking":
            self.awaiting, self.turn = None, True
            self.next_at = min(self.next_at, reward.arrival)
        self.latest = max(self.latest, reward.arrival)
        self._emit(outcome)
        return outcome

    # ---------------------------------------------------------------- pacing
    def _next_tick_time(self, tick: TickResult) -> float:
        pacing, now = self.pacing, tick.time
        if pacing.mode == "continuous":
            self.awaiting, self.turn = None, False
            return now + pacing.tick_seconds
        if tick.action is not None:
            self.awaiting, self.turn = tick.utterance_id, False
            return self._wait_end(tick.utterance_id, now)
        retake = self.turn and tick.is_new_context
        self.awaiting, self.turn = None, False
        return now if retake else now + pacing.tick_seconds

    def _wait_end(self, utterance_id: int, spoken_at: float) -> float:
        latest = spoken_at + max(self.pacing.turn_timeout, self.pacing.tick_seconds)
        due = self.teacher.reward_due(utterance_id) if isinstance(self.teacher, SchedulesRewards) else None
        return latest if due is None else min(max(due, spoken_at), latest)

    def set_pacing(self, pacing: Pacing) -> None:
        """Change the pacing; the next tick comes at most ``pacing.tick_seconds`` from now.

        Switching to turn-taking while the robot's newest utterance still waits for its reward
        keeps the robot waiting for that reward (up to the turn timeout from when it was spoken).
        """
        now = self.clock.now()
        self.pacing = pacing
        self.awaiting, self.turn = None, False
        self.next_at = min(self.next_at, now + pacing.tick_seconds)
        if pacing.mode == "turn-taking" and self.brain.outstanding:
            utterance_id, waiting = next(reversed(self.brain.outstanding.items()))
            if utterance_id == self.brain.next_utterance_id - 1:
                self.awaiting = utterance_id
                self.next_at = self._wait_end(utterance_id, waiting.spoken_at)

    def wake(self) -> None:
        """The next tick is due now, and no reward is awaited (resume, reconnection, new teacher)."""
        self.awaiting, self.turn = None, False
        self.next_at = self.clock.now()

    def set_teacher(self, teacher: RobotTeacher, options: dict[str, Any], session_id: int | None) -> None:
        """Hand the robot to ``teacher`` (built with ``options``) in store session ``session_id``."""
        self.teacher, self.teacher_options, self.session_id = teacher, dict(options), session_id
        self._set_air(None, False)
        self._air_from_teacher()
        self.awaiting, self.turn = None, False

    def _air_from_teacher(self) -> None:
        """A teacher whose prompt is read when heard (the microphone) fills the air from the start."""
        if getattr(self.teacher, "live_prompt", False) and self._live_prompt is None:
            self._set_air(None, False, self.teacher.prompt(self.next_at))

    # ------------------------------------------------------------------ log
    def _log(self, tick: TickResult) -> int:
        """Commit the tick; while resuming, check the recomputed tick against the log instead."""
        logged = self._replay
        if logged is None:
            judgement = tick.judgement
            return self.store.record_tick(TickRecord(
                session_id=self.session_id, robot_id=self.robot_id, tick=tick.tick, context_id=tick.context_id,
                is_new_context=tick.is_new_context, context=tick.raw_context, action=tick.action, hl=tick.hl,
                teacher=self.teacher.name, target=getattr(judgement, "vowel", None),
                distance=getattr(judgement, "hl_distance", None), created_at=tick.time))
        same_action = (logged.action is None and tick.action is None) or (
            logged.action is not None and tick.action is not None
            and np.array_equal(logged.action, as_logged(tick.action)))
        if logged.tick != tick.tick or logged.context_id != tick.context_id or not same_action:
            self.mismatches += 1
            log.warning("robot %s: the recomputed tick %s disagrees with the log", self.robot_id, logged.tick)
        return logged.id

    def _emit(self, event: Any) -> None:
        for listener in list(self.listeners):
            listener(event)

    # ----------------------------------------------------------- durability
    @property
    def checkpoint_due(self) -> bool:
        """Whether ``checkpoint_every`` ticks have passed since the last checkpoint."""
        return bool(self.checkpoint_every) and self.ticks_since_checkpoint >= self.checkpoint_every

    def state_dict(self) -> dict[str, Any]:
        """The loop's state beyond the brain, as plain values (the checkpoint's ``loop``)."""
        rows = list(self.utterance_rows.items())[-UTTERANCE_ROWS_KEPT:]
        return {
            "now": self.next_at,
            "clock": max(self.latest, self.clock.now()),
            "air": self.air,
            "air_is_self": self.air_is_self,
            "air_cue": self.air_cue,
            "utterance_rows": [[uid, row] for uid, row in rows],
            "awaiting": self.awaiting,
            "turn": self.turn,
            "session_id": self.session_id,
            "pacing": self.pacing.to_dict(),
            "teacher": {"name": self.teacher.name, "options": self.teacher_options,
                        "state": self.teacher.state_dict()},
        }

    def checkpoint(self) -> None:
        """Commit brain and loop state as one checkpoint (:mod:`.checkpoint`); emits :class:`Checkpointed`."""
        self.store.save_checkpoint(self.robot_id, self.brain.tick_count,
                                   checkpoint_tree(self.brain.state_dict(), self.state_dict()))
        self.store.update_robot_stats(self.robot_id, ticks=self.brain.tick_count, contexts=len(self.brain.learners))
        self.ticks_since_checkpoint = 0
        self._emit(Checkpointed(self.brain.tick_count, self.latest))

    def _load_state(self, state: dict[str, Any]) -> None:
        self.next_at = float(state.get("now", state.get("clock", 0.0)) or 0.0)
        self.latest = float(state.get("clock", self.next_at) or 0.0)
        self.air = state.get("air")
        self.air_is_self = bool(state.get("air_is_self", False))
        self.air_cue = state.get("air_cue")
        self._live_prompt = None
        self.utterance_rows = UtteranceRows((int(uid), int(row)) for uid, row in state.get("utterance_rows") or [])
        awaiting = state.get("awaiting")
        self.awaiting = None if awaiting is None else int(awaiting)
        self.turn = bool(state.get("turn", False))
        self._air_from_teacher()

    @property
    def replaying(self) -> bool:
        """Whether the loop is recomputing logged events (:meth:`resume`)."""
        return self._replaying

    _replaying = False

    # --------------------------------------------------------------- resume
    @classmethod
    def resume(cls, store: Store, robot_id: int, *, clock: VirtualClock | RealClock | None = None,
               checkpoint_every: int = 25, voice_rms: float = DEFAULT_VOICE_RMS,
               pacing: Pacing | None = None) -> "TeachingSession":
        """Robot ``robot_id`` where its log ends: newest checkpoint, then the events after it.

        ``pacing`` is used when neither the checkpoint nor the store session names one.

        A robot without a checkpoint starts newborn and replays its whole log. The teacher is
        the one the checkpoint (or, for older checkpoints, the store session) names, rebuilt
        with its saved state; a session that started after the checkpoint gets its teacher
        built fresh, as it was. See :attr:`replayed`, :attr:`mismatches` and :attr:`latest`.

        Raises
        ------
        NotFoundError
            No such robot.
        ValueError
            The checkpoint does not hold a valid brain.
        """
        robot = store.get_robot(robot_id)
        checkpoint = store.latest_checkpoint(robot_id)
        sessions = {record.id: record for record in store.list_sessions(robot_id)}
        if checkpoint is None:
            brain, state, seq = Brain.create(BrainConfig.from_dict(robot.config)), {}, 0
        else:
            brain_state, state = read_checkpoint(checkpoint.brain_tree)
            brain, seq = Brain.from_state_dict(brain_state), checkpoint.seq
            if seq == 0:
                # Saved before this robot logged anything (newborn, or imported from a brain file): a map in
                # it names another database's rows.
                state = {key: value for key, value in state.items() if key != "utterance_rows"}
        session_id = state.get("session_id")
        record = sessions.get(session_id) if isinstance(session_id, int) else None
        saved = state.get("teacher") if isinstance(state.get("teacher"), dict) else {}
        name = saved.get("name") or (record.teacher if record else HumanTeacher.name)
        options = {"seed": brain.config.seed, **(record.config if record else {}), **(saved.get("options") or {})}
        teacher = _teacher_or_human(name, brain, options, voice_rms)
        if isinstance(saved.get("state"), dict) and (saved["state"] or not isinstance(teacher, HumanTeacher)):
            teacher.load_state_dict(saved["state"])
        session = cls(brain, teacher, store, robot_id, session_id if isinstance(session_id, int) else None,
                      _pacing_of(state.get("pacing"), record, pacing),
                      checkpoint_every=checkpoint_every, clock=clock, teacher_options=options)
        session.named_teacher = saved.get("name") or (record.teacher if record else None)
        session._load_state(state)
        session._replay_log(store.events_after(robot_id, seq), sessions, voice_rms)
        if isinstance(session.clock, VirtualClock):
            session.clock.wait_until(session.latest)
        return session

    def _replay_log(self, events: Iterable[Any], sessions: dict[int, Session], voice_rms: float) -> None:
        self._replaying = True
        replayed_ticks = 0
        by_row = {row: uid for uid, row in self.utterance_rows.items()}
        try:
            for event in events:
                self.replayed += 1
                if isinstance(event, TickRow):
                    if event.session_id != self.session_id:
                        self._adopt_session(sessions.get(event.session_id), event, voice_rms)
                    self._replay = event
                    try:
                        ear = event.context[:EAR_DIM].astype(np.float64)
                        tick = self._tick(event.created_at, (ear, event.context_id is None), checkpoint=False)
                    finally:
                        self._replay = None
                    if tick.utterance_id is not None:
                        by_row[event.id] = tick.utterance_id
                    replayed_ticks += 1
                elif isinstance(event, RewardRow):
                    self._replay_reward(event, by_row)
                elif isinstance(event, RewardUndo):
                    self.latest = max(self.latest, float(event.undone_at))
        finally:
            self._replaying = False
        for waiting in self.brain.outstanding.values():
            self.latest = max(self.latest, waiting.spoken_at)
        self.ticks_since_checkpoint = replayed_ticks

    def _replay_reward(self, event: RewardRow, by_row: dict[int, int]) -> None:
        if isinstance(self.teacher, SchedulesRewards) and event.source == self.teacher.name:
            self.teacher.rewards(event.received_at)  # what the teacher had scheduled is in the log: taken
        uid = None if event.utterance_id is None else by_row.get(event.utterance_id)
        if uid is None:
            self.brain.expire(event.received_at)
            self.latest = max(self.latest, float(event.received_at))
            return
        outcome = self._apply(Reward(uid, event.label, float(event.received_at), event.source))
        if (outcome.status == "applied") != event.applied:
            self.mismatches += 1
            log.warning("robot %s: the recomputed reward %s disagrees with the log", self.robot_id, event.id)

    def _adopt_session(self, record: Session | None, first: TickRow, voice_rms: float) -> None:
        """A store session that began after the checkpoint: its teacher as it was built then."""
        config = record.config if record else {}
        # A live session's teacher was seeded from the brain's seed and the tick it took over at.
        options = {"seed": self.brain.config.seed + first.tick, **config}
        name = record.teacher if record else HumanTeacher.name
        self.named_teacher = name
        self.set_teacher(_teacher_or_human(name, self.brain, options, voice_rms), options, first.session_id)
        self.pacing = _pacing_of(None, record, self.pacing)


def _teacher_or_human(name: str, brain: Brain, options: dict[str, Any], voice_rms: float) -> RobotTeacher:
    """The teacher a session names; the person if it cannot be built (its rewards are in the log)."""
    try:
        return build_teacher(name, brain.body, options, voice_rms)
    except (ValueError, TypeError, KeyError) as error:
        log.warning("teacher %r could not be rebuilt (%s); the log is replayed without it", name, error)
        return HumanTeacher(brain.body.silence_features, voice_rms)


def _pacing_of(saved: Any, record: Session | None, default: Pacing | None = None) -> Pacing:
    """The pacing a checkpoint saved, else the one its store session was started with."""
    candidates = [saved] if isinstance(saved, dict) else []
    if record is not None:
        candidates.append({"mode": record.config.get("pacing"), "tick_seconds": record.config.get("tick_seconds")})
    for values in candidates:
        try:
            return Pacing(**{key: value for key, value in values.items() if value is not None})
        except (TypeError, ValueError):
            continue
    return default or Pacing()
