"""Ticks and rewards: validation, blob round trips, ordering, unknown utterances, undo, replay events."""

import numpy as np
import pytest

from babbler.store import NotFoundError, RewardRow, RewardUndo, TickRow


def test_tick_round_trip_is_exact_but_for_the_action_rounded_to_float32(store, robot, make_tick):
    record = make_tick(3)
    utterance = store.record_tick(record)
    (row,) = store.ticks_after(robot, -1)
    assert row.id == utterance and row.tick == 3 and row.seq == 1
    assert row.context.dtype == np.float32 and row.context.shape == (725,)
    np.testing.assert_array_equal(row.context, record.context)
    assert row.action.dtype == np.float64
    np.testing.assert_array_equal(row.action, record.action.astype(np.float32))
    assert row.hl == pytest.approx(record.hl, rel=1e-6)  # computed from the float32 action
    for name in ("session_id", "robot_id", "context_id", "is_new_context", "teacher", "target", "distance"):
        assert getattr(row, name) == getattr(record, name)
    assert row.created_at == record.created_at and row.rewards == ()


def test_silent_tick_has_no_action(store, robot, make_tick):
    store.record_tick(make_tick(0, silent=True))
    (row,) = store.ticks_after(robot, -1)
    assert row.action is None and row.hl is None and row.target is None and row.distance is None


@pytest.mark.parametrize(
    "fields, message",
    [
        (dict(context=np.zeros(724, np.float32)), "shape"),
        (dict(context=np.zeros((725, 1), np.float32)), "shape"),
        (dict(context=np.zeros(725, np.float64)), "float32"),
        (dict(context=np.full(725, np.nan, np.float32)), "non-finite"),
        (dict(context=np.r_[np.zeros(724), np.inf].astype(np.float32)), "non-finite"),
        (dict(context=[0.0] * 725), "numpy array"),
        (dict(action=np.full(9, 0.5)), "shape"),
        (dict(action=np.r_[np.full(9, 0.5), np.nan]), "non-finite"),
        (dict(action=np.r_[np.full(9, 0.5), 1.5]), "unit box"),
        (dict(action=np.ones(10, dtype=int)), "float"),
        (dict(hl={"f0": 100.0}), "10 HL values"),
        (dict(hl={f"p{i}": float("nan") for i in range(10)}), "finite"),
        (dict(tick=-1), "tick"),
        (dict(tick=True), "tick"),
        (dict(distance=-0.5), "distance"),
        (dict(distance=float("inf")), "distance"),
        (dict(teacher=""), "teacher"),
        (dict(is_new_context=1), "is_new_context"),
        (dict(created_at=float("nan")), "created_at"),
    ],
)
def test_record_tick_rejects_bad_fields(store, robot, make_tick, fields, message):
    with pytest.raises((TypeError, ValueError), match=message):
        store.record_tick(make_tick(0, **fields))
    assert list(store.ticks_after(robot, -1)) == []


def test_record_tick_checks_session_and_uniqueness(store, robot, session, make_tick):
    store.record_tick(make_tick(0))
    with pytest.raises(ValueError, match="already has tick 0"):
        store.record_tick(make_tick(0))
    other = store.create_robot("Bob", "default", "man", {})
    with pytest.raises(ValueError, match="belongs to robot"):
        store.record_tick(make_tick(1, robot_id=other))
    with pytest.raises(NotFoundError, match="session 999"):
        store.record_tick(make_tick(1, session_id=999))
    store.end_session(session)
    with pytest.raises(ValueError, match="has ended"):
        store.record_tick(make_tick(1))
    assert [row.tick for row in store.ticks_after(robot, -1)] == [0]


def test_ticks_after_orders_by_tick_with_rewards_in_arrival_order(store, robot, make_tick):
    ids = {tick: store.record_tick(make_tick(tick)) for tick in (0, 1, 2, 3)}
    store.record_reward(ids[2], "bad", "st1", 103.0, applied=True)
    store.record_reward(ids[1], "good", "st1", 104.0, applied=True)
    store.record_reward(ids[2], "good", "st1", 102.5, applied=False, note="duplicate")  # earlier clock, later arrival
    rows = list(store.ticks_after(robot, 0))
    assert [row.tick for row in rows] == [1, 2, 3]
    assert [r.label for r in rows[0].rewards] == ["good"]
    assert [(r.label, r.applied, r.note) for r in rows[1].rewards] == [
        ("bad", True, None),
        ("good", False, "duplicate"),
    ]
    assert rows[2].rewards == ()
    assert [r.label for r in store.rewards_for(ids[2])] == ["bad", "good"]
    assert [r.received_at for r in rows[1].rewards] == [103.0, 102.5]


def test_ticks_after_pages_through_long_logs(store, robot, make_tick):
    for tick in range(600):
        store.record_tick(make_tick(tick, silent=True))
    assert [row.tick for row in store.ticks_after(robot, 99)] == list(range(100, 600))


