"""One robot, live: its brain ticking in real time for the pages connected to it.

A :class:`LiveSession` owns one robot's :class:`~babbler.brain.brain.Brain` while at least
one page is connected (the teacher's laptop and the class projector see the same robot:
every message is broadcast to all its pages). It is opened by :class:`~.hub.LiveHub` from
the store (newest checkpoint + replay of the log, :mod:`.replay`) and closed, with a
checkpoint, when its last page leaves.

Phase. When other robots are live or opening, a session's first tick falls at a random point of its
first tick period, and its first checkpoint after a random number of ticks (1 to
``checkpoint_every``), so robots that open at the same moment (a class starting together,
every page reconnecting after a restart) do not all tick, nor checkpoint, in the same
instant and queue for the CPU and the database together. A lone robot ticks at once.

Clock. The robot's time is a per-robot clock in seconds: unix time at opening, moved
forward by ``time.monotonic`` (so it never jumps back with the wall clock), and never
earlier than the newest time in the robot's log (so the brain's reward windows stay
ordered across restarts). Every brain call and every log row uses it. ``TickState.time``
is that clock minus the session's opening time.

Pacing (:class:`babbler.brain.session.Pacing`):

- ``continuous``: a tick every ``tick_seconds``;
- ``turn-taking``: after an utterance the robot waits for its reward, at most
  ``turn_timeout`` seconds; when the page's reward for that utterance is committed the
  next tick starts **at once** (the reward handler wakes the tick loop; nothing waits for
  the clock), so the next utterance follows the click by the tick's own compute time. If
  that tick meets a new context (the robot keeps silent in a situation it never met), it
  takes its turn with one more tick at once rather than a tick later.
  Under a synthetic teacher the next tick is at the teacher's reward (its delay after the
  end of the utterance), as in the headless session.

Teachers. ``human``: the context is what the robot last heard the teacher say through the
page's microphone (:mod:`.microphone`), rewards come from the page. ``stage2`` and
``listening``: the classroom demo with no microphone — the headless
:class:`~babbler.brain.session.TeachingSession` is reused as is (its air model, prompts,
judging and delayed rewards), stepped on the robot's clock; each prompt is sent to the
pages as a kind-1 frame, and page rewards are refused. Each teacher change starts a new
store session.

Threads. Brain and store work (ear, tick, synthesis, judging, commits, checkpoints) runs
in worker threads (``asyncio.to_thread``) under the session's lock, so the event loop
stays free for many robots and a reward cannot interleave with a tick. The heavy parts
(a tick, a state) also take one of the hub's ``compute`` slots (:attr:`Settings.compute_slots`):
with thirty robots, thirty threads fighting for the GIL would each wait behind the others
at every step (a commit holding the database among them); a few at a time finish sooner. A tick's brain
change and its log row are committed together under that lock, so the log's order is the
brain's order — which is what makes the replay exact. The state shown per tick (formants,
spectrum, PCA) is computed afterwards by a separate publisher task, off the lock; for a
speaking tick the binary utterance frame goes out first and the :class:`TickState` with
the same ``utterance_id`` follows it.

Undo (design choice). The learner uses a reward the moment it arrives, and in
turn-taking mode it has usually proposed again before a person could click "undo"; the
propose/feedback contract has no way back. So undo does not touch the learner: it marks
the reward undone in the store (an event of its own, shown in the history and left out of
the reward balance), and :class:`~babbler.server.protocol.UndoAck` says
``learner_affected: true`` — the learner had already learned from it. Replay therefore
ignores undo events. Each page can undo the rewards it gave, newest first (its newest
:data:`UNDO_KEPT`; the page itself lists only its last twenty).

Durability: every tick and reward is committed before anything is sent about it, and a
reward (or an undo) is acknowledged only once its commit is on the disk
(:mod:`babbler.server.durability`); a checkpoint is written every ``checkpoint_every`` ticks
(see "Phase"), on pause, when the session closes and at shutdown.

Detached. When its last page drops, the hub keeps the session open for
``reconnect_grace`` seconds, *detached*: it does not tick (nobody would hear or reward
it), and a page that reconnects within the grace period is attached to this very session
— same brain, same utterance ids, same reward windows — so a reward the page re-sends
after reconnecting is applied, or acknowledged as "duplicate" when its first sending was
already committed. Only then does the hub close it.

Host view. The session keeps what the host view shows (:meth:`host_row`): the newest ticks'
learning curve (reward balance over all sessions, distance to the target when known) and
the reward counts; they start from the store when the session opens.
"""

