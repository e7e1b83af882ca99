"""Durability: a robot is restored from its newest checkpoint plus a replay of the log after it,
across reconnections, server restarts and crashes."""

from __future__ import annotations

import sqlite3
from pathlib import Path

from fastapi.testclient import TestClient
from server_testkit import Page, brain_bytes, live_session, make_settings

from babbler.server.app import create_app
from babbler.server.live import restore_brain


def _lesson(page: Page, rounds: int) -> None:
    labels = ("good", "bad", "none")
    for i in range(rounds):
        utterance = page.wait_utterance()
        page.send(type="reward", utterance_id=utterance, label=labels[i % 3])
        page.wait_type("ack", utterance_id=utterance)


def test_replay_after_a_crash_rebuilds_the_brain_bit_for_bit(tmp_path: Path) -> None:
    settings = make_settings(tmp_path, checkpoint_every=100_000)
    with TestClient(create_app(settings)) as client:
        robot = client.post("/api/robots", json={"name": "Ada", "seed": 3}).json()["id"]
        with client.websocket_connect(f"/ws/robots/{robot}") as ws:
            page = Page(ws)
            page.hello()
            _lesson(page, 4)
            page.send(type="reward", utterance_id=4242, label="good")  # an unknown id is logged too
            page.wait_type("ack", utterance_id=4242)
            page.send(type="teacher", mode="stage2", vowels=["a", "i"], error_rate=0.2)
            page.wait_type("status", teacher="stage2")
            page.wait_state(lambda s: any(r["status"] == "applied" for r in s["rewards"][-1:])
                            and s["reason"] == "own voice")
            page.send(type="control", action="pause")  # the pause checkpoints...
            page.wait_type("status", paused=True)
            session = live_session(client, robot)
            expected = brain_bytes(session.brain)
            ticks = session.brain.tick_count
            # ... and the "crash" loses that checkpoint: only the newborn one is left.
            with sqlite3.connect(settings.db_path) as db:
                db.execute("DELETE FROM checkpoints WHERE robot_id = ? AND id <> "
                           "(SELECT MIN(id) FROM checkpoints WHERE robot_id = ?)", (robot, robot))
            restored = restore_brain(client.app.state.store, robot)
            assert restored.replayed > ticks and restored.mismatches == 0
            assert restored.brain.tick_count == ticks
            assert brain_bytes(restored.brain) == expected
            assert set(session.utterance_rows.items()) <= set(restored.utterance_rows.items())


def test_reconnection_and_server_restart_continue_the_same_robot(tmp_path: Path) -> None:
    settings = make_settings(tmp_path)
    with TestClient(create_app(settings)) as client:
        robot = client.post("/api/robots", json={"name": "Ada", "seed": 4}).json()["id"]
        with client.websocket_connect(f"/ws/robots/{robot}") as ws:
            page = Page(ws)
            page.hello()
            _lesson(page, 3)
            last = page.wait_state()["tick"]
            first = live_session(client, robot)
        with client.websocket_connect(f"/ws/robots/{robot}") as ws:  # reconnect within the grace period
            page = Page(ws)
            page.hello()
            again = page.wait_state()
            assert again["tick"] > last
            assert live_session(client, robot) is first  # the same live session, resumed
            _lesson(page, 1)
            last = page.wait_state()["tick"]
            contexts = page.texts[-1]["contexts"]
    # The first server has shut down (checkpoint on the way out); a new one opens the same database.
    with TestClient(create_app(settings)) as client:
        listed = client.get(f"/api/robots/{robot}").json()
        assert listed["ticks"] > last and listed["contexts"] >= contexts
        with client.websocket_connect(f"/ws/robots/{robot}") as ws:
            page = Page(ws)
            page.hello()
            state = page.wait_state()
            assert state["tick"] > last and state["contexts"] >= contexts
            utterance = page.wait_utterance()
            page.send(type="reward", utterance_id=utterance, label="good")
            assert page.wait_type("ack", utterance_id=utterance)["status"] == "applied"
        sessions = client.get(f"/api/robots/{robot}/sessions").json()
        # One store session on the first server (the reconnection resumed it), one on the second.
        assert len(sessions) == 2 and sessions[0]["ended_at"] is not None


def test_a_deleted_live_robot_disconnects_its_pages(client: TestClient, robot: int, connect) -> None:
    with connect(robot) as page:
        page.hello()
        page.wait_state()
        assert client.delete(f"/api/robots/{robot}").status_code == 204
        try:
            page.wait(lambda m: False)
        except ConnectionError as closed:
            assert "4404" in str(closed)
    assert client.get(f"/api/robots/{robot}").status_code == 404


def test_export_of_a_live_robot_checkpoints_first(client: TestClient, robot: int, connect) -> None:
    with connect(robot) as page:
        page.hello()
        _lesson(page, 2)
        ticks = live_session(client, robot).brain.tick_count
        exported = client.get(f"/api/robots/{robot}/brain")
        assert exported.status_code == 200
        copy = client.post("/api/robots/import", params={"name": "copy"}, content=exported.content).json()
        assert copy["ticks"] >= ticks
        with connect(copy["id"]) as twin:
            twin.hello()
            assert twin.wait_state()["tick"] >= ticks
            first = twin.wait_utterance()
            twin.send(type="reward", utterance_id=first, label="good")
            assert twin.wait_type("ack", utterance_id=first)["status"] == "applied"
            # The copy's utterance map names only its own rows (the file's map was the original's).
            rows = {r.id for r in client.app.state.store.ticks_after(copy["id"], -1)}
            assert set(live_session(client, copy["id"]).utterance_rows.values()) <= rows
