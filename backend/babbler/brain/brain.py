"""The brain: one tick of the developmental robot, and rewards attributed by utterance id.

One tick (thesis §4.1, Fig. 4.1), given what the ear heard in the last second:

1. context = [ear (715), mouth (10)], each block variance-normalised (:mod:`.context`);
2. the IHDR tree looks the context up (``update``: merge into the nearest prototype, or
   store a new one when it is further than δ); a context whose requests have come to form
   two sounds more than δ apart is split in two (:mod:`.split`);
3. a **new** context gets a fresh learner and the robot keeps silent (it has nothing to
   say yet in a situation it never met); a **known** one asks its learner for an action,
   which the mouth utters.

The robot does not answer its own voice: when the last second was filled by its own
utterance, the tick only listens (the context still feeds the normaliser's statistics).
That gives the alternation of the thesis's stage 2 (teacher prompt, robot answer) and
keeps the contexts that the robot answers to the ones other people make.

Rewards (any time) name the utterance they judge. A reward is *applied* to the learner of
that utterance's context if it arrives within ``reward_window`` seconds of the utterance
and before that utterance was resolved; otherwise it is *late*, *duplicate* or *unknown*
and only recorded. An utterance whose window closes without reward is resolved as "no
reward came" (``feedback(None)``). While a context's last utterance waits for its reward,
meeting that context again yields silence rather than a second utterance: the learner
contract is strictly propose → feedback.

Everything is a function of the sequence of calls (tick inputs, rewards, their times) and
the seed, so a brain restored from a checkpoint and fed the logged events after it ends in
exactly the same state: that is how a killed session resumes (:mod:`.session`).
"""

from __future__ import annotations

from collections import OrderedDict, deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from babbler import learners as learner_registry
from babbler.body import Body
from babbler.brain.babbling import learner_options, robot_learner
from babbler.brain.context import CONTEXT_DIM, EAR_DIM, ContextNormalizer
from babbler.brain.split import TwoSounds
from babbler.ear.request import CURRENT_VIEW
from babbler.learners.abilities import CrossContextQueue
from babbler.memory.tree import IHDRTree

# 2: the context's ear block is read through an ear view (``normalizer.ear_view``); a version-1
# brain has none and keeps hearing the raw frames ("frames"), in whose units its memory lies.
# The view's name is the version of the ear's computation: a brain keeps the view (and δ) it was
# born with ("voiced-mean" for the first version-2 brains, "voiced-envelope" since).
BRAIN_STATE_VERSION = 2
READABLE_BRAIN_VERSIONS = (1, 2)
PROTOTYPE_QUEUE = 3  # the brain's prototype updating queue across contexts (HCGS's own default length)


@dataclass(frozen=True)
class BrainConfig:
    """Settings of one robot's brain.

    Attributes
    ----------
    learner
        registry name of the per-context learner (``babbler.learners.names()``);
        ``"default"`` is the robot's default (:func:`~babbler.brain.babbling.robot_learner`).
    voice
        the robot's voice ("man", "woman", "child").
    seed
        master seed; learners are seeded from it and their context id.
    delta
        IHDR novelty threshold in normalised-context units (see :mod:`.context`); why 6.0 (5.5
        for the ``"voiced-mean"`` view of version-2 brains, which keep their own):
        ``docs/decisions/one-vowel-one-context.md``.
    reward_window
        seconds after an utterance during which its reward is applied.
    leaf_cap
        IHDR prototypes per leaf.
    babbling
        start each context's learner with the babbling prior around the rest
        posture (:mod:`.babbling`) when the learner takes one.
    """

    learner: str = "default"
    voice: str = "child"
    seed: int = 0
    delta: float = 6.0
    reward_window: float = 3.0
    leaf_cap: int = 200
    babbling: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "learner", robot_learner(self.learner))

    def to_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> "BrainConfig":
        """Inverse of :meth:`to_dict`; a config saved before ``babbling`` existed had none (False), and
        one saved with learner ``"default"`` meant PBR (:func:`babbler.learners.resolve_saved`)."""
        values = {"babbling": False, **values}
        if isinstance(values.get("learner"), str):
            values["learner"] = learner_registry.resolve_saved(values["learner"])
        return cls(**values)


