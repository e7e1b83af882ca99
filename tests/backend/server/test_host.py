"""The host view: every robot with its curve (REST and the ``/ws/host`` stream), and the metrics."""

from __future__ import annotations

from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from server_testkit import HOST_TOKEN, Page, bearer, closed_with, make_settings, strict_settings, wait_closed

from babbler.server.app import create_app


def _teach(page: Page, labels: tuple[str, ...]) -> None:
    for label in labels:
        utterance = page.wait_utterance()
        page.send(type="reward", utterance_id=utterance, label=label)
        page.wait_type("ack", utterance_id=utterance)


def _row(client: TestClient, robot: int, **headers: str) -> dict:
    snapshot = client.get("/api/host/robots", headers=headers).json()
    assert snapshot["type"] == "host" and snapshot["count"] == len(snapshot["data"])
    return next(row for row in snapshot["data"] if row["id"] == robot)


def test_a_live_robot_then_the_same_robot_from_the_store(tmp_path: Path) -> None:
    with TestClient(create_app(make_settings(tmp_path, reconnect_grace=0))) as client:
        robot = client.post("/api/robots", json={"name": "Ada", "seed": 1}).json()["id"]
        other = client.post("/api/robots", json={"name": "Bob", "seed": 2}).json()["id"]
        with client.websocket_connect(f"/ws/robots/{robot}") as ws:
            page = Page(ws)
            page.hello()
            _teach(page, ("good", "good", "bad", "none"))
            page.wait_state(lambda s: s["reward_balance"] == 1)
            page.wait_state()
            live = _row(client, robot)
            assert live["live"] is True and live["pages"] == 1 and live["teacher"] == "human"
            assert live["paused"] is False and live["contexts"] >= 1 and live["ticks"] >= 5
            assert live["rewards"] == {"good": 2, "none": 1, "bad": 1} and live["reward_balance"] == 1
            ticks = [point["tick"] for point in live["curve"]]
            assert ticks == sorted(ticks) and len(ticks) >= 5 and live["curve"][-1]["balance"] == 1
            assert all(point["distance"] is None for point in live["curve"])  # a human teacher: no target
            assert _row(client, other)["live"] is False
        wait_closed(client, robot)
        offline = _row(client, robot)
        assert offline["live"] is False and offline["pages"] == 0 and offline["teacher"] is None
        assert offline["rewards"] == live["rewards"] and offline["reward_balance"] == 1
        assert offline["ticks"] >= live["ticks"] and offline["curve"][-1]["balance"] == 1
        assert [p["tick"] for p in offline["curve"]][-len(ticks):][0] <= ticks[0]
        with client.websocket_connect(f"/ws/robots/{robot}") as ws:  # live again: it goes on from there
            page = Page(ws)
            page.hello()
            page.wait_state()
            again = _row(client, robot)
            assert again["live"] and again["reward_balance"] == 1 and again["curve"][0]["tick"] <= ticks[-1]


def test_the_curve_has_distances_under_a_synthetic_teacher(client: TestClient, robot: int, connect) -> None:
    with connect(robot) as page:
        page.hello()
        page.send(type="teacher", mode="stage2", vowels=["a"])
        page.wait_type("status", teacher="stage2")
        page.wait_state(lambda s: s["distance"] is not None)
        row = _row(client, robot)
        assert row["teacher"] == "stage2" and row["last_distance"] is not None
        assert any(point["distance"] is not None for point in row["curve"])


def test_the_host_socket_streams_every_robot(tmp_path: Path) -> None:
    with TestClient(create_app(make_settings(tmp_path, host_update_seconds=0.1))) as client:
        robot = client.post("/api/robots", json={"name": "Ada", "seed": 1}).json()["id"]
        with client.websocket_connect("/ws/host") as ws:
            host = Page(ws)
            host.send(type="hello", protocol=1)
            first = host.next_json()
            assert first["type"] == "host" and first["count"] == 1 and first["data"][0]["live"] is False
            with client.websocket_connect(f"/ws/robots/{robot}") as robot_ws:
                Page(robot_ws).hello()
                seen = host.wait(lambda m: isinstance(m, dict) and m.get("live") == 1, "a live robot")
                assert seen["data"][0]["pages"] == 1 and seen["connections"] == 2
            host.send(type="reward", utterance_id=1, label="good")
            assert host.wait_type("error")["code"] == "protocol"  # the host socket only listens


@pytest.mark.parametrize("token, code", [(None, 4401), ("wrong", 4403), ("robot", 4403)])
def test_the_host_socket_needs_the_host_token(tmp_path: Path, token: str | None, code: int) -> None:
    with TestClient(create_app(strict_settings(tmp_path))) as client:
        robot = client.post("/api/robots", json={"name": "Ada"}, headers=bearer(HOST_TOKEN)).json()
        with client.websocket_connect("/ws/host") as ws:
            page = Page(ws)
            value = robot["token"] if token == "robot" else token
            page.send(type="hello", protocol=1, **({} if value is None else {"token": value}))
            assert closed_with(page)[0] == code
        with client.websocket_connect("/ws/host") as ws:
            page = Page(ws)
            page.send(type="hello", protocol=1, token=HOST_TOKEN)
            assert page.next_json()["data"][0]["name"] == "Ada"


def test_metrics_time_the_ticks_and_the_rewards(client: TestClient, robot: int, connect) -> None:
    with connect(robot) as page:
        page.hello()
        _teach(page, ("good", "bad"))
        page.wait_state()
    metrics = client.get("/api/host/metrics?window=600").json()
    assert metrics["tick"]["count"] >= 3 and metrics["state"]["count"] >= 3 and metrics["reward"]["count"] == 2
    assert 0 < metrics["tick"]["p50_ms"] <= metrics["tick"]["p99_ms"] <= metrics["tick"]["max_ms"]
    assert metrics["rss_mb"] > 10 and metrics["window_s"] == 600
    assert client.get("/api/host/metrics?window=0").status_code == 422


def test_host_view_with_the_host_token_only(tmp_path: Path) -> None:
    with TestClient(create_app(strict_settings(tmp_path))) as client:
        robot = client.post("/api/robots", json={"name": "Ada"}, headers=bearer(HOST_TOKEN)).json()
        assert client.get("/api/host/robots").status_code == 401
        assert client.get("/api/host/robots", headers=bearer(robot["token"])).status_code == 403
        assert _row(client, robot["id"], **bearer(HOST_TOKEN))["name"] == "Ada"
