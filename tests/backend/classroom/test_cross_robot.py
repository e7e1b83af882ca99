"""A robot's token opens that robot and nothing else: every route of the OpenAPI spec that names a
robot, every method, and the sockets — checked route by route, so a new route is checked too."""

from __future__ import annotations

import sqlite3
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from server_testkit import HOST_TOKEN, Page, bearer, closed_with, strict_settings

from babbler.server.app import create_app


@pytest.fixture(scope="module")
def room(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[TestClient, dict, dict, Path]]:
    # No reconnect grace: Bob's session must be closed (checkpoint, end of store session) before the
    # tests take his fingerprint, not close under them when a grace timer fires on a slow machine.
    settings = strict_settings(tmp_path_factory.mktemp("room"), reconnect_grace=0)
    with TestClient(create_app(settings)) as client:
        host = bearer(HOST_TOKEN)  # creating a robot on a classroom server needs the host's (or class) token
        ada = client.post("/api/robots", json={"name": "Ada", "seed": 1}, headers=host).json()
        bob = client.post("/api/robots", json={"name": "Bob", "seed": 2}, headers=host).json()
        with client.websocket_connect(f"/ws/robots/{bob['id']}") as ws:  # Bob has a context and a history
            page = Page(ws)
            page.hello(bob["token"])
            utterance = page.wait_utterance()
            page.send(type="reward", utterance_id=utterance, label="good")
            page.wait_type("ack", utterance_id=utterance)
        yield client, ada, bob, settings.db_path


def _settled(client: TestClient, robot_id: int) -> None:
    """Wait (bounded) until the robot has no session open or closing: its close writes the store."""
    hub = client.app.state.hub
    for _ in range(1000):
        if robot_id not in hub.sessions and robot_id not in hub.closing:
            return
        time.sleep(0.01)
    raise AssertionError(f"robot {robot_id} is still open")


def _robot_operations(client: TestClient) -> list[tuple[str, str]]:
    spec = client.get("/openapi.json").json()
    operations = [(method, path) for path, item in spec["paths"].items() if "{robot_id}" in path
                  for method in item if method in ("get", "post", "put", "patch", "delete")]
    assert len(operations) >= 9, operations  # the robot, its brain, token, sessions, history (2), gallery, audio
    return operations


def _url(path: str, robot_id: int) -> str:
    return path.replace("{robot_id}", str(robot_id)).replace("{context_id}", "0")


def _fingerprint(db: Path, robot_id: int) -> list[object]:
    with sqlite3.connect(db) as connection:
        rows: list[object] = [connection.execute("SELECT * FROM robots WHERE id = ?", (robot_id,)).fetchall()]
        for table in ("sessions", "utterances", "rewards", "checkpoints"):
            rows.append(connection.execute(f"SELECT COUNT(*), MAX(id) FROM {table} WHERE robot_id = ?",
                                           (robot_id,)).fetchone())
        return rows


def test_no_route_about_one_robot_opens_with_another_robots_token(room) -> None:
    client, ada, bob, db = room
    _settled(client, bob["id"])
    before = _fingerprint(db, bob["id"])
    for method, path in _robot_operations(client):
        url = _url(path, bob["id"])
        call = getattr(client, method)
        assert call(url).status_code == 401, (method, path)
        theirs = call(url, headers=bearer(ada["token"]))
        assert theirs.status_code == 403, (method, path, theirs.status_code)
        assert call(url + "?token=" + ada["token"]).status_code == 403, (method, path)
        assert call(url, headers=bearer(bob["token"] + "x")).status_code == 403, (method, path)
    assert _fingerprint(db, bob["id"]) == before  # nothing was deleted, exported or changed
    assert client.get(f"/api/robots/{bob['id']}", headers=bearer(bob["token"])).status_code == 200


def test_each_robots_own_token_opens_its_read_routes(room) -> None:
    client, _, bob, _ = room
    for method, path in _robot_operations(client):
        if method != "get":
            continue
        response = client.get(_url(path, bob["id"]), headers=bearer(bob["token"]))
        assert response.status_code == 200, (path, response.status_code)


def test_no_socket_opens_with_another_robots_token(room) -> None:
    client, ada, bob, _ = room
    for token, code in [(ada["token"], 4403), (None, 4401), ("", 4403), (bob["token"][::-1], 4403)]:
        with client.websocket_connect(f"/ws/robots/{bob['id']}") as ws:
            page = Page(ws)
            page.send(type="hello", protocol=1, **({} if token is None else {"token": token}))
            assert closed_with(page)[0] == code, token
    with client.websocket_connect("/ws/host") as ws:
        page = Page(ws)
        page.send(type="hello", protocol=1, token=ada["token"])
        assert closed_with(page)[0] == 4403
    with client.websocket_connect(f"/ws/robots/{bob['id']}") as ws:
        assert Page(ws).hello(HOST_TOKEN)["robot_id"] == bob["id"]


def test_a_robots_token_in_its_own_socket_cannot_reach_another_robot(room) -> None:
    client, ada, bob, db = room
    _settled(client, bob["id"])
    before = _fingerprint(db, bob["id"])
    with client.websocket_connect(f"/ws/robots/{ada['id']}") as ws:
        page = Page(ws)
        assert page.hello(ada["token"])["robot_id"] == ada["id"]
        for utterance in range(1, 6):  # utterance ids name the socket's own robot's utterances only
            page.send(type="reward", utterance_id=utterance, label="bad", request_id=utterance)
            page.wait_type("ack", request_id=utterance)
        page.send(type="teacher", mode="stage2", vowels=["a"])
        page.wait_type("status", teacher="stage2")
    assert _fingerprint(db, bob["id"]) == before