def test_ticks_after_unknown_robot_raises_at_the_call(store):
    with pytest.raises(NotFoundError):
        store.ticks_after(999, 0)


@pytest.mark.parametrize(
    "kwargs, error",
    [
        (dict(label="great"), ValueError),
        (dict(label=None), ValueError),
        (dict(source=""), ValueError),
        (dict(received_at=float("nan")), ValueError),
        (dict(applied="yes"), TypeError),
        (dict(utterance_id=1.5), TypeError),
    ],
)
def test_record_reward_rejects_bad_arguments(store, robot, make_tick, kwargs, error):
    utterance = store.record_tick(make_tick(0))
    arguments = dict(utterance_id=utterance, label="good", source="st1", received_at=1.0, applied=True)
    arguments.update(kwargs)
    with pytest.raises(error):
        store.record_reward(**arguments)
    assert store.rewards_for(utterance) == []


def test_reward_for_an_unknown_utterance_keeps_the_raw_id(store, robot, make_tick):
    with pytest.raises(NotFoundError, match="pass robot_id"):
        store.record_reward(4242, "good", "web", 5.0, applied=False)
    with pytest.raises(ValueError, match="cannot have been applied"):
        store.record_reward(4242, "good", "web", 5.0, applied=True, robot_id=robot)
    reward_id = store.record_reward(4242, "good", "web", 5.0, applied=False, note="unknown utterance", robot_id=robot)
    (event,) = store.events_after(robot, 0)
    assert isinstance(event, RewardRow)
    assert (event.id, event.utterance_id, event.raw_utterance_id, event.note) == (
        reward_id,
        None,
        4242,
        "unknown utterance",
    )


def test_reward_naming_another_robots_utterance_is_unknown_for_this_robot(store, robot, make_tick):
    utterance = store.record_tick(make_tick(0))
    other = store.create_robot("Bob", "default", "man", {})
    store.record_reward(utterance, "bad", "web", 5.0, applied=False, note="unknown utterance", robot_id=other)
    assert store.rewards_for(utterance) == []
    (event,) = store.events_after(other, 0)
    assert (event.robot_id, event.utterance_id, event.raw_utterance_id) == (other, None, utterance)


def test_last_reward_and_undo(store, robot, make_tick):
    first = store.record_tick(make_tick(0))
    second = store.record_tick(make_tick(1))
    good = store.record_reward(first, "good", "web", 1.0, applied=True)
    bad = store.record_reward(second, "bad", "web", 2.0, applied=True)
    store.record_reward(second, "good", "web", 2.5, applied=False, note="duplicate")
    assert store.last_reward(robot).id == bad  # the duplicate was never applied

    store.undo_reward(bad, at=3.0)
    assert store.last_reward(robot).id == good
    assert store.rewards_for(second)[0].undone_at == 3.0
    with pytest.raises(ValueError, match="already undone"):
        store.undo_reward(bad, at=4.0)
    with pytest.raises(ValueError, match="not applied"):
        store.undo_reward(store.rewards_for(second)[1].id, at=4.0)
    with pytest.raises(NotFoundError):
        store.undo_reward(999, at=4.0)
    store.undo_reward(good, at=5.0)
    assert store.last_reward(robot) is None


def test_events_after_interleave_ticks_rewards_and_undos_in_logged_order(store, robot, make_tick):
    u0 = store.record_tick(make_tick(0))
    store.save_checkpoint(robot, 1, {"ticks": 1})
    late = store.record_reward(u0, "good", "web", 1.5, applied=True)  # after the checkpoint, for a tick before it
    u1 = store.record_tick(make_tick(1))
    store.undo_reward(late, at=2.2)
    store.record_reward(u1, "bad", "web", 2.5, applied=True)

    checkpoint = store.latest_checkpoint(robot)
    events = list(store.events_after(robot, checkpoint.seq))
    kinds = [(type(event).__name__, getattr(event, "tick", None)) for event in events]
    assert kinds == [("RewardRow", None), ("TickRow", 1), ("RewardUndo", None), ("RewardRow", None)]
    assert [event.seq for event in events] == [2, 3, 4, 5]
    assert isinstance(events[1], TickRow) and events[1].id == u1 and events[1].rewards == ()
    assert events[2] == RewardUndo(reward_id=late, robot_id=robot, seq=4, undone_at=2.2)
    assert list(store.events_after(robot, 5)) == []


def test_events_after_pages_through_long_logs(store, robot, make_tick):
    for tick in range(300):
        utterance = store.record_tick(make_tick(tick, silent=True))
        store.record_reward(utterance, "none", "st1", tick + 0.5, applied=True)
    events = list(store.events_after(robot, 0))
    assert [event.seq for event in events] == list(range(1, 601))
    assert [type(event) for event in events[:2]] == [TickRow, RewardRow]
