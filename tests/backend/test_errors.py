"""The error family: every error class of the package belongs to it, and the server maps each member to
its HTTP status in one place (through the real app), with the security headers and the ``detail`` shape."""

from __future__ import annotations

import importlib
import inspect
import pkgutil
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

import babbler
from babbler import errors
from babbler.cli import main
from babbler.errors import BabblerError
from babbler.server import failures
from babbler.server.app import create_app
from babbler.server.settings import Settings

HOST_TOKEN = "the-host-token-of-the-error-tests-0123"
_SKIPPED = {"babbler.__main__"}  # running it is the command line itself


def _modules() -> list[str]:
    return sorted(info.name for info in pkgutil.walk_packages(babbler.__path__, "babbler.")
                  if info.name not in _SKIPPED)


def test_every_error_class_of_the_package_is_a_babbler_error() -> None:
    classes = []
    for name in _modules():
        module = importlib.import_module(name)
        classes += [cls for _, cls in inspect.getmembers(module, inspect.isclass)
                    if issubclass(cls, BaseException) and cls.__module__ == name]
    outside = [f"{cls.__module__}.{cls.__qualname__}" for cls in classes if not issubclass(cls, BabblerError)]
    assert outside == []
    # the walk found the named classes of the store, the server, the checkers and the command line
    found = {cls.__name__ for cls in classes}
    assert {"NotFoundError", "StoreError", "BrainFileError", "UnsafeFileError", "AudioFrameError", "UsageError",
            "ProtocolError", "LearnerCheckError", "TeacherCheckError", "SettingsError"} <= found


def test_the_old_names_are_still_caught_as_before() -> None:
    from babbler.store import BrainFileError, NotFoundError, StoreError

    assert issubclass(NotFoundError, LookupError) and issubclass(BrainFileError, ValueError)
    assert issubclass(StoreError, RuntimeError) and issubclass(errors.WrongType, TypeError)


def test_every_member_has_a_status_and_a_socket_code() -> None:
    members = [cls for _, cls in inspect.getmembers(errors, inspect.isclass) if issubclass(cls, BabblerError)]
    for cls in members:
        error = cls("a plain message")
        assert 400 <= failures.http_status(error) <= 599 and failures.socket_code(error)
        assert str(error) == error.message == "a plain message"
    assert failures.http_status(errors.Internal("x")) == 500
    assert failures.close_code(errors.Forbidden("x")) == failures.CLOSE_WRONG_TOKEN
    assert failures.close_code(errors.InvalidInput("x")) is None  # the socket carries on


@pytest.fixture
def strict(tmp_path: Path) -> TestClient:
    settings = Settings(db_path=tmp_path / "db.sqlite3", frontend_dist=tmp_path / "no-page", require_tokens=True,
                        host_token=HOST_TOKEN, public_names=("testserver",), max_brain_file_bytes=2048, max_robots=2)
    with TestClient(create_app(settings)) as client:
        yield client


def _host(**headers: str) -> dict[str, str]:
    return {"authorization": f"Bearer {HOST_TOKEN}", **headers}


def _refusal(response, status: int) -> str:
    assert response.status_code == status, response.text
    assert response.headers["x-frame-options"] == "DENY" and "content-security-policy" in response.headers
    assert "Traceback" not in response.text
    detail = response.json()["detail"]
    assert isinstance(detail, str) and detail
    return detail


def test_each_member_reaches_its_status_through_a_real_route(strict: TestClient) -> None:
    octets = {"content-type": "application/octet-stream"}
    assert "empty" in _refusal(strict.post("/api/robots/import", content=b"", headers=_host(**octets)), 400)
    assert "not a valid brain file" in _refusal(
        strict.post("/api/robots/import", content=b"not a zip", headers=_host(**octets)), 400)
    assert "at most 2048 bytes" in _refusal(
        strict.post("/api/robots/import", content=b"x" * 4096, headers=_host(**octets)), 413)
    assert "octet-stream" in _refusal(
        strict.post("/api/robots/import", content=b"x", headers=_host(**{"content-type": "application/json"})), 415)
    assert "robot 999" in _refusal(strict.get("/api/robots/999", headers=_host()), 404)
    assert "no vowel" in _refusal(strict.get("/api/vowels/o/audio.wav"), 404)
    assert strict.post("/api/robots", json={"name": "Ada"}, headers=_host()).status_code == 201
    assert "exists already" in _refusal(strict.post("/api/robots", json={"name": "ada"}, headers=_host()), 409)
    unauthorized = strict.get("/api/robots")
    _refusal(unauthorized, 401)
    forbidden = strict.get("/api/robots", headers={"authorization": "Bearer not-the-host-token"})
    _refusal(forbidden, 403)
    assert unauthorized.headers["www-authenticate"] == forbidden.headers["www-authenticate"] == "Bearer"


def test_a_server_not_started_is_503(tmp_path: Path) -> None:
    app = create_app(Settings(db_path=tmp_path / "db.sqlite3", frontend_dist=tmp_path / "no-page",
                              public_names=("testserver",)))
    client = TestClient(app)  # no lifespan: the database is not open
    assert "not open" in _refusal(client.get("/api/robots/1"), 503)


@pytest.mark.parametrize("error, status", [(errors.RateLimited("slow down: at most 5 a second"), 429),
                                           (errors.Internal("the learner was asked out of order"), 500)])
def test_members_without_a_route_of_their_own_map_the_same_way(tmp_path: Path, error: BabblerError,
                                                               status: int) -> None:
    # No route raises these today (sockets report rate limits, and Internal is a bug): a route added to the
    # real app raises them, behind the app's own middleware and handlers.
    app = create_app(Settings(db_path=tmp_path / "db.sqlite3", frontend_dist=tmp_path / "no-page",
                              public_names=("testserver",)))

    def raising() -> None:
        raise error

    app.add_api_route("/api/raises", raising)
    with TestClient(app) as client:
        assert _refusal(client.get("/api/raises"), status) == error.message


def test_the_command_line_prints_the_message_without_a_traceback(tmp_path: Path,
                                                                capsys: pytest.CaptureFixture[str]) -> None:
    database = tmp_path / "db.sqlite3"
    assert main(["robots", "list", "--db", str(database)]) == 2  # no database there
    assert main(["brain", "import", str(tmp_path / "nothing.brain"), "--db", str(database)]) == 2
    assert main(["robots", "delete", "7", "--db", str(database)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 3 and all(line.startswith("babbler ") and ": error: " in line for line in lines)
    assert "robot 7" in lines[2] and not any("Traceback" in line for line in lines)
