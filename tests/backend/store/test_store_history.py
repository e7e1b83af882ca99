"""Utterance history for the REST API and the CSV export."""

import csv
import io
import json

import pytest

from babbler.store.history import ACTION_COLUMNS, BASE_COLUMNS


@pytest.fixture
def logged(store, robot, session, make_tick):
    """Ticks 0-3 in the first session (tick 1 silent), tick 4 in a second one; rewards on 0 and 2."""
    ids = [store.record_tick(make_tick(tick, silent=tick == 1)) for tick in range(4)]
    store.record_reward(ids[0], "good", "st1", 100.5, applied=True)
    store.record_reward(ids[2], "bad", "st1", 102.5, applied=True)
    store.record_reward(ids[2], "good", "st1", 102.6, applied=False, note="duplicate")
    undone = store.record_reward(ids[3], "good", "web", 103.5, applied=True)
    store.undo_reward(undone, at=103.9)
    store.end_session(session)
    second = store.start_session(robot, "human", {})
    ids.append(store.record_tick(make_tick(4, session_id=second)))
    return ids, second


def test_history_rows_are_json_and_in_tick_order(store, robot, logged, make_tick):
    ids, second = logged
    rows = store.utterance_history(robot)
    assert [row["id"] for row in rows] == ids
    assert json.loads(json.dumps(rows)) == rows
    assert [row["reward"] for row in rows] == ["good", None, "bad", None, None]
    assert rows[1]["action"] is None and rows[1]["hl"] is None
    assert len(rows[0]["action"]) == 10 and rows[0]["hl"] == pytest.approx(make_tick(0).hl, rel=1e-6)
    assert "context" not in rows[0]


def test_history_filters_by_session_and_keeps_the_newest_with_a_limit(store, robot, logged):
    ids, second = logged
    assert [row["tick"] for row in store.utterance_history(robot, session_id=second)] == [4]
    assert [row["tick"] for row in store.utterance_history(robot, limit=2)] == [3, 4]
    assert store.utterance_history(robot, limit=0) == []


def test_csv_has_a_header_and_one_row_per_tick(store, robot, logged, make_tick):
    hl_names = list(make_tick(0).hl)
    text = store.utterance_csv(robot)
    table = list(csv.reader(io.StringIO(text)))
    header, rows = table[0], table[1:]
    assert header == [*BASE_COLUMNS, *ACTION_COLUMNS, *(f"hl_{name}" for name in hl_names)]
    assert len(rows) == 5 and all(len(row) == len(header) for row in rows)
    first = dict(zip(header, rows[0]))
    assert first["tick"] == "0" and first["reward"] == "good" and first["is_new_context"] == "1"
    assert 0.0 <= float(first["action_0"]) <= 1.0 and float(first[f"hl_{hl_names[0]}"]) >= 0.0
    silent = dict(zip(header, rows[1]))
    for column in ("action_0", f"hl_{hl_names[0]}", "target", "reward"):
        assert silent[column] == ""


def test_csv_of_one_session_and_of_a_robot_without_ticks(store, robot, logged):
    ids, second = logged
    assert len(store.utterance_csv(robot, session_id=second).splitlines()) == 2
    empty = store.create_robot("Bob", "default", "man", {})
    assert store.utterance_csv(empty).splitlines() == [",".join([*BASE_COLUMNS, *ACTION_COLUMNS])]
