"""Robots and sessions: create, read, list, update, delete with cascade."""

import pytest

from babbler.store import NotFoundError


def test_create_and_get_robot(store):
    robot_id = store.create_robot("Ada", "default", "child", {"seed": 3, "delta": 7.0})
    robot = store.get_robot(robot_id)
    assert (robot.id, robot.name, robot.learner, robot.voice) == (robot_id, "Ada", "default", "child")
    assert robot.config == {"seed": 3, "delta": 7.0}
    assert (robot.ticks, robot.contexts) == (0, 0)
    assert robot.created_at > 0
    assert not hasattr(robot, "token_hash")


def test_list_robots_oldest_first(store):
    ids = [store.create_robot(name, "default", "man", {}) for name in ("A", "B", "C")]
    assert [robot.id for robot in store.list_robots()] == ids


def test_update_robot_stats(store, robot):
    store.update_robot_stats(robot, ticks=120, contexts=7)
    assert (store.get_robot(robot).ticks, store.get_robot(robot).contexts) == (120, 7)
    with pytest.raises(ValueError, match="ticks"):
        store.update_robot_stats(robot, ticks=-1, contexts=0)
    with pytest.raises(NotFoundError):
        store.update_robot_stats(999, ticks=1, contexts=1)


@pytest.mark.parametrize(
    "args, error",
    [
        (("", "default", "child", {}), ValueError),
        (("A" * 201, "default", "child", {}), ValueError),
        (("A", "default", "child", []), TypeError),
        (("A", "default", "child", {"x": float("nan")}), ValueError),
        (("A", "default", "child", {"x": object()}), ValueError),
        ((3, "default", "child", {}), TypeError),
    ],
)
def test_create_robot_rejects_bad_fields(store, args, error):
    with pytest.raises(error):
        store.create_robot(*args)
    assert store.list_robots() == []


def test_unknown_robot(store):
    with pytest.raises(NotFoundError, match="robot 42 does not exist"):
        store.get_robot(42)
    with pytest.raises(NotFoundError):
        store.delete_robot(42)
    with pytest.raises(NotFoundError):
        store.start_session(42, "st1", {})


def test_sessions_start_end_and_list(store, robot):
    first = store.start_session(robot, "st1", {"vowel": "a"}, started_at=10.0)
    second = store.start_session(robot, "human", {})
    store.end_session(first, ended_at=20.0)
    store.end_session(first, ended_at=30.0)  # a second end keeps the first
    sessions = store.list_sessions(robot)
    assert [s.id for s in sessions] == [first, second]
    assert (sessions[0].teacher, sessions[0].config, sessions[0].started_at, sessions[0].ended_at) == (
        "st1",
        {"vowel": "a"},
        10.0,
        20.0,
    )
    assert sessions[1].ended_at is None
    with pytest.raises(NotFoundError):
        store.end_session(999)


def test_delete_robot_cascades_to_everything_it_owns(store, robot, session, make_tick, sql):
    other = store.create_robot("Bob", "default", "man", {})
    other_session = store.start_session(other, "st1", {})
    utterance = store.record_tick(make_tick(0))
    store.record_reward(utterance, "good", "st1", 101.0, applied=True)
    store.record_reward(777, "bad", "web", 102.0, applied=False, note="unknown utterance", robot_id=robot)
    store.save_checkpoint(robot, 1, {"n": 1})
    kept = store.record_tick(make_tick(0, session_id=other_session, robot_id=other))

    store.delete_robot(robot)

    assert [r.id for r in store.list_robots()] == [other]
    for table in ("sessions", "utterances", "rewards", "checkpoints"):
        assert sql(f"SELECT COUNT(*) FROM {table} WHERE robot_id = :r", r=robot) == [(0,)]
    assert [row["id"] for row in store.utterance_history(other)] == [kept]
    assert store.integrity_check() == "ok"
