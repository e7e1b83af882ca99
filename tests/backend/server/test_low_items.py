"""The low-severity findings of the second hardening round, each held: clear 4xx answers with the security
headers instead of bare 500s, names shown as written, strict numbers on the socket, log redaction of
encoded token names, no robot-existence oracle in strict mode, and the gallery's sounds rendered once."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pytest
from fastapi.testclient import TestClient
from server_testkit import HOST_TOKEN, Page, bearer, closed_with, make_settings, strict_settings, taught
from starlette.applications import Starlette
from starlette.middleware import Middleware
from starlette.routing import Route

from babbler.server.app import create_app
from babbler.server.routes.gallery import rendered_wav
from babbler.server.security import SecurityHeaders, redact_access_log


@pytest.mark.parametrize("name", ["Ada\u202eevil", "Ada\u0085", "A\u200bda", "Ada\u2028", "\ufeffAda", "Ada\u2066"])
def test_names_that_are_not_shown_as_written_are_refused(client: TestClient, name: str) -> None:
    response = client.post("/api/robots", json={"name": name})
    assert response.status_code == 422, response.text
    assert f"U+{ord(next(c for c in name if c not in 'Ada' + 'evil')):04X}" in response.text
    assert response.headers["x-content-type-options"] == "nosniff"
    assert client.get("/api/robots").json()["count"] == 0


def test_a_lone_surrogate_in_a_name_is_a_422(client: TestClient) -> None:
    response = client.post("/api/robots", content=b'{"name": "Ada\\ud800"}', headers={"content-type": "application/json"})
    assert response.status_code == 422, response.text
    assert response.json()["detail"][0]["loc"] == ["body", "name"]
    assert "content-security-policy" in response.headers


def test_ordinary_names_in_any_script_are_kept(client: TestClient) -> None:
    for name in ("Zoë", "ロボット", "Ада", "محمد", "Robo 🤖"):
        created = client.post("/api/robots", json={"name": name})
        assert created.status_code == 201, created.text
        assert created.json()["name"] == name


def test_an_import_name_must_be_shown_as_written(client: TestClient, robot: int) -> None:
    brain = client.get(f"/api/robots/{robot}/brain").content
    response = client.post("/api/robots/import", params={"name": "Eve\u202e"}, content=brain,
                           headers={"content-type": "application/octet-stream"})
    assert response.status_code == 400 and "U+202E" in response.json()["detail"]


@pytest.mark.parametrize("utterance_id", ["1", True, 1.0])
def test_an_utterance_id_must_be_a_json_integer(client: TestClient, robot: int, connect, utterance_id) -> None:
    with connect(robot) as page:
        page.hello()
        page.send(type="reward", utterance_id=utterance_id, label="good", request_id=7)
        page.send(type="undo", request_id=8)  # answered after the reward: a barrier
        page.wait_type("undo_ack", request_id=8)
        errors = [m for m in page.texts if m.get("type") == "error"]
        assert any(e["code"] == "bad_message" and "utterance_id" in e["message"] for e in errors), errors
        assert not any(m.get("request_id") == 7 for m in page.texts if m.get("type") != "error")


@pytest.mark.parametrize("query", ["?%74oken=SECRET", "?TOKEN=SECRET", "?a=1&%74%6F%6B%65%6E=SECRET&b=2",
                                   "?token=SECRET", "?t%6Fken=SECRET#x"])
def test_encoded_token_names_are_redacted_from_the_access_log(query: str) -> None:
    redact_access_log()
    record = logging.LogRecord("uvicorn.access", logging.INFO, __file__, 1, '%s - "%s %s HTTP/%s" %d',
                               ("127.0.0.1:5000", "GET", f"/api/robots/1/brain{query}", "1.1", 200), None)
    for log_filter in logging.getLogger("uvicorn.access").filters:
        log_filter.filter(record)
    line = record.getMessage()
    assert "SECRET" not in line and "/api/robots/1/brain?" in line


def test_strict_sockets_do_not_tell_strangers_which_robots_exist(tmp_path: Path) -> None:
    with TestClient(create_app(strict_settings(tmp_path))) as client:
        robot = client.post("/api/robots", json={"name": "Ada"}, headers=bearer(HOST_TOKEN)).json()["id"]
        answers = {}
        for robot_id in (robot, robot + 1000):
            for token in (None, "not-a-token-of-any-robot"):
                with client.websocket_connect(f"/ws/robots/{robot_id}") as ws:
                    page = Page(ws)
                    page.send(type="hello", protocol=1, **({} if token is None else {"token": token}))
                    code, seen = closed_with(page)
                    answers[robot_id, token] = (code, [m.get("code") for m in seen])
        for token in (None, "not-a-token-of-any-robot"):
            assert answers[robot, token][0] == answers[robot + 1000, token][0] in (4401, 4403)
        # The host learns it.
        with client.websocket_connect(f"/ws/robots/{robot + 1000}") as ws:
            page = Page(ws)
            page.send(type="hello", protocol=1, token=HOST_TOKEN)
            assert closed_with(page)[0] == 4404


def test_a_contexts_sound_is_rendered_once(client: TestClient, robot: int, connect) -> None:
    with connect(robot) as page:
        page.hello()
        page.wait_state(lambda s: s.get("contexts", 0) >= 1, "a context")
    gallery = client.get(f"/api/robots/{robot}/gallery").json()
    url = gallery["contexts"][0]["audio_url"]
    first = client.get(url)
    hits = rendered_wav.cache_info().hits
    second = client.get(url)
    assert first.status_code == second.status_code == 200 and first.content == second.content
    assert first.content[:4] == b"RIFF"
    assert rendered_wav.cache_info().hits == hits + 1


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the learner's own arithmetic on the NaN particles
def test_a_gallery_of_a_corrupt_brain_is_a_clear_409(tmp_path: Path) -> None:
    with TestClient(create_app(make_settings(tmp_path, reconnect_grace=0))) as client:
        robot = client.post("/api/robots", json={"name": "Ada", "seed": 1}).json()["id"]
        taught(client, robot, lambda s: s.get("contexts", 0) >= 1, "a context")
        store = client.app.state.store
        checkpoint = store.latest_checkpoint(robot)
        learners = checkpoint.brain_tree["brain"]["learners"]
        context = sorted(learners)[0]
        learners[context]["learner"]["posterior"]["points"][...] = np.nan  # as no import lets in any more
        store.save_checkpoint(robot, checkpoint.tick, checkpoint.brain_tree)
        for path in (f"/api/robots/{robot}/gallery", f"/api/robots/{robot}/contexts/{context}/audio.wav"):
            response = client.get(path)
            assert response.status_code == 409, (path, response.text)
            assert "non-finite" in response.json()["detail"] and response.headers["x-frame-options"] == "DENY"


def test_an_unhandled_error_is_a_500_with_the_security_headers() -> None:
    def fail(request):
        raise RuntimeError("a bug")

    # As in the app: the server's error middleware outside, the headers inside it.
    app = Starlette(routes=[Route("/fail", fail)], middleware=[Middleware(SecurityHeaders)])
    with TestClient(app, raise_server_exceptions=False) as client:
        response = client.get("/fail")
    assert response.status_code == 500
    assert response.json() == {"detail": "the server failed to handle this request"}
    assert response.headers["x-frame-options"] == "DENY" and "content-security-policy" in response.headers
