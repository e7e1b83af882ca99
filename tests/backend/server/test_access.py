"""Who may act on which robot: tokens (hashed), the host token, the loopback relaxation, the join link."""

from __future__ import annotations

import sqlite3
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from server_testkit import HOST_TOKEN, Page, bearer, closed_with, make_settings, strict_settings

from babbler.cli.commands.serve import access_lines
from babbler.server.access import class_token, hash_token, join_path, new_token, token_matches
from babbler.server.app import create_app
from babbler.server.settings import Settings


# ------------------------------------------------------------------ tokens themselves
def test_tokens_are_random_and_only_their_salted_hash_is_kept() -> None:
    token = new_token()
    assert len(token) == 43 and token != new_token()
    first, second = hash_token(token), hash_token(token)
    assert first != second and token not in first  # salted: equal tokens, different hashes
    assert first.startswith("sha256$") and token_matches(token, first) and token_matches(token, second)
    assert not token_matches(token + "x", first) and not token_matches("", first)
    for broken in (None, "", "sha256$zz$00", "md5$00$00", "sha256$00", "x" * 500):
        assert not token_matches(token, broken)
    assert not token_matches("é" * 300, first)  # over the length limit, and not ASCII: still just False
    assert join_path(7, token) == f"/?robot=7&token={token}"


@pytest.mark.parametrize("host, required", [("127.0.0.1", False), ("::1", False), ("localhost", False),
                                            ("127.0.0.2", False), ("0.0.0.0", True), ("192.168.1.10", True),
                                            ("::", True), ("babbler.school.example", True)])
def test_tokens_are_required_unless_bound_to_loopback(host: str, required: bool) -> None:
    settings = Settings(host=host)
    assert settings.tokens_required is required
    assert Settings(host=host, require_tokens=True).tokens_required
    assert not Settings(host=host, require_tokens=False).tokens_required


def test_access_settings_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("BABBLER_REQUIRE_TOKENS", "true")
    monkeypatch.setenv("BABBLER_HOST_TOKEN", HOST_TOKEN)
    monkeypatch.setenv("BABBLER_MAX_ROBOTS", "31")
    settings = Settings.from_env()
    assert settings.tokens_required and settings.host_token == HOST_TOKEN and settings.max_robots == 31
    assert HOST_TOKEN not in repr(settings)
    monkeypatch.setenv("BABBLER_REQUIRE_TOKENS", "auto")
    assert Settings.from_env().require_tokens is None
    monkeypatch.setenv("BABBLER_REQUIRE_TOKENS", "maybe")
    with pytest.raises(ValueError, match="REQUIRE_TOKENS"):
        Settings.from_env()
    with pytest.raises(ValueError, match="host_token"):
        Settings(host_token="short")


def test_serve_says_what_access_it_demands() -> None:
    home = "\n".join(access_lines(Settings(), HOST_TOKEN, token_from_env=True))
    assert "tokens are optional" in home and HOST_TOKEN in home and "BABBLER_HOST_TOKEN" in home
    classroom = "\n".join(access_lines(Settings(host="0.0.0.0"), HOST_TOKEN, token_from_env=False))
    assert "TOKENS REQUIRED" in classroom and HOST_TOKEN in classroom and "new this start" in classroom
    assert f":8000/?view=host#token={HOST_TOKEN}" in classroom and f"http://127.0.0.1:8000/?view=host#token={HOST_TOKEN}" in home
    assert f"/#token={class_token(HOST_TOKEN)}" in classroom and "class join link" in classroom
    assert "class join link" not in home
    careless = "\n".join(access_lines(Settings(host="0.0.0.0", require_tokens=False), HOST_TOKEN, False))
    assert "WARNING" in careless


# ------------------------------------------------------------------ a classroom server
@pytest.fixture
def classroom(tmp_path: Path) -> Iterator[TestClient]:
    with TestClient(create_app(strict_settings(tmp_path))) as client:
        yield client


