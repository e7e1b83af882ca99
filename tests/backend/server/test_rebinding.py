"""DNS rebinding: a page from a foreign name that resolves to this machine reaches no route and no socket.

The server here runs with its defaults (loopback, no public names): it answers to 127.0.0.1,
localhost and [::1] only. The attacker's page sends ``Host`` and ``Origin`` that agree with
each other, as a rebound page does.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from starlette.websockets import WebSocketDisconnect

from babbler.server.app import create_app
from babbler.server.settings import Settings

REBOUND = "rebind.attacker.test:8000"
ATTACK = {"host": REBOUND, "origin": f"http://{REBOUND}"}


@pytest.fixture
def client(tmp_path: Path) -> Iterator[TestClient]:
    """A loopback server as ``babbler serve`` starts it, reached through 127.0.0.1:8000 (the conftest's
    ``robot`` is made on it)."""
    settings = Settings(db_path=tmp_path / "db.sqlite3", frontend_dist=tmp_path / "no-page")
    with TestClient(create_app(settings), base_url="http://127.0.0.1:8000") as home:
        yield home


@pytest.fixture
def home(client: TestClient) -> TestClient:
    return client


@pytest.mark.parametrize("method, path", [
    ("GET", "/api/robots"), ("GET", "/api/robots/{id}"), ("GET", "/api/robots/{id}/brain"),
    ("POST", "/api/robots/{id}/token"), ("DELETE", "/api/robots/{id}"), ("GET", "/api/host/robots"),
    ("GET", "/api/access"), ("GET", "/api/health"), ("GET", "/docs"), ("GET", "/"),
])
def test_a_foreign_host_reaches_no_route(home: TestClient, robot: int, method: str, path: str) -> None:
    response = home.request(method, path.format(id=robot), headers=ATTACK)
    assert response.status_code == 421, (path, response.status_code, response.text[:200])
    assert "host" in response.json()["detail"]
    assert "frame-ancestors 'none'" in response.headers["content-security-policy"]
    assert response.headers["x-content-type-options"] == "nosniff"
    assert home.get(f"/api/robots/{robot}").status_code == 200, "the robot is still there"


def test_a_foreign_host_creates_nothing(home: TestClient) -> None:
    response = home.post("/api/robots", json={"name": "Planted"}, headers=ATTACK)
    assert response.status_code == 421
    assert home.get("/api/robots").json()["count"] == 0


@pytest.mark.parametrize("path", ["/ws/host", "/ws/robots/{id}"])
def test_a_foreign_host_opens_no_socket(home: TestClient, robot: int, path: str) -> None:
    with pytest.raises(WebSocketDisconnect) as refused:
        with home.websocket_connect(path.format(id=robot), headers=ATTACK) as ws:
            ws.send_json({"type": "hello", "protocol": 1})
            ws.receive_json()
    assert refused.value.code == 1008


@pytest.mark.parametrize("host", ["127.0.0.1:8000", "localhost:8000", "LOCALHOST", "[::1]:8000", "127.0.0.2:8000",
                                  "localhost.:8000"])
def test_loopback_names_are_served(home: TestClient, host: str) -> None:
    assert home.get("/api/health", headers={"host": host}).status_code == 200


@pytest.mark.parametrize("host", ["", "localhost:abc", "evil@localhost", "localhost.attacker.test", "10.0.0.1:8000",
                                  "127.0.0.1.nip.io"])
def test_other_hosts_are_refused(home: TestClient, host: str) -> None:
    assert home.get("/api/health", headers={"host": host}).status_code == 421


def test_an_origin_that_matches_a_foreign_host_is_still_refused(home: TestClient, robot: int) -> None:
    """A socket whose Host is allowed but whose Origin is the rebound name: the Origin is compared with the
    server's list, not with the Host."""
    headers = {"host": "127.0.0.1:8000", "origin": f"http://{REBOUND}"}
    with home.websocket_connect(f"/ws/robots/{robot}", headers=headers) as ws:
        closed = ws.receive()
    assert closed["type"] == "websocket.close" and closed["code"] == 1008


@pytest.mark.parametrize("origin", [None, "http://127.0.0.1:8000", "http://localhost:8000"])
def test_the_own_page_opens_its_socket(home: TestClient, robot: int, origin: str | None) -> None:
    headers = {"host": "127.0.0.1:8000", **({} if origin is None else {"origin": origin})}
    with home.websocket_connect(f"/ws/robots/{robot}", headers=headers) as ws:
        ws.send_json({"type": "hello", "protocol": 1})
        assert ws.receive_json()["type"] == "welcome"


def test_configured_public_names_are_served(tmp_path: Path) -> None:
    settings = Settings(db_path=tmp_path / "db.sqlite3", frontend_dist=tmp_path / "no-page", host="0.0.0.0",
                        public_names=("Babbler.School.Example",), require_tokens=False)
    with TestClient(create_app(settings), base_url="https://babbler.school.example") as client:
        assert client.get("/api/health").status_code == 200
        assert client.get("/api/health", headers={"host": "192.168.1.10:8000"}).status_code == 200
        assert client.get("/api/health", headers={"host": REBOUND}).status_code == 421
        created = client.post("/api/robots", json={"name": "Ada"}, headers={"origin": "https://babbler.school.example"})
        assert created.status_code == 201, created.text


@pytest.mark.parametrize("name", ["http://x.example", "x.example:8000", "a b", "x/y", ""])
def test_public_names_are_bare_host_names(tmp_path: Path, name: str) -> None:
    with pytest.raises(ValueError, match="public_names"):
        Settings(public_names=(name,))
