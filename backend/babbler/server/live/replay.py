"""A robot's brain from the store: newest checkpoint plus a replay of the events logged after it.

The log is the truth. A checkpoint holds the brain and the map from the brain's utterance
ids (what the protocol and the learners name) to the store's utterance rows; the events
after it (:meth:`babbler.store.Store.events_after`) are fed to the brain again in order:

- a tick row: ``brain.tick(row.context[:715], row.created_at, hearing_self=row.context_id is None)``
  recomputes the tick (the brain is deterministic; the live server hears float32-rounded
  ears, as the log stores them, so the recomputation is exact) and the recomputed context
  and action are checked against the logged ones;
- a reward row naming a known utterance: ``brain.reward(utterance id, label, received_at)``,
  its "applied" checked against the log; a reward that named no utterance only lets the
  brain's reward windows close at its time (what ``Brain.reward`` does for an unknown id);
- an undo: nothing (the learner keeps what it learned; see :mod:`babbler.server.live.session`).

A mismatch is counted and logged, never fatal: the robot opens with the recomputed brain
and the caller checkpoints it at once.
"""

from __future__ import annotations

import logging
from collections.abc import MutableMapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from babbler.brain.brain import Brain, BrainConfig
from babbler.brain.context import EAR_DIM
from babbler.brain.session import UTTERANCE_ROWS_KEPT, UtteranceRows
from babbler.store import RewardRow, RewardUndo, Store, TickRow

__all__ = ["UTTERANCE_MAP_KEPT", "Restored", "checkpoint_tree", "restore_brain"]

log = logging.getLogger(__name__)

UTTERANCE_MAP_KEPT = UTTERANCE_ROWS_KEPT  # newest brain-id -> row entries kept (the brain remembers 4096 resolved ids)


@dataclass
class Restored:
    """A brain rebuilt from the store.

    Attributes:
        brain: the brain, with every logged event applied.
        utterance_rows: brain utterance id -> store utterance row id (newest last).
        live: the ``"live"`` part of the checkpoint tree (session settings), or {}.
        replayed: events replayed after the checkpoint.
        mismatches: replayed events whose recomputation disagreed with the log.
        last_time: the latest time (robot clock, seconds) seen in the checkpoint or the log.
    """

    brain: Brain
    utterance_rows: UtteranceRows = field(default_factory=UtteranceRows)
    live: dict[str, Any] = field(default_factory=dict)
    replayed: int = 0
    mismatches: int = 0
    last_time: float = 0.0


def checkpoint_tree(brain: Brain, utterance_rows: MutableMapping[int, int], live: dict[str, Any]) -> dict[str, Any]:
    """The tree a live robot's checkpoint holds: ``{"brain", "live"}``, the map in ``live``."""
    rows = list(utterance_rows.items())[-UTTERANCE_MAP_KEPT:]
    return {"brain": brain.state_dict(), "live": {**live, "utterance_rows": [[u, r] for u, r in rows]}}


def _rows_of(tree: dict[str, Any]) -> tuple[UtteranceRows, dict[str, Any]]:
    live = tree.get("live") if isinstance(tree.get("live"), dict) else {}
    entries = live.get("utterance_rows")
    if entries is None and isinstance(tree.get("session"), dict):  # a `babbler train` checkpoint
        entries = tree["session"].get("utterance_rows")
    rows = UtteranceRows()
    for entry in entries or []:
        uid, row = entry
        rows[int(uid)] = int(row)
    return rows, {k: v for k, v in live.items() if k != "utterance_rows"}


def restore_brain(store: Store, robot_id: int) -> Restored:
    """Rebuild robot ``robot_id``'s brain (a newborn one when it has no checkpoint yet).

    Raises:
        NotFoundError: no such robot.
        ValueError: the checkpoint does not hold a valid brain.
    """
    robot = store.get_robot(robot_id)
    checkpoint = store.latest_checkpoint(robot_id)
    if checkpoint is None:
        restored = Restored(Brain.create(BrainConfig.from_dict(robot.config)))
        seq = 0
    else:
        tree = checkpoint.brain_tree
        if not isinstance(tree, dict) or not isinstance(tree.get("brain"), dict):
            raise ValueError(f"checkpoint {checkpoint.id} of robot {robot_id} holds no brain")
        rows, live = _rows_of(tree)
        if checkpoint.seq == 0:
            # Saved before this robot logged anything (newborn, or imported from a brain file): any map in
            # it names another database's rows.
            rows = UtteranceRows()
        restored = Restored(Brain.from_state_dict(tree["brain"]), rows, live)
        restored.last_time = float(live.get("clock", 0.0) or 0.0)
        seq = checkpoint.seq
    brain = restored.brain
    rows = restored.utterance_rows
    by_row = {row: uid for uid, row in rows.items()}
    for event in store.events_after(robot_id, seq):
        restored.replayed += 1
        if isinstance(event, TickRow):
            ear = event.context[:EAR_DIM].astype(np.float64)
            result = brain.tick(ear, event.created_at, hearing_self=event.context_id is None)
            same = result.context_id == event.context_id and (
                (result.action is None and event.action is None)
                or (result.action is not None and event.action is not None
                    and np.array_equal(result.action, event.action)))
            if not same or result.tick != event.tick:
                restored.mismatches += 1
                log.warning("robot %s: replay of tick %s disagrees with the log", robot_id, event.tick)
            if result.utterance_id is not None:
                rows[result.utterance_id] = event.id
                by_row[event.id] = result.utterance_id
            restored.last_time = max(restored.last_time, float(event.created_at))
        elif isinstance(event, RewardRow):
            uid = None if event.utterance_id is None else by_row.get(event.utterance_id)
            if uid is None:
                brain.expire(event.received_at)
            else:
                outcome = brain.reward(uid, event.label, event.received_at)
                if (outcome.status == "applied") != event.applied:
                    restored.mismatches += 1
                    log.warning("robot %s: replay of reward %s disagrees with the log", robot_id, event.id)
            restored.last_time = max(restored.last_time, float(event.received_at))
        elif isinstance(event, RewardUndo):
            restored.last_time = max(restored.last_time, float(event.undone_at))
    for waiting in brain.outstanding.values():
        restored.last_time = max(restored.last_time, waiting.spoken_at)
    return restored