@dataclass(frozen=True)
class TickResult:
    """What one tick did: the robot's one in-memory tick (the store's row is the other shape).

    :meth:`Brain.tick` fills the brain's part; the tick loop (:mod:`babbler.brain.session`)
    adds the rest with :func:`dataclasses.replace`.

    Attributes
    ----------
    tick
        tick index (0-based).
    context_id
        IHDR prototype id of the context, or None for a listening tick.
    is_new_context
        whether the context was stored as new this tick.
    utterance_id
        id of the utterance spoken, or None when silent.
    action : (10,)
        unit-box action uttered, or None.
    raw_context : (725,) float32
        context before normalisation (ear, mouth) — what the log keeps.
    reason
        why the robot was silent ("new context", "own voice", "awaiting reward") or "spoke".
    time
        the loop's clock at the tick (s).
    audio : (n,) float32
        the utterance as rendered, or None (silent, or not rendered in a replay).
    hl
        the action's 10 HL values in physical units (name -> value), or None.
    prompt : (n,) float32
        the teacher's prompt that fills the next second, or None.
    judgement
        what the teacher made of the utterance (a synthetic teacher's
        :class:`~babbler.teachers.vowel_teachers.Judgement`), or None.
    rewards
        the rewards delivered just before this tick, in order.
    row
        the store's id of the tick's row (None until logged).
    """

    tick: int
    context_id: int | None
    is_new_context: bool
    utterance_id: int | None
    action: np.ndarray | None
    raw_context: np.ndarray
    reason: str
    time: float = 0.0
    audio: np.ndarray | None = None
    hl: dict[str, float] | None = None
    prompt: np.ndarray | None = None
    judgement: Any = None
    rewards: tuple["RewardOutcome", ...] = ()
    row: int | None = None

    @property
    def result(self) -> "TickResult":
        """The tick itself, so that ``report.result.action`` reads as ``report.action``."""
        return self

    @property
    def now(self) -> float:
        """Same as :attr:`time`."""
        return self.time


@dataclass
class _Outstanding:
    context_id: int
    spoken_at: float


class ResolvedUtterances:
    """The most recent resolved utterance ids and where each went, in fixed memory.

    Tells a reward for a resolved utterance (*duplicate*, or *late* when its window closed with
    no reward: context -1) from one naming an id never spoken (*unknown*). A ring indexed by
    ``id % capacity`` keeps the newest ``capacity`` ids (ids only grow, and an utterance is
    resolved within its reward window, long before ``capacity`` newer ones), in 2 × 8 bytes
    each: a dict cost ~116 bytes an entry and grew for the first hour of every robot.
    """

    def __init__(self, capacity: int = 4096) -> None:
        self._ids = np.full(capacity, -1, dtype=np.int64)
        self._contexts = np.zeros(capacity, dtype=np.int64)

    def add(self, utterance_id: int, context_id: int) -> None:
        slot = utterance_id % len(self._ids)
        if utterance_id >= self._ids[slot]:
            self._ids[slot], self._contexts[slot] = utterance_id, context_id

    def get(self, utterance_id: int) -> int | None:
        """The context id it went to (-1: resolved without reward), or None if not remembered."""
        slot = utterance_id % len(self._ids)
        return int(self._contexts[slot]) if self._ids[slot] == utterance_id else None

    def items(self) -> list[tuple[int, int]]:
        """(utterance id, context id) pairs remembered, oldest first."""
        kept = np.flatnonzero(self._ids >= 0)
        order = kept[np.argsort(self._ids[kept])]
        return [(int(self._ids[i]), int(self._contexts[i])) for i in order]


@dataclass(frozen=True)
class RewardOutcome:
    """Where a reward went: status is "applied", "late", "duplicate" or "unknown".

    ``arrival`` is when it arrived (s), ``source`` who gave it and ``reward_id`` its row in
    the store, once the tick loop has logged it.
    """

    utterance_id: int
    label: str
    status: str
    context_id: int | None = None
    arrival: float | None = None
    source: str = ""
    reward_id: int | None = None


