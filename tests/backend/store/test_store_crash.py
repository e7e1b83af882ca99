"""kill -9 of a process that is logging ticks: the database stays sound and keeps every reported commit."""

import os
import signal
import subprocess
import sys

import numpy as np

from babbler.store import RewardRow, TickRow, open_store

# The child logs ticks (and a reward for each) with the default durability, printing a line
# after each commit; on a database that already has a robot it resumes after the last tick.
_CHILD = r"""
import sys
import numpy as np
from babbler.store import TickRecord, open_store

store = open_store(sys.argv[1])
robots = store.list_robots()
robot = robots[0].id if robots else store.create_robot("Ada", "default", "child", {})
session = store.start_session(robot, "st1", {})
last = store.utterance_history(robot, limit=1)
tick = last[0]["tick"] + 1 if last else 0
while True:
    rng = np.random.default_rng(tick)
    record = TickRecord(session, robot, tick, tick % 7, False, rng.standard_normal(725).astype(np.float32),
                        rng.random(10), None, "st1", "a", 0.5, float(tick))
    utterance = store.record_tick(record)
    print("tick", tick, utterance, flush=True)
    reward = store.record_reward(utterance, "good", "st1", tick + 0.5, applied=True)
    print("reward", tick, reward, flush=True)
    if tick % 10 == 9:
        store.save_checkpoint(robot, tick + 1, {"tick_count": tick + 1, "w": rng.random(50)})
        print("checkpoint", tick + 1, flush=True)
    tick += 1
"""


def _run_and_kill(db_path, ticks_to_see):
    """Start the child, SIGKILL it once it reported ``ticks_to_see`` committed ticks; return its report lines."""
    child = subprocess.Popen(
        [sys.executable, "-c", _CHILD, str(db_path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    lines, seen = [], 0
    try:
        while seen < ticks_to_see:
            line = child.stdout.readline()
            assert line, f"the child stopped early: {child.stderr.read()}"
            lines.append(line.split())
            seen += lines[-1][0] == "tick"
        os.kill(child.pid, signal.SIGKILL)
        lines += [line.split() for line in child.stdout.read().splitlines()]  # reported before it died
    finally:
        child.kill()
        child.wait()
        child.stdout.close()
        child.stderr.close()
    assert child.returncode == -signal.SIGKILL
    return lines


def test_kill_9_loses_at_most_the_tick_in_flight(tmp_path):
    db_path = tmp_path / "data" / "babbler.sqlite3"
    reported_ticks, reported_rewards = {}, set()
    for round_ in range(3):
        for kind, *values in _run_and_kill(db_path, ticks_to_see=25 + 10 * round_):
            if kind == "tick":
                reported_ticks[int(values[0])] = int(values[1])
            elif kind == "reward":
                reported_rewards.add(int(values[1]))

        with open_store(db_path) as store:
            assert store.integrity_check() == "ok"
            (robot,) = store.list_robots()
            logged = {row.tick: row for row in store.ticks_after(robot.id, -1)}
            checkpoint = store.latest_checkpoint(robot.id)
            for tick, utterance in reported_ticks.items():
                assert logged[tick].id == utterance
                if checkpoint is not None and logged[tick].seq <= checkpoint.seq and logged[tick].context.size == 0:
                    continue  # behind the kept checkpoints: its context is dropped (nothing replays it)
                np.testing.assert_array_equal(
                    logged[tick].context, np.random.default_rng(tick).standard_normal(725).astype(np.float32)
                )
            # Only a tick committed in the instant between its commit and its report may be extra.
            assert set(logged) - set(reported_ticks) <= {max(reported_ticks) + 1}
            assert sorted(logged) == list(range(len(logged)))
            logged_rewards = {reward.id for row in logged.values() for reward in row.rewards}
            assert reported_rewards <= logged_rewards
            assert len(logged_rewards - reported_rewards) <= 1

            checkpoint = store.latest_checkpoint(robot.id)
            assert checkpoint is not None and checkpoint.brain_tree["tick_count"] == checkpoint.tick
            events = list(store.events_after(robot.id, checkpoint.seq))
            assert all(isinstance(event, (TickRow, RewardRow)) for event in events)
            assert [event.seq for event in events] == list(range(checkpoint.seq + 1, checkpoint.seq + 1 + len(events)))
            # The next round's child resumes after the last logged tick, as a restarted session would.
            reported_ticks = {tick: row.id for tick, row in logged.items()}
            reported_rewards = logged_rewards
