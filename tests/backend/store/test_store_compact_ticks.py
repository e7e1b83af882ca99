"""Compact tick rows (schema version 3): actions as float32, HL values computed from the action on reading,
no index of ticks by session; a version-2 database migrates to it with every row, reward and context."""

import json
from dataclasses import replace

import numpy as np
import pytest

from sqlalchemy.exc import DBAPIError

from babbler.mouth.hl_space import CONTROLS
from babbler.store import MIGRATIONS, open_store
from babbler.store.brain_file import encode_brain


def _hl(action: np.ndarray) -> dict[str, float]:
    return {control.name: control.low + float(value) * control.span for control, value in zip(CONTROLS, action)}


def _write_version_2(url: str, sql) -> tuple[int, list[np.ndarray]]:
    """A version-2 database with rows as version 2 wrote them: float64 actions, HL values as JSON."""
    with open_store(url, migrations=MIGRATIONS[:2]) as old:
        robot = old.create_robot("Ada", "default", "child", {})
        session = old.start_session(robot, "st1", {})
    actions = []
    for tick in range(10):
        rng = np.random.default_rng(tick)
        action = None if tick == 4 else rng.random(10)  # tick 4 is silent
        actions.append(action)
        [(seq,)] = sql("UPDATE robots SET last_seq = last_seq + 1 WHERE id = :r RETURNING last_seq", r=robot)
        [(utterance,)] = sql(
            "INSERT INTO utterances (session_id, robot_id, tick, seq, context_id, is_new_context, action, hl, teacher,"
            " target, distance, created_at) VALUES (:s, :r, :t, :q, 1, 0, :a, :hl, 'st1', 'a', 0.5, :t) RETURNING id",
            s=session, r=robot, t=tick, q=seq, a=None if action is None else action.astype("<f8").tobytes(),
            hl=None if action is None else json.dumps(_hl(action)),
        )
        sql("INSERT INTO tick_contexts (utterance_id, robot_id, seq, context) VALUES (:u, :r, :q, :c)",
            u=utterance, r=robot, q=seq, c=rng.standard_normal(725).astype("<f4").tobytes())
        if action is not None:
            [(seq,)] = sql("UPDATE robots SET last_seq = last_seq + 1 WHERE id = :r RETURNING last_seq", r=robot)
            sql("INSERT INTO rewards (robot_id, utterance_id, raw_utterance_id, seq, label, source, received_at,"
                " applied) VALUES (:r, :u, :u, :q, 'good', 'st1', :t, 1)", r=robot, u=utterance, q=seq, t=tick)
        if tick == 5:
            sql("INSERT INTO checkpoints (robot_id, tick, seq, created_at, brain) VALUES (:r, 6, :q, 0, :b)",
                r=robot, q=seq, b=encode_brain({"w": [1]}))
    return robot, actions


def test_a_version_2_database_migrates_to_compact_ticks(store_url, sql) -> None:
    robot, actions = _write_version_2(store_url, sql)
    with open_store(store_url) as store:
        assert store.schema_version == MIGRATIONS[-1].version == 3
        rows = list(store.ticks_after(robot, -1))
        assert [row.tick for row in rows] == list(range(10))
        for row, action in zip(rows, actions):
            if action is None:
                assert row.action is None and row.hl is None
            else:
                np.testing.assert_array_equal(row.action, action.astype(np.float32))
                assert row.hl == pytest.approx(_hl(action), rel=1e-6)
        assert [row.context.size for row in rows] == [725] * 10  # the contexts are not the migration's business
        assert store.reward_tally(robot).good == 9
        checkpoint = store.latest_checkpoint(robot)
        replayed = [event.tick for event in store.events_after(robot, checkpoint.seq) if hasattr(event, "tick")]
        assert replayed == [6, 7, 8, 9]
        history = store.utterance_history(robot)
        assert [row["reward"] for row in history] == [None if a is None else "good" for a in actions]
        session = store.list_sessions(robot)[0].id
        assert [row["tick"] for row in store.utterance_history(robot, session_id=session, limit=3)] == [7, 8, 9]
        new_session = store.start_session(robot, "st1", {})
        store.record_tick(replace(rows[0], session_id=new_session, tick=10, action=np.full(10, 0.25)))
        assert store.integrity_check() == "ok"
    assert sql("SELECT DISTINCT length(action) FROM utterances WHERE action IS NOT NULL") == [(40,)]
    with pytest.raises(DBAPIError, match="hl"):
        sql("SELECT hl FROM utterances")