@dataclass
class Brain:
    """The robot's brain: normaliser, IHDR memory, a learner per context, reward book-keeping.

    Build with :meth:`create`; save with :meth:`state_dict` / :meth:`from_state_dict`.
    """

    config: BrainConfig
    body: Body
    normalizer: ContextNormalizer
    memory: IHDRTree
    learners: dict[int, learner_registry.Learner] = field(default_factory=dict)
    tick_count: int = 0
    next_utterance_id: int = 1
    outstanding: OrderedDict[int, _Outstanding] = field(default_factory=OrderedDict)
    resolved: ResolvedUtterances = field(default_factory=ResolvedUtterances)
    last_action: np.ndarray | None = None
    # (context id, reorganisation count, micro-cluster index) of the last prototypes visited, newest first
    recent_prototypes: deque[tuple[int, int, int]] = field(default_factory=lambda: deque(maxlen=PROTOTYPE_QUEUE))
    # per context, the running centres of the requests filed under it (when to split it)
    sounds: dict[int, TwoSounds] = field(default_factory=dict)

    @classmethod
    def create(cls, config: BrainConfig, ear_view: str = CURRENT_VIEW) -> "Brain":
        """A newborn brain: empty memory, normaliser primed with the body's calibration; its ear block is
        read through ``ear_view`` (:data:`babbler.ear.request.EAR_VIEWS`; another than the current one
        only to compare with the robot of an older version)."""
        body = Body(config.voice)
        ear_prior, mouth_prior = body.calibration(ear_view)
        return cls(
            config=config,
            body=body,
            normalizer=ContextNormalizer(ear_prior, mouth_prior, mouth_center=body.rest_action, ear_view=ear_view),
            memory=IHDRTree(CONTEXT_DIM, leaf_capacity=config.leaf_cap, novelty_threshold=config.delta,
                            search_width=3, seed=config.seed),
        )

    # ------------------------------------------------------------------ ticks
    def tick(self, ear: np.ndarray, now: float, hearing_self: bool = False) -> TickResult:
        """Run one tick at time ``now`` (seconds) on the ear vector (715,) of the last second.

        ``hearing_self`` says that the last second was filled by the robot's own utterance
        (the caller owns the air: it knows what was playing).
        """
        ear = np.asarray(ear, dtype=np.float64)
        if ear.shape != (EAR_DIM,) or not np.all(np.isfinite(ear)):
            raise ValueError(f"the ear vector must be finite with shape ({EAR_DIM},), got {ear.shape}")
        self.expire(now)
        tick = self.tick_count
        self.tick_count += 1
        # The mouth holds its last action while the robot hears itself, and rests otherwise.
        mouth = self.last_action if hearing_self and self.last_action is not None else self.body.rest_action
        raw = np.concatenate([ear, mouth]).astype(np.float32)
        if hearing_self:
            return TickResult(tick, None, False, None, None, raw, "own voice")
        request = self.normalizer.normalize(ear, mouth)
        found = self.memory.update(request)
        context_id = int(found.prototype_id)
        if found.is_new:
            # The scales follow the *distinct* contexts the memory holds (see .context): a sound
            # heard again and again (silence above all) must not move the metric under which
            # its own prototype was stored, nor may the robot's own babble.
            self.normalizer.observe(ear, mouth)
            self.learners[context_id] = self._new_learner(context_id)
            return TickResult(tick, context_id, True, None, None, raw, "new context")
        split_off = self._split_if_two_sounds(context_id, request)
        if split_off is not None:
            self.learners[split_off] = self._new_learner(split_off)
            if self.memory.retrieve(request).prototype_id == split_off:
                return TickResult(tick, split_off, True, None, None, raw, "new context")
        learner = self.learners[context_id]
        if learner.pending is not None:
            return TickResult(tick, context_id, False, None, None, raw, "awaiting reward")
        action = learner.propose()
        utterance_id = self.next_utterance_id
        self.next_utterance_id += 1
        self.outstanding[utterance_id] = _Outstanding(context_id, now)
        self.last_action = action
        return TickResult(tick, context_id, False, utterance_id, action, raw, "spoke")

    def _split_if_two_sounds(self, context_id: int, request: np.ndarray) -> int | None:
        """Note ``request`` (725,) under context ``context_id``; if the context now holds two sounds, store
        the second as a new prototype and return its id (None otherwise)."""
        sounds = self.sounds.setdefault(context_id, TwoSounds(CONTEXT_DIM))
        sounds.observe(request, self.config.delta)
        if not sounds.holds_two(self.config.delta):
            return None
        return int(self.memory.update(sounds.split_off(), novel=True).prototype_id)

    def _new_learner(self, context_id: int) -> learner_registry.Learner:
        seed = int(np.random.SeedSequence([self.config.seed, context_id]).generate_state(1)[0])
        return learner_registry.create(
            self.config.learner, dim=10, start=self.body.rest_action, seed=seed, repair=self.body.repair,
            **learner_options(self.config.learner, self.config.babbling),
        )

    # ---------------------------------------------------------------- rewards
    def reward(self, utterance_id: int, label: str, now: float) -> RewardOutcome:
        """Attribute ``label`` ("good"/"none"/"bad") to utterance ``utterance_id`` at time ``now``."""
        learner_registry.base.check_label(label)
        if label is None:
            raise ValueError("a reward needs a label; 'no reward' is the absence of a call")
        self.expire(now)
        waiting = self.outstanding.pop(utterance_id, None)
        if waiting is not None:
            self._feedback(waiting.context_id, label)
            self.resolved.add(utterance_id, waiting.context_id)
            return RewardOutcome(utterance_id, label, "applied", waiting.context_id, arrival=now)
        context_id = self.resolved.get(utterance_id)
        if context_id is not None:
            if context_id >= 0:
                return RewardOutcome(utterance_id, label, "duplicate", context_id, arrival=now)
            return RewardOutcome(utterance_id, label, "late", arrival=now)
        return RewardOutcome(utterance_id, label, "unknown", arrival=now)

    def expire(self, now: float) -> list[int]:
        """Resolve utterances whose reward window closed before ``now`` as "no reward came"."""
        expired = []
        while self.outstanding:
            utterance_id, waiting = next(iter(self.outstanding.items()))
            if now - waiting.spoken_at <= self.config.reward_window:
                break
            self.outstanding.popitem(last=False)
            self._feedback(waiting.context_id, None)
            # Negative marks "resolved without reward": a reward arriving now is late, not a duplicate.
            self.resolved.add(utterance_id, -1)
            expired.append(utterance_id)
        return expired

    def _feedback(self, context_id: int, label: str | None) -> None:
        """Give ``label`` to the context's learner; with HCGS, carry the update along the brain's queue.

        Thesis §5.2.5: the prototype updating queue holds the last few prototypes the robot
        visited, in any context. A learner's own queue covers its context; here a rewarded
        prototype's fresh Q flows (eq. 5.19) to the recent prototypes of *other* contexts,
        most recent first, for learners that declare
        :class:`~babbler.learners.abilities.CrossContextQueue` (HCGS).
        """
        learner = self.learners[context_id]
        learner.feedback(label)
        if not isinstance(learner, CrossContextQueue):
            return
        key = learner.last_prototype
        if key is None:
            return
        if label is not None:
            value = learner.prototype_value(key)
            for other, generation, index in self.recent_prototypes:
                if value is None:  # a stale key ends the chain
                    break
                if other != context_id:  # the learner's own queue already covered its context
                    value = self.learners[other].propagate((generation, index), value)
        self.recent_prototypes.appendleft((context_id, *key))

    # ---------------------------------------------------------------- queries
    def best_action(self, context_id: int) -> np.ndarray:
        """(10,) the learner's current best estimate for context ``context_id``."""
        if context_id not in self.learners:
            raise KeyError(f"unknown context {context_id}")
        return self.learners[context_id].best()

    def lookup(self, ear: np.ndarray) -> tuple[int, float]:
        """(context id, distance) of the stored context nearest to what ``ear`` (715,) would make; read-only."""
        found = self.memory.retrieve(self.normalizer.normalize(ear, self.body.rest_action), k=3)
        return int(found.prototype_id), float(found.distance)

    # ----------------------------------------------------------- persistence
    def state_dict(self) -> dict[str, Any]:
        """Everything the brain knows, as plain values (see :mod:`babbler.serialization`)."""
        return {
            "version": BRAIN_STATE_VERSION,
            "config": self.config.to_dict(),
            "normalizer": self.normalizer.state_dict(),
            "memory": self.memory.state_dict(),
            "learners": {str(cid): learner.state_dict() for cid, learner in self.learners.items()},
            "tick_count": self.tick_count,
            "next_utterance_id": self.next_utterance_id,
            "outstanding": [[uid, w.context_id, w.spoken_at] for uid, w in self.outstanding.items()],
            "resolved": [[uid, cid] for uid, cid in self.resolved.items()],
            "last_action": self.last_action,
            "recent_prototypes": [list(entry) for entry in self.recent_prototypes],
            "sounds": {str(cid): sounds.state_dict() for cid, sounds in self.sounds.items()},
        }

    @classmethod
    def from_state_dict(cls, state: dict[str, Any]) -> "Brain":
        """Rebuild a brain; raises ValueError with a reason on any inconsistency."""
        validate_brain_tree(state)
        config = BrainConfig.from_dict(state["config"])
        body = Body(config.voice)
        brain = cls(
            config=config,
            body=body,
            normalizer=ContextNormalizer.from_state_dict(state["normalizer"]),
            memory=IHDRTree.from_state_dict(state["memory"]),
        )
        for cid, learner_state in state["learners"].items():
            brain.learners[int(cid)] = learner_registry.restore(learner_state, repair=body.repair)
        brain.tick_count = int(state["tick_count"])
        brain.next_utterance_id = int(state["next_utterance_id"])
        for uid, cid, spoken_at in state["outstanding"]:
            if int(cid) not in brain.learners:
                raise ValueError(f"outstanding utterance {uid} names unknown context {cid}")
            brain.outstanding[int(uid)] = _Outstanding(int(cid), float(spoken_at))
        for uid, cid in state["resolved"]:
            brain.resolved.add(int(uid), int(cid))
        if state.get("last_action") is not None:
            brain.last_action = np.asarray(state["last_action"], dtype=np.float64)
        for entry in state.get("recent_prototypes", []):  # absent in brains saved before the queue
            if len(entry) != 3 or int(entry[0]) not in brain.learners:
                raise ValueError(f"recent prototype {entry!r} names no known context")
            brain.recent_prototypes.append(tuple(int(v) for v in entry))
        sounds = state.get("sounds", {})  # absent in brains saved before contexts could split
        if not isinstance(sounds, dict):
            raise ValueError("brain field 'sounds' must be a mapping of context ids")
        for cid, entry in sounds.items():
            if not (isinstance(cid, str) and cid.lstrip("-").isdigit() and int(cid) in brain.learners):
                raise ValueError(f"sound centres name no known context: {cid!r}")
            brain.sounds[int(cid)] = TwoSounds.from_state_dict(entry, CONTEXT_DIM)
        return brain


