"""The REST routes: robots, brain files, vowels, sessions and history, gallery, OpenAPI."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np
import pytest
import soundfile
from fastapi.testclient import TestClient

from babbler import learners
from babbler.brain.babbling import ROBOT_LEARNER
from babbler.paths import SHARED_DIR
from babbler.server.app import create_app

from server_testkit import make_settings


# ------------------------------------------------------------------ robots
def test_create_list_get_delete_robot(client: TestClient) -> None:
    created = client.post("/api/robots", json={"name": "  Ada ", "learner": "default", "voice": "woman"})
    assert created.status_code == 201
    robot = created.json()
    assert robot["name"] == "Ada" and robot["learner"] == ROBOT_LEARNER and robot["voice"] == "woman"
    assert robot["ticks"] == 0 and robot["live"] is False
    token = robot.pop("token")  # shown once, with the join link
    assert robot.pop("join_path") == f"/?robot={robot['id']}&token={token}" and len(token) == 43
    listed = client.get("/api/robots").json()
    assert listed["count"] == 1 and listed["data"][0]["id"] == robot["id"]
    assert client.get(f"/api/robots/{robot['id']}").json() == robot
    assert client.delete(f"/api/robots/{robot['id']}").status_code == 204
    assert client.get(f"/api/robots/{robot['id']}").status_code == 404
    assert client.get("/api/robots").json() == {"data": [], "count": 0}


@pytest.mark.parametrize("body, field", [
    ({"name": "Ada", "learner": "nope"}, "learner"),
    ({"name": "Ada", "voice": "robot"}, "voice"),
    ({"name": ""}, "name"),
    ({"name": "   "}, "name"),
    ({"name": "Ada", "seed": -1}, "seed"),
    ({"name": "Ada", "colour": "blue"}, "colour"),
])
def test_create_robot_refuses_bad_fields_with_422(client: TestClient, body: dict, field: str) -> None:
    response = client.post("/api/robots", json=body)
    assert response.status_code == 422
    assert field in json.dumps(response.json()["detail"])
    assert client.get("/api/robots").json()["count"] == 0


def test_every_registered_learner_is_accepted(client: TestClient) -> None:
    for name in learners.names():
        assert client.post("/api/robots", json={"name": name, "learner": name}).status_code == 201


@pytest.mark.parametrize("method, path", [
    ("get", "/api/robots/99"), ("delete", "/api/robots/99"), ("get", "/api/robots/99/brain"),
    ("get", "/api/robots/99/sessions"), ("get", "/api/robots/99/history"), ("get", "/api/robots/99/history.csv"),
    ("get", "/api/robots/99/gallery"), ("get", "/api/robots/99/contexts/0/audio.wav"),
])
def test_unknown_robot_is_404(client: TestClient, method: str, path: str) -> None:
    response = getattr(client, method)(path)
    assert response.status_code == 404
    assert "99" in response.json()["detail"]


# ------------------------------------------------------------- brain files
def test_brain_export_then_import_makes_an_equal_robot(client: TestClient, robot: int) -> None:
    exported = client.get(f"/api/robots/{robot}/brain")
    assert exported.status_code == 200
    assert exported.headers["content-type"] == "application/octet-stream"
    assert "attachment" in exported.headers["content-disposition"]
    imported = client.post("/api/robots/import?name=Copy", content=exported.content,
                           headers={"content-type": "application/octet-stream"})
    assert imported.status_code == 201, imported.text
    copy = imported.json()
    assert copy["name"] == "Copy" and copy["id"] != robot and copy["learner"] == ROBOT_LEARNER
    again = client.get(f"/api/robots/{copy['id']}/brain")
    assert again.status_code == 200


@pytest.mark.parametrize("payload", [b"not a brain file at all", b"PK\x03\x04" + b"\x00" * 64, bytes(range(256)) * 8])
def test_garbage_import_is_400_and_leaves_the_database_untouched(client: TestClient, robot: int,
                                                                 payload: bytes) -> None:
    before = client.get("/api/robots").json()
    response = client.post("/api/robots/import", content=payload, headers={"content-type": "application/octet-stream"})
    assert response.status_code == 400
    assert "brain file" in response.json()["detail"]
    assert client.get("/api/robots").json() == before


def test_empty_import_is_400(client: TestClient) -> None:
    response = client.post("/api/robots/import", content=b"")
    assert response.status_code == 400
    assert "empty" in response.json()["detail"]


def test_oversize_import_is_413_and_leaves_the_database_untouched(tmp_path: Path) -> None:
    with TestClient(create_app(make_settings(tmp_path, max_brain_file_bytes=4096))) as client:
        client.post("/api/robots", json={"name": "Ada", "seed": 1})
        before = client.get("/api/robots").json()
        big = client.get("/api/robots/1/brain").content
        assert len(big) > 4096
        response = client.post("/api/robots/import", content=big)
        assert response.status_code == 413
        assert "4096" in response.json()["detail"]

        def chunks():  # no Content-Length: the limit holds while streaming
            for start in range(0, len(big), 1000):
                yield big[start : start + 1000]

        assert client.post("/api/robots/import", content=chunks()).status_code == 413
        assert client.get("/api/robots").json() == before


# ------------------------------------------------------------------ vowels
@pytest.mark.parametrize("path, name", [("/api/vowels", "vowels.json"), ("/api/vowels/pb", "pb_tokens.json")])
def test_vowel_documents_are_the_shared_files(client: TestClient, path: str, name: str) -> None:
    response = client.get(path)
    assert response.status_code == 200
    assert response.json() == json.loads((SHARED_DIR / name).read_text())


# ------------------------------------------------- sessions, history, gallery
@pytest.fixture
def taught(client: TestClient, robot: int, connect) -> int:
    """The robot after a short lesson: a few utterances, the first rewarded good."""
    with connect(robot) as page:
        page.hello()
        first = page.wait_utterance()
        page.send(type="reward", utterance_id=first, label="good")
        page.wait_type("ack", utterance_id=first)
        page.wait_utterance()
    return robot


def test_sessions_and_history(client: TestClient, taught: int) -> None:
    sessions = client.get(f"/api/robots/{taught}/sessions").json()
    assert len(sessions) == 1 and sessions[0]["teacher"] == "human"
    history = client.get(f"/api/robots/{taught}/history").json()
    assert history["count"] == len(history["data"]) >= 2
    ticks = [row["tick"] for row in history["data"]]
    assert ticks == sorted(ticks)
    assert "good" in [row["reward"] for row in history["data"]]
    spoken = [row for row in history["data"] if row["action"] is not None]
    assert spoken and len(spoken[0]["action"]) == 10 and len(spoken[0]["hl"]) == 10
    newest = client.get(f"/api/robots/{taught}/history?limit=1").json()
    assert newest["count"] == 1 and newest["data"][0]["tick"] == ticks[-1]
    one = client.get(f"/api/robots/{taught}/history?session_id={sessions[0]['id']}").json()
    assert one["count"] == history["count"]
    assert client.get(f"/api/robots/{taught}/history?session_id=999").status_code == 404
    assert client.get(f"/api/robots/{taught}/history?limit=0").status_code == 422


def test_history_csv_download(client: TestClient, taught: int) -> None:
    response = client.get(f"/api/robots/{taught}/history.csv")
    assert response.status_code == 200
    assert response.headers["content-type"].startswith("text/csv")
    assert "attachment" in response.headers["content-disposition"]
    rows = list(csv.DictReader(io.StringIO(response.text)))
    assert len(rows) == client.get(f"/api/robots/{taught}/history").json()["count"]
    assert {"tick", "context_id", "reward", "action_0"} <= set(rows[0])


def test_gallery_replays_each_context(client: TestClient, taught: int) -> None:
    gallery = client.get(f"/api/robots/{taught}/gallery").json()
    assert gallery["robot_id"] == taught and isinstance(gallery["live"], bool)
    assert gallery["contexts"]
    entry = gallery["contexts"][0]
    assert len(entry["action"]) == 10 and len(entry["hl"]) == 10 and len(entry["formants"]) == 3
    audio = client.get(entry["audio_url"])
    assert audio.status_code == 200 and audio.headers["content-type"] == "audio/wav"
    samples, rate = soundfile.read(io.BytesIO(audio.content))
    assert rate == 11025 and samples.shape == (11025,) and np.max(np.abs(samples)) > 0.001
    assert client.get(f"/api/robots/{taught}/contexts/9999/audio.wav").status_code == 404


def test_openapi_documents_the_routes(client: TestClient) -> None:
    spec = client.get("/openapi.json").json()
    for path in ("/api/robots", "/api/robots/{robot_id}", "/api/robots/{robot_id}/brain", "/api/robots/import",
                 "/api/robots/{robot_id}/history", "/api/robots/{robot_id}/history.csv",
                 "/api/robots/{robot_id}/gallery", "/api/robots/{robot_id}/contexts/{context_id}/audio.wav",
                 "/api/vowels", "/api/vowels/pb", "/api/robots/{robot_id}/sessions", "/api/health"):
        assert path in spec["paths"], path
    assert {"RobotPublic", "RobotCreate", "Gallery", "HistoryPublic"} <= set(spec["components"]["schemas"])
    assert client.get("/docs").status_code == 200


def test_health_still_answers(client: TestClient) -> None:
    assert client.get("/api/health").json()["status"] == "ok"


def test_robot_names_are_unique_and_a_nameless_robot_gets_a_friendly_one(client: TestClient, robot: int) -> None:
    taken = client.get(f"/api/robots/{robot}").json()["name"]
    again = client.post("/api/robots", json={"name": f"  {taken.upper()} "})
    assert again.status_code == 409 and "exists already" in again.json()["detail"]
    first, second = (client.post("/api/robots", json={}).json() for _ in range(2))
    assert first["name"] != second["name"] and all(len(r["name"].split()) == 2 for r in (first, second))
    # A re-import of the same file asks for a new name; with one it is a second robot.
    brain = client.get(f"/api/robots/{robot}/brain").content
    refused = client.post("/api/robots/import", content=brain)
    assert refused.status_code == 409 and taken in refused.json()["detail"]
    assert client.post("/api/robots/import", params={"name": "Twin"}, content=brain).json()["name"] == "Twin"


def test_a_target_vowel_is_heard_in_the_robots_own_voice(client: TestClient) -> None:
    from babbler.body import Body

    response = client.get("/api/vowels/a/audio.wav", params={"voice": "woman"})
    assert response.status_code == 200 and response.headers["content-type"] == "audio/wav"
    audio, rate = soundfile.read(io.BytesIO(response.content))
    body = Body("woman")
    expected = body.utter(body.target_action("a"), seed=0)
    assert rate == body.sample_rate and audio.shape == expected.shape
    assert np.max(np.abs(audio - expected)) < 1e-4  # the mouth's own /a/, 16-bit
    assert client.get("/api/vowels/zz/audio.wav").status_code == 404
