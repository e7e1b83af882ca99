"""Cross-site requests change nothing: a foreign page's form posts and fetches are refused (403 or 415),
and each state-changing route reads only the content type it expects."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from babbler.server.app import create_app
from babbler.server.security import MAX_JSON_BODY_BYTES
from babbler.server.settings import Settings

OWN = "http://127.0.0.1:8000"
FORM = {"content-type": "application/x-www-form-urlencoded"}
CROSS_SITE = {"origin": "http://evil.example", "sec-fetch-site": "cross-site"}


@pytest.fixture
def home(tmp_path: Path) -> Iterator[TestClient]:
    settings = Settings(db_path=tmp_path / "db.sqlite3", frontend_dist=tmp_path / "no-page")
    with TestClient(create_app(settings), base_url=OWN) as client:
        yield client


@pytest.fixture
def created(home: TestClient) -> dict:
    response = home.post("/api/robots", json={"name": "Ada", "seed": 1})
    assert response.status_code == 201, response.text
    return response.json()


def _opens(home: TestClient, robot: dict) -> bool:
    """Whether the robot's original token still opens it (a token that is sent is checked, also on loopback)."""
    return home.get(f"/api/robots/{robot['id']}", headers={"authorization": f"Bearer {robot['token']}"}).status_code == 200


def test_a_cross_site_form_mints_no_token(home: TestClient, created: dict) -> None:
    response = home.post(f"/api/robots/{created['id']}/token", content=b"", headers={**CROSS_SITE, **FORM})
    assert response.status_code == 403, response.text
    assert "token" not in response.json()
    assert _opens(home, created), "the robot's token was replaced"


@pytest.mark.parametrize("headers", [
    {"origin": "http://evil.example"},
    {"sec-fetch-site": "cross-site"},
    {"sec-fetch-site": "same-site", "origin": "http://other.127.0.0.1.nip.io"},
    {"origin": "null"},
])
def test_cross_site_requests_change_nothing(home: TestClient, created: dict, headers: dict) -> None:
    robot = created["id"]
    assert home.post(f"/api/robots/{robot}/token", headers=headers).status_code == 403
    assert home.delete(f"/api/robots/{robot}", headers=headers).status_code == 403
    assert home.post("/api/robots", json={"name": "Eve"}, headers=headers).status_code == 403
    assert home.get("/api/robots").json()["count"] == 1
    assert _opens(home, created)


def test_a_text_plain_post_plants_no_robot(home: TestClient, created: dict) -> None:
    brain = home.get(f"/api/robots/{created['id']}/brain").content
    before = home.get("/api/robots").json()["count"]
    planted = home.post("/api/robots/import", content=brain, headers={**CROSS_SITE, "content-type": "text/plain"})
    assert planted.status_code == 403
    # Even without browser headers, plain text is not a brain file.
    plain = home.post("/api/robots/import", content=brain, headers={"content-type": "text/plain"})
    assert plain.status_code == 415, plain.text
    assert home.get("/api/robots").json()["count"] == before


@pytest.mark.parametrize("content_type", ["application/json", "application/zip", "multipart/form-data; boundary=x"])
def test_import_reads_only_a_brain_file(home: TestClient, created: dict, content_type: str | None) -> None:
    brain = home.get(f"/api/robots/{created['id']}/brain").content
    response = home.post("/api/robots/import", content=brain, headers={"content-type": content_type})
    assert response.status_code == 415, response.text
    assert "application/octet-stream" in response.json()["detail"] or content_type.startswith("multipart")
    assert home.get("/api/robots").json()["count"] == 1


@pytest.mark.parametrize("content_type", ["text/plain", "application/octet-stream", "application/x-www-form-urlencoded"])
def test_create_reads_only_json(home: TestClient, content_type: str) -> None:
    response = home.post("/api/robots", content=json.dumps({"name": "Eve"}), headers={"content-type": content_type})
    assert response.status_code in (415, 422), response.text
    assert home.get("/api/robots").json()["count"] == 0


def test_the_page_itself_may_change_things(home: TestClient, created: dict) -> None:
    """What the page's own fetches send: its origin and ``Sec-Fetch-Site: same-origin``."""
    own = {"origin": OWN, "sec-fetch-site": "same-origin"}
    brain = home.get(f"/api/robots/{created['id']}/brain").content
    assert home.post("/api/robots", json={"name": "Bo"}, headers=own).status_code == 201
    imported = home.post("/api/robots/import", params={"name": "Ada again"}, content=brain,
                         headers={**own, "content-type": "application/octet-stream"})
    assert imported.status_code == 201, imported.text
    assert home.post(f"/api/robots/{created['id']}/token", headers=own).status_code == 201
    assert home.delete(f"/api/robots/{created['id']}", headers=own).status_code == 204
    # Typed in the address bar, or a bookmark: no site at all.
    assert home.post("/api/robots", json={"name": "Cy"}, headers={"sec-fetch-site": "none"}).status_code == 201


def test_reading_is_not_refused_cross_site(home: TestClient, created: dict) -> None:
    """A cross-site GET is answered (the browser keeps the answer from the foreign page: no CORS)."""
    assert home.get("/api/health", headers=CROSS_SITE).status_code == 200


def test_a_body_larger_than_any_route_reads_is_refused_unparsed(home: TestClient) -> None:
    pad = b"x" * MAX_JSON_BODY_BYTES
    declared = home.post("/api/robots", content=b'{"name": "Big", "pad": "' + pad + b'"}',
                         headers={"content-type": "application/json"})
    assert declared.status_code == 413 and str(MAX_JSON_BODY_BYTES) in declared.json()["detail"]
    streamed = home.post("/api/robots", content=iter([b'{"name": "Big", "pad": "', pad, b'"}']),
                         headers={"content-type": "application/json"})
    assert streamed.status_code == 413
    assert home.post("/api/robots", json={"name": "Small"}).status_code == 201
    assert home.get("/api/robots").json()["count"] == 1
