"""Checkpoints: retention of the newest three, the latest read back, bad trees refused."""

import numpy as np
import pytest

from babbler import serialization
from babbler.store import CHECKPOINTS_KEPT, NotFoundError, StoreError


def _brain(n):
    return {"n": n, "weights": np.arange(n, dtype=np.float64), "nested": {"ids": [1, 2, n], "ok": True, "x": None}}


def test_latest_checkpoint_round_trips_the_tree(store, robot):
    assert store.latest_checkpoint(robot) is None
    checkpoint_id = store.save_checkpoint(robot, 25, _brain(4))
    checkpoint = store.latest_checkpoint(robot)
    assert (checkpoint.id, checkpoint.robot_id, checkpoint.tick, checkpoint.seq) == (checkpoint_id, robot, 25, 0)
    assert checkpoint.brain_tree["nested"] == {"ids": [1, 2, 4], "ok": True, "x": None}
    np.testing.assert_array_equal(checkpoint.brain_tree["weights"], np.arange(4.0))


def test_only_the_newest_checkpoints_are_kept(store, robot, sql):
    other = store.create_robot("Bob", "default", "man", {})
    store.save_checkpoint(other, 1, _brain(1))
    ids = [store.save_checkpoint(robot, tick, _brain(tick)) for tick in range(1, 7)]
    kept = [row[0] for row in sql("SELECT id FROM checkpoints WHERE robot_id = :r ORDER BY id", r=robot)]
    [(others,)] = sql("SELECT COUNT(*) FROM checkpoints WHERE robot_id = :r", r=other)
    assert CHECKPOINTS_KEPT == 3
    assert kept == ids[-3:]
    assert others == 1
    assert store.latest_checkpoint(robot).tick == 6


def test_checkpoint_records_the_event_sequence_number(store, robot, make_tick):
    utterance = store.record_tick(make_tick(0))
    store.record_reward(utterance, "good", "st1", 1.0, applied=True)
    store.save_checkpoint(robot, 1, _brain(1))
    assert store.latest_checkpoint(robot).seq == 2


@pytest.mark.parametrize(
    "tree, error", [([1, 2], TypeError), ({"f": object()}, TypeError), ({"x": float("nan")}, ValueError)]
)
def test_trees_a_safe_file_cannot_hold_are_refused(store, robot, tree, error):
    with pytest.raises(error):
        store.save_checkpoint(robot, 1, tree)
    assert store.latest_checkpoint(robot) is None


def test_checkpoint_for_unknown_robot(store):
    with pytest.raises(NotFoundError):
        store.save_checkpoint(999, 1, _brain(1))


def test_a_corrupt_stored_checkpoint_is_reported(store, robot, sql):
    store.save_checkpoint(robot, 1, _brain(1))
    sql("UPDATE checkpoints SET brain = :b", b=serialization.dumps({"a": 1}, kind="ihdr", version=1))
    with pytest.raises(StoreError, match="unreadable"):
        store.latest_checkpoint(robot)