def _create(client: TestClient, name: str) -> dict:
    """A robot created as a student does: from the class join link's token."""
    link = client.get("/api/host/class-link", headers=bearer(HOST_TOKEN)).json()
    assert link["join_path"] == f"/#token={link['token']}"
    response = client.post("/api/robots", json={"name": name, "seed": 1}, headers=bearer(link["token"]))
    assert response.status_code == 201, response.text
    return response.json()


def test_creating_returns_the_token_once_and_the_database_keeps_only_a_hash(classroom: TestClient,
                                                                          tmp_path: Path) -> None:
    robot = _create(classroom, "Ada")
    token = robot["token"]
    assert robot["join_path"] == f"/?robot={robot['id']}&token={token}"
    shown = classroom.get(f"/api/robots/{robot['id']}", headers=bearer(token)).json()
    assert "token" not in shown and "join_path" not in shown
    with sqlite3.connect(tmp_path / "db.sqlite3") as db:
        (stored,) = db.execute("SELECT token_hash FROM robots WHERE id = ?", (robot["id"],)).fetchone()
    assert stored.startswith("sha256$") and token_matches(token, stored)
    for suffix in ("", "-wal"):
        path = tmp_path / f"db.sqlite3{suffix}"
        if path.exists():
            assert token.encode() not in path.read_bytes()


def test_a_robot_opens_with_its_token_the_host_token_or_not_at_all(classroom: TestClient) -> None:
    robot = _create(classroom, "Ada")
    url = f"/api/robots/{robot['id']}"
    missing = classroom.get(url)
    assert missing.status_code == 401 and missing.headers["www-authenticate"] == "Bearer"
    assert "token" in missing.json()["detail"]
    assert classroom.get(url, headers=bearer("not-the-token")).status_code == 403
    assert classroom.get(url, headers=bearer(robot["token"])).status_code == 200
    assert classroom.get(f"{url}?token={robot['token']}").status_code == 200  # a link's token
    assert classroom.get(url, headers=bearer(HOST_TOKEN)).status_code == 200
    assert classroom.get(url, headers={"Authorization": f"Basic {robot['token']}"}).status_code == 401


def test_one_robots_token_cannot_act_on_another(classroom: TestClient) -> None:
    ada, bob = _create(classroom, "Ada"), _create(classroom, "Bob")
    theirs = bearer(ada["token"])
    for method, path in [("get", ""), ("get", "/brain"), ("get", "/sessions"), ("get", "/history"),
                         ("get", "/history.csv"), ("get", "/gallery"), ("get", "/contexts/0/audio.wav"),
                         ("delete", "")]:
        response = getattr(classroom, method)(f"/api/robots/{bob['id']}{path}", headers=theirs)
        assert response.status_code == 403, (method, path, response.status_code)
    assert classroom.get(f"/api/robots/{bob['id']}", headers=bearer(bob["token"])).status_code == 200
    with classroom.websocket_connect(f"/ws/robots/{bob['id']}") as ws:
        page = Page(ws)
        page.send(type="hello", protocol=1, token=ada["token"])
        code, seen = closed_with(page)
    assert code == 4403 and seen[-1]["code"] == "refused" and "does not open" in seen[-1]["message"]


def test_the_robot_socket_needs_the_token_in_its_hello(classroom: TestClient) -> None:
    robot = _create(classroom, "Ada")
    with classroom.websocket_connect(f"/ws/robots/{robot['id']}") as ws:
        page = Page(ws)
        page.send(type="hello", protocol=1)
        code, seen = closed_with(page)
    assert code == 4401 and seen[-1]["code"] == "refused"
    with classroom.websocket_connect(f"/ws/robots/{robot['id']}?token={robot['token']}") as ws:
        page = Page(ws)  # the URL's token is not read: only the Hello's
        page.send(type="hello", protocol=1)
        assert closed_with(page)[0] == 4401
    for token in (robot["token"], HOST_TOKEN):
        with classroom.websocket_connect(f"/ws/robots/{robot['id']}") as ws:
            page = Page(ws)
            assert page.hello(token)["robot_id"] == robot["id"]
            page.wait_state()
    refusals = classroom.get("/api/host/metrics", headers=bearer(HOST_TOKEN)).json()["refusals"]
    assert refusals.get("robot socket") == 2


