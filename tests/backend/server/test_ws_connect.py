"""Who may connect: the Origin check (close code 1008), unknown robots (4404), the hello."""

from __future__ import annotations

from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from server_testkit import Page, make_settings

from babbler.server.app import create_app
from babbler.server.hosts import HostPolicy
from babbler.server.settings import Settings


def _closed_with(page: Page) -> int:
    with pytest.raises(ConnectionError) as closed:
        for _ in range(1000):
            page.next()
    return int(str(closed.value).split("code ")[1].split(":")[0])


@pytest.mark.parametrize("origin", ["http://evil.example", "http://testserver.evil.example", "null",
                                    "http://testserver:8001", "file://", "ftp://testserver"])
def test_a_foreign_origin_is_refused_with_1008(client: TestClient, robot: int, connect, origin: str) -> None:
    with connect(robot, headers={"origin": origin}) as page:
        assert _closed_with(page) == 1008


@pytest.mark.parametrize("origin", [None, "http://testserver", "http://TESTSERVER", "http://testserver:80"])
def test_own_origin_or_none_is_allowed(client: TestClient, robot: int, connect, origin: str | None) -> None:
    headers = {} if origin is None else {"origin": origin}
    with connect(robot, headers=headers) as page:
        assert page.hello()["robot_id"] == robot


def test_configured_origins_are_allowed(tmp_path: Path) -> None:
    settings = make_settings(tmp_path, allowed_origins=("http://localhost:5173/",))
    with TestClient(create_app(settings)) as client:
        robot = client.post("/api/robots", json={"name": "Ada", "seed": 1}).json()["id"]
        with client.websocket_connect(f"/ws/robots/{robot}", headers={"origin": "http://localhost:5173"}) as ws:
            assert Page(ws).hello()["robot_id"] == robot
        with client.websocket_connect(f"/ws/robots/{robot}", headers={"origin": "http://localhost:5174"}) as ws:
            assert _closed_with(Page(ws)) == 1008


def test_unknown_robot_is_closed_with_4404(client: TestClient, connect) -> None:
    with connect(77) as page:
        assert _closed_with(page) == 4404


def test_messages_before_hello_are_refused_then_hello_works(client: TestClient, robot: int, connect) -> None:
    with connect(robot) as page:
        page.send(type="reward", utterance_id=1, label="good")
        error = page.next_json()
        assert error["code"] == "protocol" and "hello" in error["message"]
        page.ws.send_bytes(b"BBA1" + b"\x00" * 20)
        assert page.next_json()["code"] == "protocol"
        page.ws.send_text("{oops")
        assert page.next_json()["code"] == "bad_json"
        assert page.hello()["type"] == "welcome"


def test_a_wrong_protocol_version_is_refused(client: TestClient, robot: int, connect) -> None:
    with connect(robot) as page:
        page.send(type="hello", protocol=99)
        error = page.next_json()
        assert error["code"] == "protocol" and "99" in error["message"]
        assert _closed_with(page) == 1002


@pytest.mark.parametrize("origin, bound, public, allowed, expected", [
    (None, "127.0.0.1", (), (), True),
    ("http://127.0.0.1:8000", "127.0.0.1", (), (), True),
    ("http://localhost:8000", "127.0.0.1", (), (), True),
    ("http://[::1]:8000", "127.0.0.1", (), (), True),
    ("http://localhost:8001", "127.0.0.1", (), (), False),
    ("https://class.example", "127.0.0.1", ("class.example",), (), True),
    ("https://class.example:8000", "127.0.0.1", ("class.example",), (), True),
    ("http://class.example.evil.test", "127.0.0.1", ("class.example",), (), False),
    ("http://192.168.1.10:8000", "127.0.0.1", (), (), False),
    ("http://192.168.1.10:8000", "0.0.0.0", (), (), True),
    ("http://x:1", "127.0.0.1", (), ("http://x:1",), True),
    ("http://localhost:99999", "127.0.0.1", (), (), False),
    ("ws://localhost:8000", "127.0.0.1", (), (), False),
    ("http://user@localhost:8000", "127.0.0.1", (), (), False),
])
def test_origin_rules(origin, bound, public, allowed, expected) -> None:
    policy = HostPolicy.from_settings(Settings(host=bound, public_names=public, allowed_origins=allowed))
    assert policy.origin_allowed(origin) is expected


def test_a_page_that_never_says_hello_is_closed(tmp_path: Path) -> None:
    with TestClient(create_app(make_settings(tmp_path, hello_timeout=0.3))) as client:
        robot = client.post("/api/robots", json={"name": "Ada", "seed": 1}).json()["id"]
        with client.websocket_connect(f"/ws/robots/{robot}") as ws:
            assert _closed_with(Page(ws)) == 1008


def test_a_page_that_keeps_flooding_is_disconnected(tmp_path: Path) -> None:
    settings = make_settings(tmp_path, max_messages_per_second=10, flood_disconnect_after=50)
    with TestClient(create_app(settings)) as client:
        robot = client.post("/api/robots", json={"name": "Ada", "seed": 1}).json()["id"]
        with client.websocket_connect(f"/ws/robots/{robot}") as ws:
            page = Page(ws)
            page.hello()
            for _ in range(200):
                ws.send_text('{"type": "undo"}')
            assert _closed_with(page) == 1008
        assert client.get("/api/health").status_code == 200
