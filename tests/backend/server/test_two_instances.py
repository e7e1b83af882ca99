"""Two app instances on one PostgreSQL database: both see every robot; a live robot is served by one at a time."""

from __future__ import annotations

import time
from pathlib import Path

from fastapi.testclient import TestClient

from babbler.server.app import create_app

from server_testkit import Page, closed_with, make_settings


def test_a_live_robot_is_refused_by_the_other_instance_until_released(tmp_path: Path, postgres) -> None:
    url = postgres.new_database()
    first = create_app(make_settings(tmp_path / "a", database_url=url, reconnect_grace=0.1))
    second = create_app(make_settings(tmp_path / "b", database_url=url, reconnect_grace=0.1))
    with TestClient(first) as one, TestClient(second) as two:
        robot = one.post("/api/robots", json={"name": "Ada", "seed": 1}).json()["id"]
        assert [r["id"] for r in two.get("/api/robots").json()["data"]] == [robot]  # one school, one list
        with one.websocket_connect(f"/ws/robots/{robot}") as ws:
            page = Page(ws)
            page.hello()
            page.wait_utterance()
            with two.websocket_connect(f"/ws/robots/{robot}") as elsewhere:
                other = Page(elsewhere)
                other.send(type="hello", protocol=1)
                code, seen = closed_with(other)
            assert code == 1013 and seen[-1]["code"] == "refused"
            assert "live on another instance" in seen[-1]["message"]
        _wait_closed(one, robot)
        with two.websocket_connect(f"/ws/robots/{robot}") as ws:  # released: now the second serves it
            assert Page(ws).hello()["robot_id"] == robot


def _wait_closed(client: TestClient, robot: int) -> None:
    """Wait until the first instance closed the robot's session (its grace period ran out)."""
    deadline = time.monotonic() + 10
    while client.app.state.hub.sessions.get(robot) is not None or robot in client.app.state.hub.closing:
        if time.monotonic() > deadline:
            raise AssertionError(f"robot {robot} was not released within 10 s")
        time.sleep(0.05)