from __future__ import annotations

import asyncio
import logging
import random
import time
from collections import Counter, deque
from collections.abc import Callable, MutableSequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from babbler.brain.brain import RewardOutcome, TickResult
from babbler.brain.session import Pacing, TeachingSession
from babbler.server.live.microphone import MicrophoneContext
from babbler.server.live.replay import Restored, checkpoint_tree, restore_brain
from babbler.server.durability import WalSync
from babbler.server.ledger import RewardTally, reward_tally
from babbler.server.live.views import ActionPCA, log_spectrum, utterance_formants
from babbler.server.metrics import Metrics
from babbler.server.protocol import (
    KIND_PROMPT,
    KIND_UTTERANCE,
    ErrorMessage,
    RewardAck,
    RewardMessage,
    RewardRecord,
    StatusMessage,
    TeacherMessage,
    TickState,
    UndoAck,
    Welcome,
    encode_audio,
)
from babbler.server.settings import Settings
from babbler.store import NotFoundError, Robot, Store, TickRecord
from babbler.teachers.vowel_teachers import Judgement, Teacher, create_teacher

__all__ = ["UNDO_KEPT", "LiveSession", "Peer", "RobotClock"]

log = logging.getLogger(__name__)

RECENT_REWARDS = 12
LATENCIES_KEPT = 1000
UNDO_KEPT = 100  # applied rewards a page can take back, newest first (a bounded deque: memory stays flat)
PCA_HISTORY = 2000
DEFAULT_VOWELS = ("a", "e", "i", "ae", "u")


class Peer(Protocol):
    """A connected page as the session sees it: non-blocking sends, an async close."""

    undoable: MutableSequence[tuple[int, int, str]]  # (store reward id, utterance id, label) of its newest
    # applied rewards (a deque of at most UNDO_KEPT)

    def send_text(self, text: str) -> None: ...

    def send_bytes(self, data: bytes, on_sent: Callable[[], None] | None = None) -> None: ...

    async def close(self, code: int, reason: str) -> None: ...


class RobotClock:
    """The robot's time in seconds: unix-like, monotonic, never before ``floor``."""

    def __init__(self, floor: float = 0.0) -> None:
        self._base = max(time.time(), float(floor) + 1e-3)
        self._origin = time.monotonic()

    def now(self) -> float:
        return self._base + (time.monotonic() - self._origin)


@dataclass
class _TickOutput:
    """One tick's results, handed from the brain thread to the sender and the publisher."""

    now: float
    result: TickResult
    audio: np.ndarray | None = None
    prompt: np.ndarray | None = None
    judgement: Judgement | None = None
    target: str | None = None
    target_action: np.ndarray | None = None
    estimate_distance: float | None = None  # the context's learner's best action to the target (unit HL box)
    delivered: list[tuple[int, str, str]] = field(default_factory=list)  # (utterance id, label, status)
    contexts: int = 0
    recent: tuple[RewardRecord, ...] = ()
    balance: int = 0
    due: float = 0.0  # robot clock: when the tick was due (for the timings)