_CONFIG_TYPES = {"learner": str, "voice": str, "seed": int, "delta": (int, float), "reward_window": (int, float),
                 "leaf_cap": int, "babbling": bool}
_CONFIG_OPTIONAL = frozenset({"babbling"})


def validate_brain_tree(state: Any) -> None:
    """Check the top-level shape of a brain state (deep checks happen while rebuilding).

    Raises
    ------
    ValueError
        naming the first problem found.
    """
    if not isinstance(state, dict):
        raise ValueError("a brain must be a mapping")
    version = state.get("version")
    if isinstance(version, bool) or version not in READABLE_BRAIN_VERSIONS:
        raise ValueError(f"unsupported brain state version {version!r} (readable: {READABLE_BRAIN_VERSIONS})")
    for key, kind in [("config", dict), ("normalizer", dict), ("memory", dict), ("learners", dict),
                      ("tick_count", int), ("next_utterance_id", int), ("outstanding", list), ("resolved", list)]:
        if not isinstance(state.get(key), kind) or isinstance(state.get(key), bool):
            raise ValueError(f"brain field {key!r} is missing or not a {kind.__name__}")
    config = state["config"]
    if not set(_CONFIG_TYPES) - _CONFIG_OPTIONAL <= set(config) <= set(_CONFIG_TYPES):
        optional = ", ".join(sorted(_CONFIG_OPTIONAL))
        raise ValueError(f"brain config must have the keys {sorted(_CONFIG_TYPES)} ({optional} optional)")
    for key, kind in _CONFIG_TYPES.items():
        if key not in config:
            continue
        if not isinstance(config[key], kind) or (isinstance(config[key], bool) and kind is not bool):
            raise ValueError(f"brain config {key!r} has the wrong type")
    if not learner_registry.is_known(config["learner"]):
        raise ValueError(f"brain config names unknown learner {config['learner']!r}")
    if state["tick_count"] < 0 or state["next_utterance_id"] < 1:
        raise ValueError("brain counters are out of range")
    for entry in state["outstanding"]:
        if not (isinstance(entry, list) and len(entry) == 3):
            raise ValueError("brain outstanding entries must be [utterance id, context id, time]")
    for entry in state["resolved"]:
        if not (isinstance(entry, list) and len(entry) == 2):
            raise ValueError("brain resolved entries must be [utterance id, context id]")
    for cid in state["learners"]:
        if not cid.lstrip("-").isdigit():
            raise ValueError(f"learner key {cid!r} is not a context id")
