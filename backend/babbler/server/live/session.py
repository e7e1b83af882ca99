"""One robot, live: its tick loop run in real time for the pages connected to it — transport only.

The robot's loop is :class:`babbler.brain.session.TeachingSession`, the same for every teacher and
for ``babbler train`` (clock, pacing, reward delivery, the tick log, checkpoints, resume). A
:class:`LiveSession` holds one robot's loop while a page is connected and does what a server
does: broadcasts the loop's ticks to every page (the utterance frame first, then its
:class:`TickState`), hands microphone chunks and reward buttons to the
:class:`~babbler.teachers.human.HumanTeacher`, and runs brain and store work in worker threads under
the session's lock (heavy parts also take one of the hub's ``compute`` slots). It is opened by
:class:`~.hub.LiveHub` through the loop's resume path and closed with a checkpoint.

Clock, start phase, turn-taking wake-up, undo (which marks a reward undone and leaves the learner
as it is), durability (a reward is acknowledged only once committed to disk) and the detached
grace period are explained in ``docs/decisions/live-session.md``.
"""

from __future__ import annotations

import asyncio
import logging
import random
import time
from collections import deque
from collections.abc import Callable, MutableSequence
from typing import Any, Protocol

import numpy as np

from babbler.brain.brain import RewardOutcome, TickResult
from babbler.brain.clock import RealClock
from babbler.brain.progress import Progress
from babbler.mouth.vowels import CORE_VOWELS
from babbler.perceived_vowel import hear
from babbler.brain.session import Pacing, TeachingSession
from babbler.server.live.replay import restore_brain
from babbler.server.live.views import ActionPCA, log_spectrum, teacher_target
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
from babbler.server.protocol import TEACHER_MODES
from babbler.server.settings import Settings
from babbler.store import NotFoundError, Robot, Store
from babbler.teachers.human import HumanTeacher
from babbler.teachers.microphone import MicrophoneContext
from babbler.teachers.port import RobotTeacher
from babbler.teachers.robot import build_teacher

__all__ = ["UNDO_KEPT", "LiveSession", "Peer", "RobotClock"]

log = logging.getLogger(__name__)

RobotClock = RealClock.for_robot  # a robot's clock, never before its log's newest time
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


def _from_loop(name: str, doc: str) -> Any:
    """A read-only attribute of the session's tick loop."""
    return property(lambda session: getattr(session.loop, name), doc=f"{doc} (The loop's.)")


def _pacing(settings: Settings) -> Pacing:
    """A new live robot's pacing."""
    return Pacing(mode=settings.pacing, tick_seconds=settings.tick_seconds, turn_timeout=settings.turn_timeout)