def test_host_only_routes(classroom: TestClient) -> None:
    robot = _create(classroom, "Ada")
    exported = classroom.get(f"/api/robots/{robot['id']}/brain", headers=bearer(robot["token"]))
    assert exported.status_code == 200
    for method, path, kwargs in [("get", "/api/robots", {}), ("get", "/api/host/robots", {}),
                                 ("get", "/api/host/metrics", {}),
                                 ("post", f"/api/robots/{robot['id']}/token", {}),
                                 ("post", "/api/robots/import?name=Ada%20copy", {"content": exported.content})]:
        call = getattr(classroom, method)
        assert call(path, **kwargs).status_code == 401, path
        assert call(path, headers=bearer(robot["token"]), **kwargs).status_code == 403, path
        assert call(path, headers=bearer(HOST_TOKEN), **kwargs).status_code in (200, 201), path
    # The import made a robot with a token of its own.
    listed = classroom.get("/api/robots", headers=bearer(HOST_TOKEN)).json()
    assert listed["count"] == 2


def test_a_new_token_voids_the_old_one(classroom: TestClient) -> None:
    robot = _create(classroom, "Ada")
    issued = classroom.post(f"/api/robots/{robot['id']}/token", headers=bearer(HOST_TOKEN))
    assert issued.status_code == 201
    fresh = issued.json()
    assert fresh["join_path"] == f"/?robot={robot['id']}&token={fresh['token']}"
    url = f"/api/robots/{robot['id']}"
    old = classroom.get(url, headers=bearer(robot["token"]))
    assert old.status_code == 403 and "was replaced by a newer one" in old.json()["detail"]  # the old link says so
    assert classroom.get(url, headers=bearer(fresh["token"])).status_code == 200
    assert "was replaced" not in classroom.get(url, headers=bearer("x" * 43)).json()["detail"]
    assert classroom.post("/api/robots/999/token", headers=bearer(HOST_TOKEN)).status_code == 404


def test_a_student_deletes_their_own_robot(classroom: TestClient) -> None:
    robot = _create(classroom, "Ada")
    assert classroom.delete(f"/api/robots/{robot['id']}", headers=bearer(robot["token"])).status_code == 204
    assert classroom.get(f"/api/robots/{robot['id']}", headers=bearer(HOST_TOKEN)).status_code == 404
    assert classroom.get(f"/api/robots/{robot['id']}", headers=bearer(robot["token"])).status_code == 403


def test_a_classroom_reserves_creation_to_the_host_and_the_class_link(classroom: TestClient) -> None:
    refused = classroom.post("/api/robots", json={"name": "Eve"})
    assert refused.status_code == 401 and "class join link" in refused.json()["detail"]
    assert classroom.post("/api/robots", json={"name": "Eve"}, headers=bearer("x" * 43)).status_code == 403
    class_token = classroom.get("/api/host/class-link", headers=bearer(HOST_TOKEN)).json()["token"]
    assert classroom.get("/api/host/class-link", headers=bearer(class_token)).status_code == 403
    robot = _create(classroom, "Ada")
    # The class token creates, and opens nothing else.
    for path in (f"/api/robots/{robot['id']}", "/api/robots", "/api/host/robots"):
        assert classroom.get(path, headers=bearer(class_token)).status_code == 403, path
    with classroom.websocket_connect(f"/ws/robots/{robot['id']}") as ws:
        page = Page(ws)
        page.send(type="hello", protocol=1, token=class_token)
        assert closed_with(page)[0] == 4403


