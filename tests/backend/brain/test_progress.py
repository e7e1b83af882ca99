"""The host view's progress: one definition of the counts and the curve, from the log and from the loop."""

from __future__ import annotations

from pathlib import Path

import pytest

from babbler.brain.progress import Progress
from babbler.brain.training import TrainingRequest, open_session
from babbler.store import RewardRow, open_store


def test_the_curve_from_the_log_ends_at_the_total_and_steps_back_by_each_reward() -> None:
    history = [{"tick": 0, "reward": None, "distance": None}, {"tick": 1, "reward": "good", "distance": 0.5},
               {"tick": 2, "reward": "bad", "distance": 0.4}, {"tick": 3, "reward": "good", "distance": None}]
    progress = Progress.from_log(history, {"good": 5, "none": 1, "bad": 2}, points=3)
    row = progress.row()
    assert row["reward_balance"] == 3 and row["rewards"] == {"good": 5, "none": 1, "bad": 2}
    assert [(p["tick"], p["balance"]) for p in row["curve"]] == [(1, 3), (2, 2), (3, 3)]
    assert row["last_distance"] == 0.4
    with pytest.raises(ValueError):
        Progress(0)


def test_the_loop_events_book_rewards_and_an_undo_takes_one_back(tmp_path: Path) -> None:
    with open_store(tmp_path / "db.sqlite3") as store:
        loop = open_session(TrainingRequest(vowels=("a",), teacher="stage2", seed=4), store)
        progress = Progress(points=20)
        loop.listeners.append(progress.on_event)
        ticks = [loop.step() for _ in range(30)]
        logged = [e for e in store.events_after(loop.robot_id, 0) if isinstance(e, RewardRow) and e.applied]
    counts = {label: sum(r.label == label for r in logged) for label in ("good", "none", "bad")}
    assert progress.row()["rewards"] == counts and sum(counts.values()) > 3
    assert [p["tick"] for p in progress.row()["curve"]] == [t.tick for t in ticks[-20:]]
    assert progress.curve[-1][1] == progress.total_balance == counts["good"] - counts["bad"]
    judged = [t for t in ticks if t.judgement is not None]
    assert progress.last_distance == round(judged[-1].judgement.hl_distance, 6)
    uid, label, _ = next(entry for entry in reversed(progress.recent) if entry[2] == "applied")
    balance = progress.total_balance
    progress.undone(uid, label)
    assert progress.row()["rewards"][label] == counts[label] - 1
    assert progress.total_balance == balance - {"good": 1, "none": 0, "bad": -1}[label]
    assert (uid, label, "undone") in progress.recent