class LiveSession:
    """The live robot ``robot``; build with :meth:`open` (it resumes the robot's loop from ``store``)."""

    def __init__(self, robot: Robot, store: Store, settings: Settings, loop: TeachingSession,
                 metrics: Metrics | None = None, compute: asyncio.Semaphore | None = None) -> None:
        self.robot = robot
        self.compute = compute or asyncio.Semaphore(1_000_000)  # shared by the hub's robots
        self.store = store
        self.settings = settings
        self.metrics = metrics
        self.paused = False
        self.closed = False
        self.detached = False
        self.lock = asyncio.Lock()
        self.peers: set[Peer] = set()
        self.latencies: deque[float] = deque(maxlen=LATENCIES_KEPT)  # reward received -> next utterance sent (s)
        self.pca = ActionPCA()
        body = loop.brain.body
        self._vowel_targets = {vowel: body.target_action(vowel) for vowel in CORE_VOWELS}  # marked on the PCA plot
        self.progress = Progress(settings.host_curve_points)
        self.orphaned_undo: list[tuple[int, int, str]] = []  # the last page's undoable rewards, for its return
        self.clock = RealClock.for_robot(loop.latest)
        self.opened_at = self.clock.now()
        self.human = HumanTeacher(loop.brain.body.silence_features, settings.voice_rms)
        self.teacher_options: dict[str, Any] = {"vowels": list(DEFAULT_VOWELS), "error": 0.0, "abstain": 0.0}
        self._adopt(loop)
        self._latency_from: float | None = None  # perf_counter of the reward whose next utterance is due
        self._ticked = False  # the session has ticked once
        self._wake = asyncio.Event()
        self._states: asyncio.Queue[tuple[TickResult, dict[str, Any], float] | None] = asyncio.Queue()
        self._task: asyncio.Task | None = None
        self._publisher: asyncio.Task | None = None

    def _adopt(self, loop: TeachingSession) -> None:
        """Run ``loop`` on this session's clock, its events feeding the host view."""
        loop.clock = self.clock
        loop.checkpoint_every = self.settings.checkpoint_every
        loop.listeners = [self._on_event]
        self.loop = loop

    def _on_event(self, event: Any) -> None:
        self.progress.on_event(event)

    # ------------------------------------------------------------- the loop's
    brain = _from_loop("brain", "The robot's brain.")
    utterance_rows = _from_loop("utterance_rows", "Brain utterance id -> store row id.")
    pacing = _from_loop("pacing", "How the ticks follow each other (:class:`Pacing`).")
    session_id = _from_loop("session_id", "The running store session.")
    _awaiting = _from_loop("awaiting", "Turn-taking: the utterance whose reward the robot waits for.")

    @property
    def body(self) -> Any:
        return self.loop.brain.body

    @property
    def teacher_mode(self) -> str:
        """The registry name of the teacher in charge."""
        return self.loop.teacher.name

    @property
    def mic(self) -> MicrophoneContext:
        """The page's microphone (the human teacher's)."""
        return self.human.microphone

    # -------------------------------------------------------------- lifecycle
    @classmethod
    async def open(cls, store: Store, robot_id: int, settings: Settings, metrics: Metrics | None = None,
                   compute: asyncio.Semaphore | None = None,
                   spread: bool = False) -> "LiveSession":
        """Resume robot ``robot_id`` from the store and start ticking (raises NotFoundError).

        ``spread``: other robots are live (or opening at the same time), so the first tick and the
        first checkpoint come at a random point (see "Phase" above); else the first tick is at once.
        """
        robot = await asyncio.to_thread(store.get_robot, robot_id)
        loop = await asyncio.to_thread(restore_brain, store, robot_id, settings.voice_rms, _pacing(settings))
        session = cls(robot, store, settings, loop, metrics, compute)
        await asyncio.to_thread(session._prepare, loop.replayed > 0)
        session.loop.wake()
        if spread:
            session.loop.next_at += random.random() * session.pacing.tick_seconds
            session.loop.ticks_since_checkpoint = random.randrange(settings.checkpoint_every)
        session._task = asyncio.create_task(session._run(), name=f"robot-{robot_id}-ticks")
        session._publisher = asyncio.create_task(session._publish(), name=f"robot-{robot_id}-states")
        return session

    def _prepare(self, checkpoint: bool) -> None:
        """History views, then a new store session with a fresh teacher of the kind saved (worker thread)."""
        history = self.store.utterance_history(self.robot.id, limit=PCA_HISTORY)
        for row in history:
            if row["action"] is not None:
                self.pca.add(np.asarray(row["action"]))
        self.pca.refresh()
        tally = self.store.reward_tally(self.robot.id)
        self.progress = Progress.from_log(history, {"good": tally.good, "none": tally.none, "bad": tally.bad},
                                          self.settings.host_curve_points)
        loop = self.loop
        loop.pacing = Pacing(mode=loop.pacing.mode, tick_seconds=loop.pacing.tick_seconds,
                             turn_timeout=self.settings.turn_timeout)
        saved = loop.teacher_options if isinstance(loop.teacher_options, dict) else {}
        if isinstance(saved.get("vowels"), (list, tuple)):
            self.teacher_options = {"vowels": list(saved["vowels"]), "error": saved.get("error", 0.0),
                                    "abstain": saved.get("abstain", 0.0)}
        mode = loop.named_teacher or self.settings.teacher  # a robot never taught starts with the server's
        mode = mode if mode in TEACHER_MODES else HumanTeacher.name
        try:
            self._start_teacher(mode, self.teacher_options)
        except (ValueError, KeyError, TypeError):
            self._start_teacher(HumanTeacher.name, self.teacher_options)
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
            self._latency_from = None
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
                       paused=self.paused, max_message_bytes=self.settings.max_message_bytes,
                       turn_timeout=self.pacing.turn_timeout, reward_window=self.brain.config.reward_window)

    def status(self, message: str = "") -> StatusMessage:
        return StatusMessage(paused=self.paused, teacher=self.teacher_mode, pacing=self.pacing.mode,
                             tick_seconds=self.pacing.tick_seconds, message=message,
                             turn_timeout=self.pacing.turn_timeout)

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
            delay = self.loop.next_at - self.clock.now()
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
        self.loop.wake()
        self._wake.set()

    async def _tick(self) -> None:
        due = self.loop.next_at
        async with self.lock:
            if self.paused or self.closed or self.detached or self.loop.next_at > self.clock.now():
                return
            try:
                async with self.compute:
                    tick, view, voice, prompt = await asyncio.to_thread(self._compute_tick_frames)
            except Exception as error:
                await self._recover(error)
                return
        due = min(due, tick.time)
        if voice is not None:
            self._broadcast_bytes(voice, self._latency_probe())
        if prompt is not None:
            self._broadcast_bytes(prompt)
        if self.metrics is not None:
            self.metrics.ticks.add(self.clock.now() - due)
        self._states.put_nowait((tick, view, due))
        if self.loop.checkpoint_due:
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

    def _compute_tick_frames(self) -> tuple[TickResult, dict[str, Any], bytes | None, bytes | None]:
        """:meth:`_compute_tick` and the binary frames of its voice and prompt, encoded in this worker thread."""
        tick, view = self._compute_tick()
        rate = self.body.sample_rate
        voice = None if tick.audio is None else encode_audio(KIND_UTTERANCE, tick.utterance_id, rate, tick.audio)
        prompt = None if tick.prompt is None else encode_audio(KIND_PROMPT, 0, rate, tick.prompt)
        return tick, view, voice, prompt

    def _compute_tick(self) -> tuple[TickResult, dict[str, Any]]:
        """One tick of the loop (worker thread, under the lock), and what its state shows then.

        The session's first tick is usually silent (the robot meets the page's first context); with
        the person teaching, the next one follows at once, so the first babble comes a tick sooner.
        """
        first = not self._ticked
        self._ticked = True
        tick = self.loop.step(checkpoint=False)
        if first and tick.audio is None and self.loop.teacher is self.human:
            self.loop.next_at = min(self.loop.next_at, tick.time)
        vowel, target, estimate = teacher_target(self.loop.teacher, self.brain, tick)
        progress = self.progress
        return tick, {
            "target": vowel, "target_action": target, "estimate_distance": estimate,
            "rewards": [RewardRecord(utterance_id=u, label=lbl, status=s) for u, lbl, s in progress.recent],
            "reward_balance": progress.balance, "contexts": len(self.brain.learners),
        }

    def host_row(self) -> dict[str, Any]:
        """What the host view shows of this robot now (read on the event loop, without the lock)."""
        return {
            "id": self.robot.id, "name": self.robot.name, "learner": self.robot.learner, "voice": self.robot.voice,
            "live": bool(self.peers), "pages": len(self.peers), "paused": self.paused or self.detached,
            "teacher": self.teacher_mode, "ticks": self.brain.tick_count, "contexts": len(self.brain.learners),
            **self.progress.row(),
        }

    async def _recover(self, error: Exception) -> None:
        """After a failed brain or store step (the brain may disagree with the log): resume the loop from
        the log, pause, and tell the pages. Called under the lock."""
        log.error("robot %s: %s: %s; restoring it from its log", self.robot.id, type(error).__name__, error)
        try:
            loop = await asyncio.to_thread(restore_brain, self.store, self.robot.id, self.settings.voice_rms,
                                           self.pacing)
        except Exception:
            log.exception("robot %s: could not be restored", self.robot.id)
            self.paused = True
            self.broadcast(self.status("the robot failed and could not be restored; it is paused").model_dump_json())
            return
        mode, pacing = self.teacher_mode, self.pacing
        loop.pacing = pacing
        self._adopt(loop)
        if mode == HumanTeacher.name:
            loop.set_teacher(self.human, loop.teacher_options, loop.session_id)
        else:  # the synthetic teacher's state went with the failed loop: a fresh one, in a new store session
            await asyncio.to_thread(self._switch_teacher, mode, self.teacher_options)
        self.paused = True
        self.broadcast(self.status(f"the robot hit an internal error ({type(error).__name__}); it was restored "
                                   "from its log and paused").model_dump_json())

    # ----------------------------------------------------------- publishing
    async def _publish(self) -> None:
        """Turn each tick into a TickState (formants, spectrum, PCA) off the lock, in order."""
        while True:
            item = await self._states.get()
            if item is None:
                return
            tick, view, due = item
            try:
                async with self.compute:
                    state = await asyncio.to_thread(self._state_of, tick, view)
            except Exception:
                log.exception("robot %s: could not describe tick %s", self.robot.id, tick.tick)
                continue
            self.broadcast(state.model_dump_json())
            if self.metrics is not None:
                self.metrics.states.add(self.clock.now() - due)

    def _state_of(self, tick: TickResult, view: dict[str, Any]) -> TickState:
        action = tick.action
        if action is not None:
            self.pca.add(action)
        formants = spectrum = hearing = None
        if tick.audio is not None:
            hearing = hear(tick.audio, self.body.sample_rate, self.robot.voice)
            formants = [None, None, None] if hearing.formants is None else [round(f, 1) for f in hearing.formants]
            spectrum = log_spectrum(tick.audio, self.body.sample_rate)
        judgement = tick.judgement
        estimate = view["estimate_distance"]
        heard = None if hearing is None else hearing.vowel
        return TickState(
            tick=tick.tick,
            time=round(tick.time - self.opened_at, 4),
            context_id=tick.context_id,
            is_new_context=tick.is_new_context,
            reason=tick.reason,
            utterance_id=tick.utterance_id,
            action=None if action is None else [round(float(v), 6) for v in action],
            hl=None if tick.hl is None else {k: round(float(v), 4) for k, v in tick.hl.items()},
            pca=self.pca.project(action),
            target_pca=self.pca.project(view["target_action"]),
            vowel_pca=None if self.pca.basis is None else {
                vowel: self.pca.project(target) for vowel, target in self._vowel_targets.items()},
            target=view["target"],
            distance=None if judgement is None else round(judgement.hl_distance, 6),
            estimate_distance=None if estimate is None else round(estimate, 6),
            formants=formants,
            spectrum_db=spectrum,
            rewards=view["rewards"],
            reward_balance=view["reward_balance"],
            contexts=view["contexts"],
            nearest_vowel=heard,
            nearest_bark=None if heard is None else round(hearing.distances[heard], 3),
            closeness=None if heard is None else hearing.closeness_to(heard),
            vowel_bark=None if heard is None else {k: round(v, 3) for k, v in hearing.distances.items()},
        )

    # --------------------------------------------------------- page actions
    async def reward(self, peer: Peer, message: RewardMessage, received: float) -> None:
        """A page's reward: committed, then acknowledged; in turn-taking it starts the next tick at once.

        ``received`` is ``time.perf_counter()`` when the message arrived (for the latency probe).
        """
        if self.loop.teacher is not self.human:
            peer.send_text(ErrorMessage(code="refused", message=(
                f"the {self.teacher_mode} teacher is rewarding this robot; switch to the human teacher to reward "
                "it yourself")).model_dump_json())
            return
        async with self.lock:
            awaited = self.loop.awaiting
            try:
                outcome = await asyncio.to_thread(self._apply_reward, message.utterance_id, message.label)
            except Exception as error:
                await self._recover(error)
                peer.send_text(ErrorMessage(code="internal", message=(
                    "the reward could not be committed; the robot was restored from its log")).model_dump_json())
                return
            if (outcome.status in ("applied", "late") and self.pacing.mode == "turn-taking"
                    and message.utterance_id == awaited and not self.paused):
                # The teacher has answered: the robot takes its turn now. (A late reward, after the brain's
                # reward window, is recorded, not learned, but it still ends the wait.)
                self.loop.next_at = min(self.loop.next_at, self.clock.now())
                self._latency_from = received
                self._wake.set()  # the loop's next tick is due now
            if outcome.status == "applied" and outcome.reward_id is not None:
                peer.undoable.append((outcome.reward_id, message.utterance_id, message.label))
        peer.send_text(RewardAck(utterance_id=message.utterance_id, label=message.label, status=outcome.status,
                                 request_id=message.request_id, context_id=outcome.context_id).model_dump_json())
        if self.metrics is not None:
            self.metrics.rewards.add(time.perf_counter() - received)

    def _apply_reward(self, utterance_id: int, label: str) -> RewardOutcome:
        """The page's reward through the human teacher, delivered and on the disk (worker thread)."""
        self.human.give(utterance_id, label, arrival=self.clock.now())
        outcomes = self.loop.deliver()
        self.store.make_durable()
        return next(o for o in reversed(outcomes) if o.utterance_id == utterance_id)

    async def undo(self, peer: Peer, request_id: int | None) -> None:
        """Undo the newest applied reward ``peer`` gave that is not undone yet (see the module notes)."""
        async with self.lock:
            while peer.undoable:
                reward_id, utterance_id, label = peer.undoable.pop()
                try:
                    await asyncio.to_thread(self.store.undo_reward, reward_id, self.clock.now())
                except (ValueError, NotFoundError):
                    continue  # already undone (or gone): try the one before
                await asyncio.to_thread(self.store.make_durable)
                self.progress.undone(utterance_id, label)
                peer.send_text(UndoAck(
                    utterance_id=utterance_id, undone=True, learner_affected=True, request_id=request_id,
                    reason="marked undone in the history and left out of the balance; the learner had already "
                           "learned from it and keeps what it learned").model_dump_json())
                return
        peer.send_text(UndoAck(utterance_id=None, undone=False, learner_affected=False, request_id=request_id,
                               reason="nothing to undo: no reward from this page is left to take back"
                               ).model_dump_json())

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
            self._latency_from = None
            self._wake_now()
            self.broadcast(self.status("resumed").model_dump_json())
        else:
            self.broadcast(self.status(f"already {'paused' if self.paused else 'running'}").model_dump_json())

    async def set_teacher(self, message: TeacherMessage) -> None:
        """Switch teacher (a new store session, unless it is the running teacher with the same options);
        raises ValueError for options the teacher refuses."""
        options = {"vowels": list(message.vowels), "error": message.error_rate, "abstain": message.abstain_rate}
        async with self.lock:
            await asyncio.to_thread(self._switch_teacher, message.mode, options)
            self._latency_from = None
            self._wake_now()
        self.broadcast(self.status(f"teacher: {message.mode}").model_dump_json())

    def _switch_teacher(self, mode: str, options: dict[str, Any]) -> None:
        if self.session_id is not None and mode == self.teacher_mode and (
                mode == HumanTeacher.name or options == self.teacher_options):
            return  # the same teacher again (a page's repeated message) is the same teaching session
        teacher = self._teacher(mode, options)  # built first: options it refuses change nothing
        if self.session_id is not None:
            self.store.end_session(self.session_id)
        self._start_teacher(mode, options, teacher)

    def _teacher(self, mode: str, options: dict[str, Any]) -> RobotTeacher:
        if mode == HumanTeacher.name:
            return self.human
        seed = self.brain.config.seed + self.brain.tick_count
        return build_teacher(mode, self.body, {**options, "seed": seed})

    def _start_teacher(self, mode: str, options: dict[str, Any], teacher: RobotTeacher | None = None) -> None:
        """Hand the loop to ``mode``'s teacher in a new store session (worker thread)."""
        teacher = teacher or self._teacher(mode, options)
        self.teacher_options = dict(options)
        # The seed is kept so that a replay of this session rebuilds its teacher as it was.
        config = {"live": True, "vowels": list(options.get("vowels", DEFAULT_VOWELS)),
                  "error": options.get("error", 0.0), "abstain": options.get("abstain", 0.0), "delay": 0.0,
                  "seed": self.brain.config.seed + self.brain.tick_count,
                  "pacing": self.pacing.mode, "tick_seconds": self.pacing.tick_seconds}
        session_id = self.store.start_session(self.robot.id, teacher=mode, config=config)
        self.loop.set_teacher(teacher, config, session_id)

    async def set_pacing(self, mode: str, tick_seconds: float, turn_timeout: float | None = None) -> None:
        """Change how ticks follow each other (the loop's rule: :meth:`TeachingSession.set_pacing`);
        ``turn_timeout`` (s) None keeps the current one."""
        timeout = self.pacing.turn_timeout if turn_timeout is None else turn_timeout
        async with self.lock:
            self.loop.set_pacing(Pacing(mode=mode, tick_seconds=tick_seconds, turn_timeout=timeout))
        self._wake.set()
        wait = f", waits up to {timeout:g} s for a reward" if mode == "turn-taking" else ""
        self.broadcast(self.status(f"pacing: {mode}, {tick_seconds:g} s{wait}").model_dump_json())

    def hear(self, samples: np.ndarray, sample_rate: int, echo: bool) -> None:
        """Microphone audio from a page (human teacher only; a synthetic teacher owns the air).

        Raises ValueError for a rate the ear refuses.
        """
        if self.loop.teacher is self.human:
            self.human.listen(samples, sample_rate, echo=echo)

    # ------------------------------------------------------------ durability
    def _checkpoint(self) -> None:
        """The loop's checkpoint (worker thread, under the lock)."""
        self.loop.checkpoint()

    async def checkpoint(self) -> None:
        """Checkpoint now (e.g. before a brain export)."""
        async with self.lock:
            await asyncio.to_thread(self._checkpoint)

    async def best_actions(self) -> dict[int, tuple[np.ndarray, int]]:
        """Context id -> (its learner's best action (10,), the learner's steps), read under the lock."""
        async with self.lock:
            return {cid: (learner.best(), learner.steps) for cid, learner in sorted(self.brain.learners.items())}
