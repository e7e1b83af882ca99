"""Security headers on every response (API, page, errors, docs), and tokens kept out of the access log."""

from __future__ import annotations

import logging
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from server_testkit import make_settings

from babbler.server.app import create_app
from babbler.server.security import PAGE_POLICY, redact_access_log

FIXED = {"x-content-type-options": "nosniff", "referrer-policy": "no-referrer", "x-frame-options": "DENY"}


@pytest.fixture
def built(tmp_path: Path) -> Path:
    dist = tmp_path / "dist"
    (dist / "assets").mkdir(parents=True)
    (dist / "index.html").write_text('<!doctype html><script type="module" src="/assets/index.js"></script>')
    (dist / "assets" / "index.js").write_text("console.log('page');")
    (dist / "favicon.svg").write_text('<svg xmlns="http://www.w3.org/2000/svg"/>')
    return dist


def test_every_response_carries_the_headers(tmp_path: Path, built: Path) -> None:
    with TestClient(create_app(make_settings(tmp_path, frontend_dist=built))) as client:
        robot = client.post("/api/robots", json={"name": "Ada", "seed": 1}).json()["id"]
        for method, path, status in [("get", "/", 200), ("get", "/assets/index.js", 200), ("get", "/favicon.svg", 200),
                                     ("get", "/api/health", 200), ("get", "/api/robots/999", 404),
                                     ("post", "/api/robots", 422), ("get", f"/api/robots/{robot}/brain", 200),
                                     ("get", "/openapi.json", 200), ("get", "/nowhere", 404),
                                     ("delete", "/api/vowels", 405)]:
            response = getattr(client, method)(path)
            assert response.status_code == status, path
            assert response.headers["content-security-policy"] == PAGE_POLICY, path
            for name, value in FIXED.items():
                assert response.headers[name] == value, (path, name)
        docs = client.get("/docs")
        assert docs.status_code == 200 and docs.headers["content-security-policy"] == PAGE_POLICY
        # The reference runs no script and loads nothing from another origin.
        assert "<script" not in docs.text and "http://" not in docs.text and "https://" not in docs.text
        assert "/api/robots/import" in docs.text and "&amp;token=" in docs.text  # every text escaped


def test_the_page_policy_allows_no_inline_script() -> None:
    directives = dict(part.strip().split(" ", 1) for part in PAGE_POLICY.split(";"))
    assert directives["script-src"] == "'self'"  # no 'unsafe-inline', no 'unsafe-eval'
    assert directives["frame-ancestors"] == "'none'" and directives["base-uri"] == "'none'"
    assert directives["default-src"] == "'self'" and "ws:" in directives["connect-src"]
    assert "blob:" in directives["media-src"] and "blob:" in directives["worker-src"]


def test_a_token_on_a_url_is_not_written_to_the_access_log() -> None:
    redact_access_log()
    redact_access_log()  # once is enough: no second filter
    access = logging.getLogger("uvicorn.access")
    assert sum(type(f).__name__ == "_RedactTokens" for f in access.filters) == 1
    record = logging.LogRecord("uvicorn.access", logging.INFO, __file__, 1, '%s - "%s %s HTTP/%s" %d',
                               ("127.0.0.1:5", "GET", "/api/robots/1/brain?token=SECRET&x=1", "1.1", 200), None)
    for log_filter in access.filters:
        log_filter.filter(record)
    assert "SECRET" not in record.getMessage() and "token=…&x=1" in record.getMessage()
