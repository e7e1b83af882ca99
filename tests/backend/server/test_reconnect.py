"""A dropped page comes back to the same live session (nothing lost), and a reward is acknowledged
only once it is committed and on the disk."""

from __future__ import annotations

import sqlite3
import threading
import time
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from server_testkit import Page, live_session, make_settings, wait_closed

from babbler.server.app import create_app
from babbler.store.wal_sync import WalSync
from babbler.server.ws import SocketPeer


def test_a_page_that_comes_back_within_the_grace_period_resumes_the_same_session(client: TestClient, robot: int,
                                                                               connect) -> None:
    with connect(robot) as page:
        page.hello()
        utterance = page.wait_utterance()
        page.send(type="reward", utterance_id=utterance, label="good")
        page.wait_type("ack", utterance_id=utterance)
        session = live_session(client, robot)
        last = page.wait_state()["tick"]
    hub = client.app.state.hub
    for _ in range(1000):  # the server notices the drop
        if session.detached:
            break
        time.sleep(0.005)
    assert session.detached and not hub.is_live(robot) and hub.get(robot) is session
    stopped = session.brain.tick_count
    time.sleep(0.5)  # five tick periods: a detached robot does not tick
    assert session.brain.tick_count == stopped
    assert client.get(f"/api/robots/{robot}").json()["live"] is False
    with connect(robot) as page:
        welcome = page.hello()
        assert welcome["robot_id"] == robot and live_session(client, robot) is session
        state = page.wait_state()
        assert state["tick"] > last and state["reward_balance"] == 1  # the same session's balance
        page.send(type="undo", request_id=1)  # the first page's reward can still be taken back
        assert page.wait_type("undo_ack", request_id=1)["undone"] is True
    assert len(client.get(f"/api/robots/{robot}/sessions").json()) == 1


def test_a_reward_sent_again_after_a_drop_counts_once(client: TestClient, robot: int, connect,
                                                      settings) -> None:
    with connect(robot) as page:
        page.hello()
        utterance = page.wait_utterance()
        page.send(type="reward", utterance_id=utterance, label="good", request_id=7)
        # The socket drops before the page reads the acknowledgement.
    with connect(robot) as page:
        page.hello()
        page.send(type="reward", utterance_id=utterance, label="good", request_id=7)
        ack = page.wait_type("ack", request_id=7)
    assert ack["status"] in ("applied", "duplicate")
    with sqlite3.connect(settings.db_path) as db:
        applied = db.execute("SELECT COUNT(*) FROM rewards r JOIN utterances u ON u.id = r.utterance_id"
                             " WHERE u.robot_id = ? AND r.applied = 1", (robot,)).fetchone()[0]
        rows = db.execute("SELECT COUNT(*) FROM rewards WHERE robot_id = ?", (robot,)).fetchone()[0]
    assert applied == 1 and rows == (2 if ack["status"] == "duplicate" else 1)


def test_after_the_grace_period_the_robot_reopens_from_the_store(tmp_path: Path) -> None:
    with TestClient(create_app(make_settings(tmp_path, reconnect_grace=0.2))) as client:
        robot = client.post("/api/robots", json={"name": "Ada", "seed": 1}).json()["id"]
        with client.websocket_connect(f"/ws/robots/{robot}") as ws:
            page = Page(ws)
            page.hello()
            first = live_session(client, robot)
            last = page.wait_state(lambda s: s["tick"] >= 3)["tick"]
        wait_closed(client, robot)
        with client.websocket_connect(f"/ws/robots/{robot}") as ws:
            page = Page(ws)
            page.hello()
            assert live_session(client, robot) is not first
            assert page.wait_state()["tick"] > last
        assert len(client.get(f"/api/robots/{robot}/sessions").json()) == 2


@pytest.mark.parametrize("durability", ["rewards", "full"])
def test_a_reward_is_acknowledged_only_after_its_commit_reaches_the_disk(tmp_path: Path,
                                                                        monkeypatch: pytest.MonkeyPatch,
                                                                        durability: str) -> None:
    events: list[tuple[str, int | None]] = []
    sent = SocketPeer.send_text

    def send_text(peer: SocketPeer, text: str) -> None:
        if '"type":"ack"' in text:
            events.append(("ack", None))
        sent(peer, text)

    monkeypatch.setattr(SocketPeer, "send_text", send_text)
    settings = make_settings(tmp_path, durability=durability)
    with TestClient(create_app(settings)) as client:
        robot = client.post("/api/robots", json={"name": "Ada", "seed": 1}).json()["id"]
        store = client.app.state.store
        record, sync = store.record_reward, store.make_durable

        def recorded(*args, **kwargs):
            reward_id = record(*args, **kwargs)
            events.append(("commit", reward_id))
            return reward_id

        def synced() -> None:
            sync()
            events.append(("sync", None))

        monkeypatch.setattr(store, "record_reward", recorded)
        monkeypatch.setattr(store, "make_durable", synced)
        with client.websocket_connect(f"/ws/robots/{robot}") as ws:
            page = Page(ws)
            page.hello()
            for label in ("good", "bad", "none"):
                utterance = page.wait_utterance()
                page.send(type="reward", utterance_id=utterance, label=label)
                page.wait_type("ack", utterance_id=utterance)
                with sqlite3.connect(settings.db_path) as db:  # another connection sees it at once
                    seen = db.execute("SELECT label FROM rewards WHERE robot_id = ? ORDER BY id DESC LIMIT 1",
                                      (robot,)).fetchone()
                assert seen == (label,)
    kinds = [kind for kind, _ in events]
    assert kinds == ["commit", "sync", "ack"] * 3, kinds


def test_concurrent_syncs_share_the_disk(tmp_path: Path) -> None:
    db = sqlite3.connect(tmp_path / "x.sqlite3", isolation_level=None)
    db.execute("PRAGMA journal_mode = WAL")
    db.execute("CREATE TABLE t (x)")
    db.execute("INSERT INTO t VALUES (1)")
    wal = WalSync(tmp_path / "x.sqlite3")
    start = threading.Barrier(40)

    def commit_then_sync() -> None:
        start.wait()
        wal.sync()

    threads = [threading.Thread(target=commit_then_sync) for _ in range(40)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert 1 <= wal.syncs < 40
    before = wal.syncs
    wal.sync()  # a call after the others: a sync of its own
    assert wal.syncs == before + 1
    wal.close()
    db.close()
    WalSync(tmp_path / "x.sqlite3").sync()  # no WAL any more (closed cleanly): the database file is synced
    off = WalSync(tmp_path / "missing.sqlite3", enabled=False)
    off.sync()
    assert off.syncs == 0
