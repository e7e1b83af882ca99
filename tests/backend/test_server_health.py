"""``/api/health`` and the serving of the built page (``/``, ``/assets``, top-level public files)."""

from __future__ import annotations

from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from babbler import __version__
from babbler.server.app import create_app
from babbler.server.settings import Settings


def _client(tmp_path: Path, dist: Path) -> TestClient:
    return TestClient(create_app(Settings(db_path=tmp_path / "test.sqlite3", frontend_dist=dist,
                                              public_names=("testserver",))))


@pytest.fixture
def built(tmp_path: Path) -> Path:
    """A minimal stand-in for ``frontend/dist`` as ``vite build`` lays it out."""
    dist = tmp_path / "dist"
    (dist / "assets").mkdir(parents=True)
    (dist / "index.html").write_text('<!doctype html><div id="root"></div><script src="/assets/index-abc.js"></script>')
    (dist / "assets" / "index-abc.js").write_text("console.log('page');")
    (dist / "assets" / "capture.worklet-def.js").write_text("registerProcessor('babbler-capture', class {});")
    (dist / "favicon.svg").write_text('<svg xmlns="http://www.w3.org/2000/svg"/>')
    return dist


def test_health_reports_ok_and_version(tmp_path: Path) -> None:
    response = _client(tmp_path, tmp_path / "nowhere").get("/api/health")
    assert response.status_code == 200
    assert response.headers["content-type"].startswith("application/json")
    assert response.json() == {"status": "ok", "version": __version__}


def test_page_missing_gives_503_json(tmp_path: Path) -> None:
    client = _client(tmp_path, tmp_path / "nowhere")
    response = client.get("/")
    assert response.status_code == 503
    assert "not built" in response.json()["error"]
    assert "make install" in response.json()["error"]
    assert client.get("/api/health").status_code == 200
    assert client.get("/assets/index-abc.js").status_code == 404


def test_built_page_is_served(tmp_path: Path, built: Path) -> None:
    client = _client(tmp_path, built)
    response = client.get("/")
    assert response.status_code == 200
    assert response.headers["content-type"].startswith("text/html")
    assert response.headers["cache-control"] == "no-cache"
    assert '<div id="root">' in response.text


@pytest.mark.parametrize("name", ["index-abc.js", "capture.worklet-def.js"])
def test_assets_are_served_as_javascript(tmp_path: Path, built: Path, name: str) -> None:
    response = _client(tmp_path, built).get(f"/assets/{name}")
    assert response.status_code == 200
    # audioWorklet.addModule() and module scripts need a JavaScript MIME type.
    assert response.headers["content-type"].split(";")[0] in {"text/javascript", "application/javascript"}
    assert response.text == (built / "assets" / name).read_text()


def test_top_level_public_files_are_served(tmp_path: Path, built: Path) -> None:
    client = _client(tmp_path, built)
    response = client.get("/favicon.svg")
    assert response.status_code == 200
    assert response.headers["content-type"].startswith("image/svg+xml")
    assert client.head("/favicon.svg").status_code == 200
    assert client.get("/index.html").status_code == 404
    assert client.get("/assets/missing.js").status_code == 404
    assert client.get("/../pyproject.toml").status_code == 404