class LiveSession:
    """The live robot ``robot``; build with :meth:`open` (it restores the brain from ``store``)."""

    def __init__(self, robot: Robot, store: Store, settings: Settings, restored: Restored,
                 metrics: Metrics | None = None, wal: WalSync | None = None,
                 compute: asyncio.Semaphore | None = None) -> None:
        self.robot = robot
        self.compute = compute or asyncio.Semaphore(1_000_000)  # shared by the hub's robots
        self.store = store
        self.settings = settings
        self.metrics = metrics
        self.wal = wal
        live = restored.live
        mode = live.get("pacing", settings.pacing)
        tick_seconds = float(live.get("tick_seconds", settings.tick_seconds))
        try:
            self.pacing = Pacing(mode=mode, tick_seconds=tick_seconds, turn_timeout=settings.turn_timeout)
        except ValueError:
            self.pacing = Pacing(mode=settings.pacing, tick_seconds=settings.tick_seconds,
                                 turn_timeout=settings.turn_timeout)
        teacher = live.get("teacher", settings.teacher)
        self.teacher_mode: str = teacher if teacher in ("human", "stage2", "listening") else "human"
        options = live.get("teacher_options")
        self.teacher_options: dict[str, Any] = options if isinstance(options, dict) else {
            "vowels": list(DEFAULT_VOWELS), "error": 0.0, "abstain": 0.0}
        self.paused = False
        self.closed = False
        self.detached = False
        self.clock = RobotClock(restored.last_time)
        self.opened_at = self.clock.now()
        self.lock = asyncio.Lock()
        self.peers: set[Peer] = set()
        self.recent: deque[RewardRecord] = deque(maxlen=RECENT_REWARDS)
        self.balance = 0
        self.latencies: deque[float] = deque(maxlen=LATENCIES_KEPT)  # reward received -> next utterance sent (s)
        self.replayed = restored.replayed
        self.replay_mismatches = restored.mismatches
        self.pca = ActionPCA()
        self.tally = RewardTally()  # the store's count when the session opened
        self.counts: Counter[str] = Counter()  # this session's applied rewards not undone, by label
        self.curve: deque[tuple[int, int, float | None]] = deque(maxlen=settings.host_curve_points)
        self.last_distance: float | None = None
        self.orphaned_undo: list[tuple[int, int, str]] = []  # the last page's undoable rewards, for its return
        self.session_id: int | None = None
        self.teaching: TeachingSession | None = None
        self._adopt(restored)
        self._next_at = self.opened_at
        self._awaiting: int | None = None
        self._retried = False
        self._latency_from: float | None = None  # perf_counter of the reward whose next utterance is due
        self._ticks_since_checkpoint = 0
        self._wake = asyncio.Event()
        self._states: asyncio.Queue[_TickOutput | None] = asyncio.Queue()
        self._task: asyncio.Task | None = None
        self._publisher: asyncio.Task | None = None

    def _adopt(self, restored: Restored) -> None:
        self.brain = restored.brain
        self.body = self.brain.body
        self.utterance_rows = restored.utterance_rows
        self.mic = MicrophoneContext(self.body.silence_features, self.settings.voice_rms)

    # -------------------------------------------------------------- lifecycle
    @classmethod
    async def open(cls, store: Store, robot_id: int, settings: Settings, metrics: Metrics | None = None,
                   wal: WalSync | None = None, compute: asyncio.Semaphore | None = None,
                   spread: bool = False) -> "LiveSession":
        """Restore robot ``robot_id`` from the store and start ticking (raises NotFoundError).

        ``spread``: other robots are live (or opening at the same time), so the first tick and the
        first checkpoint come at a random point (see "Phase" above); else the first tick is at once.
        """
        robot = await asyncio.to_thread(store.get_robot, robot_id)
        restored = await asyncio.to_thread(restore_brain, store, robot_id)
        session = cls(robot, store, settings, restored, metrics, wal, compute)
        await asyncio.to_thread(session._prepare, restored.replayed > 0)
        session._next_at = session.clock.now()
        if spread:
            session._next_at += random.random() * session.pacing.tick_seconds
            session._ticks_since_checkpoint = random.randrange(settings.checkpoint_every)
        session._task = asyncio.create_task(session._run(), name=f"robot-{robot_id}-ticks")
        session._publisher = asyncio.create_task(session._publish(), name=f"robot-{robot_id}-states")
        return session

    def _prepare(self, checkpoint: bool) -> None:
        history = self.store.utterance_history(self.robot.id, limit=PCA_HISTORY)
        for row in history:
            if row["action"] is not None:
                self.pca.add(np.asarray(row["action"]))
        self.pca.refresh()
        self.tally = reward_tally(self.store, self.robot.id)
        self._seed_curve(history)
        try:
            teacher = self._teacher(self.teacher_mode, self.teacher_options)
        except (ValueError, KeyError, TypeError):
            self.teacher_mode, teacher = "human", None
        self._start_store_session(teacher)
        if checkpoint:
            self._checkpoint()

    async def close(self, checkpoint: bool = True, code: int = 1001, reason: str = "the robot session ended") -> None:
        """Stop ticking, checkpoint (unless the robot is gone), end the store session, close the pages."""
        if self.closed:
            return
        self.closed = True
        self._wake.set()
        if self._task is not None:
            await asyncio.gather(self._task, return_exceptions=True)
        await self._states.put(None)
        if self._publisher is not None:
            await asyncio.gather(self._publisher, return_exceptions=True)
        async with self.lock:
            await asyncio.to_thread(self._finish, checkpoint)
        for peer in list(self.peers):
            await peer.close(code, reason)
        self.peers.clear()

    def _finish(self, checkpoint: bool) -> None:
        try:
            if checkpoint:
                self._checkpoint()
            if self.session_id is not None:
                self.store.end_session(self.session_id)
        except NotFoundError:
            pass  # the robot was deleted
        except Exception:
            log.exception("robot %s: could not save its state on closing", self.robot.id)

    def _seed_curve(self, history: list[dict[str, Any]]) -> None:
        """The curve's newest points from the log: the balance after each tick is the total now
        minus the rewards of the later ticks."""
        value = {"good": 1, "bad": -1}
        balance = self.tally.balance
        points = []
        for row in reversed(history[-int(self.curve.maxlen or 1):]):
            points.append((int(row["tick"]), balance, row["distance"]))
            balance -= value.get(row["reward"] or "", 0)
        self.curve.extend(reversed(points))
        self.last_distance = next((row["distance"] for row in reversed(history) if row["distance"] is not None),
                                  None)

    def add_peer(self, peer: Peer) -> None:
        self.peers.add(peer)

    def detach(self) -> None:
        """No page is left: stop ticking until one attaches (the hub closes the session later)."""
        self.detached = True
        self._wake.set()

    def attach(self) -> None:
        """A page is back: tick again (the next tick is due at once)."""
        if self.detached:
            self.detached = False
            self._awaiting = self._latency_from = None
            self._wake_now()

    def remove_peer(self, peer: Peer) -> int:
        """Forget ``peer``; returns how many pages remain."""
        self.peers.discard(peer)
        return len(self.peers)

    # --------------------------------------------------------- messages out
    def welcome(self) -> Welcome:
        return Welcome(robot_id=self.robot.id, name=self.robot.name, learner=self.robot.learner,
                       voice=self.robot.voice, sample_rate=self.body.sample_rate,
                       tick_seconds=self.pacing.tick_seconds, pacing=self.pacing.mode, teacher=self.teacher_mode,
                       paused=self.paused, max_message_bytes=self.settings.max_message_bytes)

    def status(self, message: str = "") -> StatusMessage:
        return StatusMessage(paused=self.paused, teacher=self.teacher_mode, pacing=self.pacing.mode,
                             tick_seconds=self.pacing.tick_seconds, message=message)

    def broadcast(self, text: str) -> None:
        for peer in list(self.peers):
            peer.send_text(text)

    def _broadcast_bytes(self, frame: bytes, on_sent: Callable[[], None] | None = None) -> None:
        for peer in list(self.peers):
            peer.send_bytes(frame, on_sent)

    # -------------------------------------------------------------- ticking
    async def _run(self) -> None:
        while not self.closed:
            if self.paused or self.detached:
                await self._sleep(None)
                continue
            delay = self._next_at - self.clock.now()
            if delay > 0:
                await self._sleep(delay)
                continue
            try:
                await self._tick()
            except Exception:  # never let the loop die: pause and say so
                log.exception("robot %s: tick failed", self.robot.id)
                self.paused = True
                self.broadcast(self.status("the robot stopped on an internal error and was paused").model_dump_json())

    async def _sleep(self, timeout: float | None) -> None:
        self._wake.clear()
        try:
            await asyncio.wait_for(self._wake.wait(), timeout)
        except TimeoutError:
            pass

    def _wake_now(self) -> None:
        self._next_at = self.clock.now()
        self._wake.set()

    async def _tick(self) -> None:
        due = self._next_at
        async with self.lock:
            if self.paused or self.closed or self.detached:
                return
            now = self.clock.now()
            try:
                async with self.compute:
                    out = await asyncio.to_thread(self._compute_tick, now)
            except Exception as error:
                await self._recover(error)
                return
            out.due = min(due, now)
            self._after_tick(out)
        if out.audio is not None:
            self._broadcast_bytes(encode_audio(KIND_UTTERANCE, out.result.utterance_id, self.body.sample_rate,
                                               out.audio), self._latency_probe())
        if out.prompt is not None:
            self._broadcast_bytes(encode_audio(KIND_PROMPT, 0, self.body.sample_rate, out.prompt))
        if self.metrics is not None:
            self.metrics.ticks.add(self.clock.now() - out.due)
        self._states.put_nowait(out)
        if self._ticks_since_checkpoint >= self.settings.checkpoint_every:
            async with self.lock:
                await asyncio.to_thread(self._checkpoint)

    def _latency_probe(self) -> Callable[[], None] | None:
        started, self._latency_from = self._latency_from, None
        if started is None:
            return None
        done = False

        def sent() -> None:
            nonlocal done
            if not done:
                done = True
                self.latencies.append(time.perf_counter() - started)

        return sent

    def _compute_tick(self, now: float) -> _TickOutput:
        """One tick, in a worker thread under the lock: brain, synthesis, teacher, commit."""
        if self.teaching is None:
            # The ear input as the log keeps it (float32), so that a replay recomputes this very tick.
            ear = self.mic.ear().astype(np.float32).astype(np.float64)
            result = self.brain.tick(ear, now, hearing_self=False)
            audio = None if result.action is None else self.body.utter(result.action, seed=result.utterance_id)
            row = self.store.record_tick(TickRecord(
                session_id=self.session_id, robot_id=self.robot.id, tick=result.tick, context_id=result.context_id,
                is_new_context=result.is_new_context, context=result.raw_context, action=result.action,
                hl=None if result.action is None else self.body.hl_values(result.action), teacher="human",
                target=None, distance=None, created_at=now))
            if result.utterance_id is not None:
                self.utterance_rows[result.utterance_id] = row
            return _TickOutput(now, result, audio=audio, contexts=len(self.brain.learners))
        teaching = self.teaching
        teaching.now = now
        report = teaching.step()
        result = report.result
        spoke = result.action is not None
        teacher = teaching.teacher
        vowel = report.judgement.vowel if report.judgement is not None else teacher.awaiting
        target_action = None if vowel is None else teacher.targets.get(vowel)
        estimate = None
        if report.judgement is not None and target_action is not None and result.context_id in self.brain.learners:
            # What the learner would say now: its estimate, which falls steadily where its cut moves zigzag.
            estimate = float(np.linalg.norm(self.brain.best_action(result.context_id) - target_action))
        return _TickOutput(
            now, result,
            audio=teaching.air if spoke else None,
            prompt=None if spoke else teaching.air,
            judgement=report.judgement,
            target=vowel,
            target_action=target_action,
            estimate_distance=estimate,
            delivered=[(d.utterance_id, d.label, d.status) for d in report.rewards],
            contexts=len(self.brain.learners),
        )

    def _after_tick(self, out: _TickOutput) -> None:
        """Schedule the next tick and book the teacher's rewards (event loop, under the lock)."""
        result = out.result
        spoke = result.action is not None
        self._ticks_since_checkpoint += 1
        if self.teaching is not None:
            self._next_at = self.teaching.now
            self._awaiting = None
        elif self.pacing.mode == "turn-taking" and spoke:
            self._next_at = out.now + max(self.pacing.turn_timeout, self.pacing.tick_seconds)
            self._awaiting = result.utterance_id
            self._retried = False
        elif self.pacing.mode == "turn-taking" and result.is_new_context and not self._retried:
            # It is the robot's turn, but the context was new, so it kept silent: it stored the context and
            # knows it now. Take the turn at once rather than a tick later (once: a run of new contexts
            # falls back to the tick clock).
            self._next_at = out.now
            self._awaiting = None
            self._retried = True
        else:
            self._next_at = out.now + self.pacing.tick_seconds
            self._awaiting = None
        for utterance_id, label, status in out.delivered:
            self._book(utterance_id, label, status)
        out.recent, out.balance = tuple(self.recent), self.balance
        distance = None if out.judgement is None else round(float(out.judgement.hl_distance), 6)
        if distance is not None:
            self.last_distance = distance
        self.curve.append((result.tick, self.tally.balance + self.balance, distance))

    def _book(self, utterance_id: int, label: str, status: str) -> None:
        self.recent.append(RewardRecord(utterance_id=utterance_id, label=label, status=status))
        if status == "applied":
            self.balance += {"good": 1, "bad": -1}.get(label, 0)
            self.counts[label] += 1

    def host_row(self) -> dict[str, Any]:
        """What the host view shows of this robot now (read on the event loop, without the lock)."""
        counts = {label: getattr(self.tally, label) + self.counts[label] for label in ("good", "none", "bad")}
        return {
            "id": self.robot.id, "name": self.robot.name, "learner": self.robot.learner, "voice": self.robot.voice,
            "live": bool(self.peers), "pages": len(self.peers), "paused": self.paused or self.detached,
            "teacher": self.teacher_mode, "ticks": self.brain.tick_count, "contexts": len(self.brain.learners),
            "reward_balance": self.tally.balance + self.balance, "rewards": counts,
            "last_distance": self.last_distance,
            "curve": [{"tick": t, "balance": b, "distance": d} for t, b, d in list(self.curve)],
        }

    async def _recover(self, error: Exception) -> None:
        """After a failed brain or store step (the brain may disagree with the log): reload from the
        log, pause, and tell the pages. Called under the lock."""
        log.error("robot %s: %s: %s; restoring it from its log", self.robot.id, type(error).__name__, error)
        try:
            restored = await asyncio.to_thread(restore_brain, self.store, self.robot.id)
        except Exception:
            log.exception("robot %s: could not be restored", self.robot.id)
            self.paused = True
            self.broadcast(self.status("the robot failed and could not be restored; it is paused").model_dump_json())
            return
        self._adopt(restored)
        if self.teaching is not None:  # the teaching session held the old brain and map
            await asyncio.to_thread(self._switch_teacher, self.teacher_mode, self.teacher_options)
        self.paused = True
        self._awaiting = None
        self.broadcast(self.status(f"the robot hit an internal error ({type(error).__name__}); it was restored "
                                   "from its log and paused").model_dump_json())

    # ----------------------------------------------------------- publishing
    async def _publish(self) -> None:
        """Turn each tick's output into a TickState (formants, spectrum, PCA) off the lock, in order."""
        while True:
            out = await self._states.get()
            if out is None:
                return
            try:
                async with self.compute:
                    state = await asyncio.to_thread(self._state_of, out)
            except Exception:
                log.exception("robot %s: could not describe tick %s", self.robot.id, out.result.tick)
                continue
            self.broadcast(state.model_dump_json())
            if self.metrics is not None:
                self.metrics.states.add(self.clock.now() - out.due)

    def _state_of(self, out: _TickOutput) -> TickState:
        result = out.result
        action = result.action
        if action is not None:
            self.pca.add(action)
        formants = spectrum = None
        if out.audio is not None:
            formants = utterance_formants(out.audio, self.body.sample_rate)
            spectrum = log_spectrum(out.audio, self.body.sample_rate)
        judgement = out.judgement
        return TickState(
            tick=result.tick,
            time=round(out.now - self.opened_at, 4),
            context_id=result.context_id,
            is_new_context=result.is_new_context,
            reason=result.reason,
            utterance_id=result.utterance_id,
            action=None if action is None else [round(float(v), 6) for v in action],
            hl=None if action is None else {k: round(float(v), 4) for k, v in self.body.hl_values(action).items()},
            pca=self.pca.project(action),
            target_pca=self.pca.project(out.target_action),
            target=out.target,
            distance=None if judgement is None else round(judgement.hl_distance, 6),
            estimate_distance=None if out.estimate_distance is None else round(out.estimate_distance, 6),
            formants=formants,
            spectrum_db=spectrum,
            rewards=list(out.recent),
            reward_balance=out.balance,
            contexts=out.contexts,
        )

    # --------------------------------------------------------- page actions
    async def reward(self, peer: Peer, message: RewardMessage, received: float) -> None:
        """A page's reward: committed, then acknowledged; in turn-taking it starts the next tick at once.

        ``received`` is ``time.perf_counter()`` when the message arrived (for the latency probe).
        """
        if self.teacher_mode != "human":
            peer.send_text(ErrorMessage(code="refused", message=(
                f"the {self.teacher_mode} teacher is rewarding this robot; switch to the human teacher to reward "
                "it yourself")).model_dump_json())
            return
        async with self.lock:
            now = self.clock.now()
            try:
                outcome, reward_id = await asyncio.to_thread(
                    self._apply_reward, message.utterance_id, message.label, now)
            except Exception as error:
                await self._recover(error)
                peer.send_text(ErrorMessage(code="internal", message=(
                    "the reward could not be committed; the robot was restored from its log")).model_dump_json())
                return
            if (outcome.status == "applied" and self.pacing.mode == "turn-taking"
                    and message.utterance_id == self._awaiting and not self.paused):
                self._awaiting = None
                self._latency_from = received
                self._wake_now()
            self._book(message.utterance_id, message.label, outcome.status)
            if outcome.status == "applied":
                peer.undoable.append((reward_id, message.utterance_id, message.label))
        peer.send_text(RewardAck(utterance_id=message.utterance_id, label=message.label, status=outcome.status,
                                 request_id=message.request_id, context_id=outcome.context_id).model_dump_json())
        if self.metrics is not None:
            self.metrics.rewards.add(time.perf_counter() - received)

    def _apply_reward(self, utterance_id: int, label: str, now: float) -> tuple[RewardOutcome, int]:
        row = self.utterance_rows.get(utterance_id)
        if row is None:
            # Not an utterance of this robot's log (never spoken, or too old to be mapped): the brain only
            # closes its due reward windows, as Brain.reward does for an unknown id. The store keeps the
            # event with raw_utterance_id = -(the brain id it named), which no utterance row can have.
            self.brain.expire(now)
            reward_id = self.store.record_reward(-utterance_id, label, source="web", received_at=now, applied=False,
                                                 note="unknown utterance", robot_id=self.robot.id)
            self._durable()
            return RewardOutcome(utterance_id, label, "unknown"), reward_id
        outcome = self.brain.reward(utterance_id, label, now)
        applied = outcome.status == "applied"
        reward_id = self.store.record_reward(row, label, source="web", received_at=now, applied=applied,
                                             note=None if applied else outcome.status, robot_id=self.robot.id)
        self._durable()
        return outcome, reward_id

    def _durable(self) -> None:
        """Wait until what was committed is on the disk (before an acknowledgement; a worker thread)."""
        if self.wal is not None:
            self.wal.sync()

    async def undo(self, peer: Peer, request_id: int | None) -> None:
        """Undo the newest applied reward ``peer`` gave that is not undone yet (see the module notes)."""
        async with self.lock:
            while peer.undoable:
                reward_id, utterance_id, label = peer.undoable.pop()
                try:
                    await asyncio.to_thread(self.store.undo_reward, reward_id, self.clock.now())
                except (ValueError, NotFoundError):
                    continue  # already undone (or gone): try the one before
                await asyncio.to_thread(self._durable)
                self._mark_undone(utterance_id, label)
                peer.send_text(UndoAck(
                    utterance_id=utterance_id, undone=True, learner_affected=True, request_id=request_id,
                    reason="marked undone in the history and left out of the balance; the learner had already "
                           "learned from it and keeps what it learned").model_dump_json())
                return
        peer.send_text(UndoAck(utterance_id=None, undone=False, learner_affected=False, request_id=request_id,
                               reason="nothing to undo: no reward from this page is left to take back"
                               ).model_dump_json())

    def _mark_undone(self, utterance_id: int, label: str) -> None:
        for index in range(len(self.recent) - 1, -1, -1):
            record = self.recent[index]
            if record.utterance_id == utterance_id and record.status == "applied":
                self.recent[index] = record.model_copy(update={"status": "undone"})
                break
        self.balance -= {"good": 1, "bad": -1}.get(label, 0)
        self.counts[label] -= 1

    async def control(self, action: str) -> None:
        """Pause (with a checkpoint) or resume the ticks."""
        if action == "pause" and not self.paused:
            self.paused = True
            self._wake.set()
            async with self.lock:
                await asyncio.to_thread(self._checkpoint)
            self.broadcast(self.status("paused").model_dump_json())
        elif action == "resume" and self.paused:
            self.paused = False
            self._awaiting = self._latency_from = None
            self._wake_now()
            self.broadcast(self.status("resumed").model_dump_json())
        else:
            self.broadcast(self.status(f"already {'paused' if self.paused else 'running'}").model_dump_json())

    async def set_teacher(self, message: TeacherMessage) -> None:
        """Switch teacher (a new store session); raises ValueError for options the teacher refuses."""
        options = {"vowels": list(message.vowels), "error": message.error_rate, "abstain": message.abstain_rate}
        async with self.lock:
            await asyncio.to_thread(self._switch_teacher, message.mode, options)
            self._awaiting = self._latency_from = None
            self._wake_now()
        self.broadcast(self.status(f"teacher: {message.mode}").model_dump_json())

    def _switch_teacher(self, mode: str, options: dict[str, Any]) -> None:
        teacher = self._teacher(mode, options)  # built first: options it refuses change nothing
        if self.session_id is not None:
            self.store.end_session(self.session_id)
            self.session_id = None
        self.teacher_mode, self.teacher_options = mode, options
        self._start_store_session(teacher)

    def _teacher(self, mode: str, options: dict[str, Any]) -> Teacher | None:
        if mode == "human":
            return None
        return create_teacher(mode, self.body, tuple(options["vowels"]),
                              seed=self.brain.config.seed + self.brain.tick_count,
                              error=float(options["error"]), abstain=float(options["abstain"]))

    def _start_store_session(self, teacher: Teacher | None) -> None:
        """A store session for the current teacher; a synthetic ``teacher`` gets its TeachingSession."""
        self.session_id = self.store.start_session(self.robot.id, teacher=self.teacher_mode, config={
            "live": True, "vowels": list(self.teacher_options.get("vowels", DEFAULT_VOWELS)),
            "error": self.teacher_options.get("error", 0.0), "abstain": self.teacher_options.get("abstain", 0.0),
            "delay": 0.0, "pacing": self.pacing.mode, "tick_seconds": self.pacing.tick_seconds,
        })
        self.teaching = None if teacher is None else TeachingSession(
            self.brain, teacher, self.store, self.robot.id, self.session_id, self.pacing, checkpoint_every=0,
            utterance_rows=self.utterance_rows)

    async def set_pacing(self, mode: str, tick_seconds: float) -> None:
        """Change how ticks follow each other; the next tick comes at most ``tick_seconds`` from now.

        Switching to turn-taking while the robot's newest utterance still waits for its reward
        keeps the robot waiting for that reward (up to the turn timeout from when it was spoken).
        """
        async with self.lock:
            self.pacing = Pacing(mode=mode, tick_seconds=tick_seconds, turn_timeout=self.settings.turn_timeout)
            now = self.clock.now()
            self._awaiting = None
            self._next_at = min(self._next_at, now + tick_seconds)
            if self.teaching is not None:
                self.teaching.pacing = self.pacing
                self.teaching.now = min(self.teaching.now, now + tick_seconds)
            elif mode == "turn-taking" and self.brain.outstanding:
                utterance_id, waiting = next(reversed(self.brain.outstanding.items()))
                if utterance_id == self.brain.next_utterance_id - 1:
                    self._awaiting = utterance_id
                    self._next_at = waiting.spoken_at + max(self.pacing.turn_timeout, tick_seconds)
        self._wake.set()
        self.broadcast(self.status(f"pacing: {mode}, {tick_seconds:g} s").model_dump_json())

    def hear(self, samples: np.ndarray, sample_rate: int, echo: bool) -> None:
        """Microphone audio from a page (human teacher only; a synthetic teacher owns the air).

        Raises ValueError for a rate the ear refuses.
        """
        if self.teacher_mode == "human":
            self.mic.push(samples, sample_rate, echo=echo)

    # ------------------------------------------------------------ durability
    def _checkpoint(self) -> None:
        """Save brain + utterance map + session settings (worker thread, under the lock)."""
        tree = checkpoint_tree(self.brain, self.utterance_rows, {
            "clock": self.clock.now(), "teacher": self.teacher_mode, "teacher_options": self.teacher_options,
            "pacing": self.pacing.mode, "tick_seconds": self.pacing.tick_seconds,
        })
        self.store.save_checkpoint(self.robot.id, self.brain.tick_count, tree)
        self.store.update_robot_stats(self.robot.id, ticks=self.brain.tick_count, contexts=len(self.brain.learners))
        self._ticks_since_checkpoint = 0

    async def checkpoint(self) -> None:
        """Checkpoint now (e.g. before a brain export)."""
        async with self.lock:
            await asyncio.to_thread(self._checkpoint)

    async def best_actions(self) -> dict[int, tuple[np.ndarray, int]]:
        """Context id -> (its learner's best action (10,), the learner's steps), read under the lock."""
        async with self.lock:
            return {cid: (learner.best(), learner.steps) for cid, learner in sorted(self.brain.learners.items())}