def test_creation_can_be_opened_on_a_classroom_server(tmp_path: Path) -> None:
    with TestClient(create_app(strict_settings(tmp_path, open_creation=True))) as client:
        assert client.post("/api/robots", json={"name": "Ada"}).status_code == 201
        assert client.get("/api/access").json()["open_creation"] is True


def test_creation_can_be_reserved_to_the_host(tmp_path: Path) -> None:
    with TestClient(create_app(strict_settings(tmp_path, open_creation=False))) as client:
        assert client.post("/api/robots", json={"name": "Ada"}).status_code == 401
        assert client.post("/api/robots", json={"name": "Ada"}, headers=bearer("nope")).status_code == 403
        assert client.post("/api/robots", json={"name": "Ada"}, headers=bearer(HOST_TOKEN)).status_code == 201
        assert client.get("/api/access").json()["open_creation"] is False


def test_access_is_public_and_says_what_is_required(classroom: TestClient) -> None:
    info = classroom.get("/api/access").json()
    assert info["tokens_required"] is True and info["open_creation"] is False and info["robots"] == 0
    assert info["limits"]["max_robots"] == 200 and info["limits"]["max_connections_per_robot"] == 4


# ------------------------------------------------------------------ one person at home
def test_loopback_relaxes_only_the_absence_of_a_token(client: TestClient) -> None:
    robot = client.post("/api/robots", json={"name": "Ada", "seed": 1}).json()
    url = f"/api/robots/{robot['id']}"
    assert client.get(url).status_code == 200  # no token: fine on 127.0.0.1
    assert client.get("/api/robots").status_code == 200 and client.get("/api/host/robots").status_code == 200
    assert client.get(url, headers=bearer("a-wrong-token")).status_code == 403  # a token sent is checked
    assert client.get(url, headers=bearer(robot["token"])).status_code == 200
    assert client.get("/api/access").json()["tokens_required"] is False
    with client.websocket_connect(f"/ws/robots/{robot['id']}") as ws:
        page = Page(ws)
        page.send(type="hello", protocol=1, token="a-wrong-token")
        assert closed_with(page)[0] == 4403
    with client.websocket_connect(f"/ws/robots/{robot['id']}") as ws:
        assert Page(ws).hello()["robot_id"] == robot["id"]


def test_a_random_host_token_is_made_when_none_is_set(tmp_path: Path) -> None:
    app = create_app(make_settings(tmp_path, require_tokens=True))
    with TestClient(app) as client:
        token = app.state.host_token
        assert len(token) >= 40
        assert client.get("/api/robots", headers=bearer(token)).status_code == 200
        assert client.get("/api/robots").status_code == 401


def test_the_host_creates_a_class_in_one_step(classroom: TestClient) -> None:
    made = classroom.post("/api/robots/class", json={"names": ["Ada", "Bo", " ada "], "voice": "woman"},
                          headers=bearer(HOST_TOKEN))
    assert made.status_code == 409 and "ada" in made.json()["detail"].lower()  # names are unique: nothing made
    assert classroom.get("/api/robots", headers=bearer(HOST_TOKEN)).json()["count"] == 0
    made = classroom.post("/api/robots/class", json={"names": ["Ada", "Bo"], "count": 3, "voice": "woman"},
                          headers=bearer(HOST_TOKEN))
    assert made.status_code == 201, made.text
    robots = made.json()["robots"]
    assert [r["name"] for r in robots[:2]] == ["Ada", "Bo"] and len(robots) == 3 and robots[2]["name"]
    for robot in robots:
        assert robot["voice"] == "woman" and robot["join_path"] == f"/?robot={robot['id']}&token={robot['token']}"
        assert classroom.get(f"/api/robots/{robot['id']}", headers=bearer(robot["token"])).status_code == 200
    assert classroom.post("/api/robots/class", json={"count": 2}).status_code == 401  # the host's only
