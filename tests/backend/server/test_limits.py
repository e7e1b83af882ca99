"""Every limit answers with a clear error and a log line on the logger ``babbler.server``."""

from __future__ import annotations

import io
import logging
import zipfile
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from server_testkit import Page, closed_with, make_settings

from babbler.server.app import create_app


def _limit_lines(caplog: pytest.LogCaptureFixture, name: str) -> list[str]:
    return [r.getMessage() for r in caplog.records
            if r.name == "babbler.server" and r.getMessage().startswith(f"limit {name} hit")]


def test_robots_per_server(tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    caplog.set_level(logging.WARNING, logger="babbler.server")
    with TestClient(create_app(make_settings(tmp_path, max_robots=2))) as client:
        first = client.post("/api/robots", json={"name": "Ada", "seed": 1})
        assert client.post("/api/robots", json={"name": "Bob"}).status_code == 201
        refused = client.post("/api/robots", json={"name": "Cy"})
        assert refused.status_code == 409 and "maximum of 2 robots" in refused.json()["detail"]
        brain = client.get(f"/api/robots/{first.json()['id']}/brain").content
        assert client.post("/api/robots/import", content=brain).status_code == 409  # imports count too
        assert client.get("/api/robots").json()["count"] == 2
        assert client.get("/api/host/metrics").json()["limits"]["robots"] == 2
    lines = _limit_lines(caplog, "robots")
    assert len(lines) == 2 and "BABBLER_MAX_ROBOTS" in lines[0]


def test_connections_per_robot(tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    caplog.set_level(logging.WARNING, logger="babbler.server")
    with TestClient(create_app(make_settings(tmp_path, max_connections_per_robot=2))) as client:
        robot = client.post("/api/robots", json={"name": "Ada", "seed": 1}).json()["id"]
        with client.websocket_connect(f"/ws/robots/{robot}") as one, \
                client.websocket_connect(f"/ws/robots/{robot}") as two:
            Page(one).hello()
            Page(two).hello()
            with client.websocket_connect(f"/ws/robots/{robot}") as three:
                page = Page(three)
                page.send(type="hello", protocol=1)
                code, seen = closed_with(page)
            assert code == 1013 and seen[-1]["code"] == "refused" and "2 pages" in seen[-1]["message"]
            Page(one).wait_state()  # the two pages carry on
    assert "BABBLER_MAX_CONNECTIONS_PER_ROBOT" in _limit_lines(caplog, "connections_per_robot")[0]


def test_connections_in_total(tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    caplog.set_level(logging.WARNING, logger="babbler.server")
    with TestClient(create_app(make_settings(tmp_path, max_connections=2))) as client:
        ada = client.post("/api/robots", json={"name": "Ada", "seed": 1}).json()["id"]
        bob = client.post("/api/robots", json={"name": "Bob", "seed": 2}).json()["id"]
        with client.websocket_connect(f"/ws/robots/{ada}") as one, client.websocket_connect("/ws/host") as host:
            Page(one).hello()
            Page(host).send(type="hello", protocol=1)
            assert Page(host).next_json()["type"] == "host"  # the host socket's first snapshot
            with client.websocket_connect(f"/ws/robots/{bob}") as three:  # a slot is taken past the hello
                Page(three).send(type="hello", protocol=1)
                code, seen = closed_with(Page(three))
                assert code == 1013 and seen[-1]["code"] == "refused"
        with client.websocket_connect(f"/ws/robots/{bob}") as again:  # room again once they closed
            assert Page(again).hello()["robot_id"] == bob
    assert _limit_lines(caplog, "connections")


def test_message_size_and_rate_are_logged(client: TestClient, robot: int, connect,
                                          caplog: pytest.LogCaptureFixture) -> None:
    caplog.set_level(logging.WARNING, logger="babbler.server")
    with connect(robot) as page:
        page.hello()
        page.ws.send_text('{"type": "undo", "pad": "' + "x" * 300_000 + '"}')
        assert page.wait_type("error")["code"] == "too_large"
        for _ in range(300):
            page.ws.send_text('{"type": "undo"}')
        page.wait_type("error", code="rate_limited")
    assert "300" in _limit_lines(caplog, "message_size")[0] and _limit_lines(caplog, "message_rate")


def _bomb(expanded: int) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("manifest.json", b"{" + b" " * expanded + b"}")
    return buffer.getvalue()


def test_brain_file_size_and_expansion(tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    caplog.set_level(logging.WARNING, logger="babbler.server")
    settings = make_settings(tmp_path, max_brain_file_bytes=64 * 1024, max_brain_unpacked_bytes=1024 * 1024)
    with TestClient(create_app(settings)) as client:
        bomb = _bomb(8 * 1024 * 1024)
        assert len(bomb) < 64 * 1024
        response = client.post("/api/robots/import", content=bomb)
        assert response.status_code == 413 and "expands to" in response.json()["detail"]
        assert client.post("/api/robots/import", content=b"\0" * 70_000).status_code == 413
        assert client.get("/api/robots").json()["count"] == 0
    assert _limit_lines(caplog, "brain_unpacked") and _limit_lines(caplog, "brain_file")


@pytest.mark.parametrize("field, value", [("max_robots", 0), ("max_connections", -1), ("worker_threads", 0),
                                          ("max_connections_per_robot", 1.5), ("reconnect_grace", -1.0),
                                          ("host_update_seconds", 0.0), ("durability", "maybe"),
                                          ("compute_slots", -1), ("require_tokens", "yes")])
def test_limit_settings_are_validated(tmp_path: Path, field: str, value: object) -> None:
    with pytest.raises(ValueError, match=field):
        make_settings(tmp_path, **{field: value})
