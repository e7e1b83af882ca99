"""A stranger cannot lock a classroom out: sockets that never say hello hold no connection slot and are
closed within seconds, the doorway is bounded per client address, and creating robots (which mints
tokens) is reserved on a classroom server."""

from __future__ import annotations

from contextlib import ExitStack
from pathlib import Path

from fastapi.testclient import TestClient
from server_testkit import HOST_TOKEN, Page, bearer, closed_with, make_settings, strict_settings

from babbler.server.app import create_app
from babbler.server.doorway import Doorway
from babbler.server.settings import Settings


def test_sockets_without_hello_hold_no_connection_slot(tmp_path: Path) -> None:
    settings = make_settings(tmp_path, max_connections=1, max_waiting_per_address=8)
    with TestClient(create_app(settings)) as client:
        robot = client.post("/api/robots", json={"name": "Ada", "seed": 1}).json()["id"]
        with ExitStack() as silent:
            for _ in range(4):  # an attacker's sockets, connected and silent
                silent.enter_context(client.websocket_connect(f"/ws/robots/{robot}"))
            with client.websocket_connect(f"/ws/robots/{robot}") as ws:  # the real student still gets in
                assert Page(ws).hello()["robot_id"] == robot


def test_a_socket_that_never_says_hello_is_closed_within_seconds(tmp_path: Path) -> None:
    assert Settings().hello_timeout <= 5
    with TestClient(create_app(make_settings(tmp_path, hello_timeout=0.2))) as client:
        with client.websocket_connect("/ws/host") as ws:
            code, seen = closed_with(Page(ws))
    assert code == 1008


def test_the_doorway_is_bounded_per_address(tmp_path: Path) -> None:
    settings = make_settings(tmp_path, max_waiting_per_address=2)
    with TestClient(create_app(settings)) as client:
        with client.websocket_connect("/ws/host"), client.websocket_connect("/ws/host"):
            with client.websocket_connect("/ws/host") as third:
                code, seen = closed_with(Page(third))
        assert code == 1013 and seen[-1]["code"] == "refused" and "waiting for their hello" in seen[-1]["message"]
        metrics = client.get("/api/host/metrics").json()
        assert metrics["limits"]["waiting_per_address"] == 1
        with client.websocket_connect("/ws/host") as again:  # the two closed: room again
            Page(again).send(type="hello", protocol=1)
            assert Page(again).next_json()["type"] == "host"


def test_one_address_cannot_fill_the_server(tmp_path: Path) -> None:
    settings = make_settings(tmp_path, max_connections_per_address=2)
    with TestClient(create_app(settings)) as client:
        robot = client.post("/api/robots", json={"name": "Ada", "seed": 1}).json()["id"]
        with client.websocket_connect(f"/ws/robots/{robot}") as one, client.websocket_connect("/ws/host") as two:
            Page(one).hello()
            Page(two).send(type="hello", protocol=1)
            with client.websocket_connect(f"/ws/robots/{robot}") as three:
                page = Page(three)
                page.send(type="hello", protocol=1)
                code, seen = closed_with(page)
        assert code == 1013 and "maximum of 2 open connections" in seen[-1]["message"]


def test_a_stranger_mints_no_token_on_a_classroom_server(tmp_path: Path) -> None:
    with TestClient(create_app(strict_settings(tmp_path))) as client:
        assert client.post("/api/robots", json={"name": "Eve"}).status_code == 401
        assert client.get("/api/robots", headers=bearer(HOST_TOKEN)).json()["count"] == 0


def test_the_doorway_counts_each_address_and_spares_loopback() -> None:
    doorway = Doorway(Settings(max_waiting_sockets=5, max_waiting_per_address=2, max_connections_per_address=1))
    attacker, student = "10.0.0.66", "10.0.0.7"
    assert doorway.enter(attacker) is None and doorway.enter(attacker) is None
    refused = doorway.enter(attacker)
    assert refused is not None and refused.limit == "waiting_per_address"
    assert doorway.enter(student) is None  # the student still gets in
    for _ in range(2):
        assert doorway.enter("127.0.0.1") is None  # a loopback page is not limited per address...
    assert doorway.enter("127.0.0.1").limit == "waiting"  # ... only by the total
    doorway.leave(student)
    assert doorway.admit(student) is None and doorway.admit(student).limit == "connections_per_address"
    doorway.release(student)
    assert doorway.admit(student) is None
    assert all(doorway.admit("::1") is None for _ in range(3))
