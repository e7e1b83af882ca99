"""Retention (schema version 2): a tick's context is kept while a kept checkpoint may replay it and
dropped after; every tick row, reward and checkpoint stays; a version-1 database migrates to it."""

import sqlite3

import numpy as np
import pytest

from babbler.store import MIGRATIONS, TickRecord, open_store
from babbler.store.brain_file import encode_brain
from babbler.store.database import CHECKPOINTS_KEPT

EVERY = 5  # ticks between checkpoints here


def _tick(robot: int, session: int, tick: int) -> TickRecord:
    rng = np.random.default_rng(tick)
    return TickRecord(session, robot, tick, tick % 3, tick % 3 == 0, rng.standard_normal(725).astype(np.float32),
                      rng.random(10), None, "st1", "a", 0.5, float(tick))


def _teach(store, robot: int, session: int, ticks: range) -> None:
    for tick in ticks:
        utterance = store.record_tick(_tick(robot, session, tick))
        store.record_reward(utterance, "good", "st1", float(tick), True)
        if tick % EVERY == EVERY - 1:
            store.save_checkpoint(robot, tick + 1, {"w": [tick]})


def _contexts(store, robot: int) -> dict[int, int]:
    return {row.tick: row.context.size for row in store.ticks_after(robot, -1)}


def test_contexts_behind_every_kept_checkpoint_are_dropped_and_nothing_else(store) -> None:
    robot = store.create_robot("Ada", "default", "child", {})
    session = store.start_session(robot, "st1", {})
    _teach(store, robot, session, range(40))
    kept = range(40 - EVERY * (CHECKPOINTS_KEPT - 1), 40)  # the ticks after the oldest kept checkpoint
    sizes = _contexts(store, robot)
    assert sorted(sizes) == list(range(40))
    assert {tick for tick, size in sizes.items() if size} == set(kept)
    for row in store.ticks_after(robot, kept[0] - 1):
        np.testing.assert_array_equal(row.context, _tick(robot, session, row.tick).context)
    assert store.reward_tally(robot).good == 40
    replayed = [event for event in store.events_after(robot, store.latest_checkpoint(robot).seq)]
    assert replayed == []  # the last tick was checkpointed: nothing to replay, nothing lost


@pytest.mark.parametrize("checkpointed", [True, False])
def test_a_version_1_database_migrates(tmp_path, checkpointed: bool) -> None:
    path = tmp_path / "v1.sqlite3"
    with open_store(path, migrations=MIGRATIONS[:1]) as old:
        robot = old.create_robot("Ada", "default", "child", {})
        session = old.start_session(robot, "st1", {})
    with sqlite3.connect(path) as db:  # rows as version 1 wrote them: the context in the tick's row
        for tick in range(12):
            record = _tick(robot, session, tick)
            for table in ("utterances", "rewards"):
                seq = db.execute("UPDATE robots SET last_seq = last_seq + 1 WHERE id = ? RETURNING last_seq",
                                 (robot,)).fetchone()[0]
                if table == "utterances":
                    utterance = db.execute(
                        "INSERT INTO utterances (session_id, robot_id, tick, seq, context_id, is_new_context, context,"
                        " action, teacher, created_at) VALUES (?, ?, ?, ?, 0, 0, ?, ?, 'st1', ?) RETURNING id",
                        (session, robot, tick, seq, record.context.tobytes(), record.action.tobytes(), float(tick)),
                    ).fetchone()[0]
                else:
                    db.execute("INSERT INTO rewards (robot_id, utterance_id, raw_utterance_id, seq, label, source,"
                               " received_at, applied) VALUES (?, ?, ?, ?, 'good', 'st1', 0, 1)",
                               (robot, utterance, utterance, seq))
            if checkpointed and tick == 7:
                db.execute("INSERT INTO checkpoints (robot_id, tick, seq, created_at, brain) VALUES (?, 8, ?, 0, ?)",
                           (robot, seq, encode_brain({"w": [1]})))
    with open_store(path) as store:
        assert store.schema_version == MIGRATIONS[-1].version
        sizes = _contexts(store, robot)
        assert sorted(sizes) == list(range(12))
        replay_from = 8 if checkpointed else 0
        assert {tick for tick, size in sizes.items() if size} == set(range(replay_from, 12))
        events = list(store.events_after(robot, store.latest_checkpoint(robot).seq if checkpointed else 0))
        ticks = [event for event in events if type(event).__name__ == "TickRow"]
        assert [t.tick for t in ticks] == list(range(replay_from, 12))
        for row in ticks:
            np.testing.assert_array_equal(row.context, _tick(robot, session, row.tick).context)
        assert store.reward_tally(robot).good == 12
        _teach(store, robot, session, range(12, 14))  # and it logs new ticks
        assert store.integrity_check() == "ok"
