"""The page's hashed bundles: gzip from the build's twins when accepted, cached for a year."""

from __future__ import annotations

import gzip
from pathlib import Path

from fastapi.testclient import TestClient
from server_testkit import make_settings

from babbler.server.app import create_app
from babbler.server.assets import IMMUTABLE


def test_a_bundle_is_sent_gzipped_when_accepted_and_cached_for_good(tmp_path: Path) -> None:
    dist = tmp_path / "dist"
    (dist / "assets").mkdir(parents=True)
    (dist / "index.html").write_text("<!doctype html>")
    script = "console.log('page');" * 200
    (dist / "assets" / "index-abc123.js").write_text(script)
    (dist / "assets" / "index-abc123.js.gz").write_bytes(gzip.compress(script.encode()))
    (dist / "assets" / "plain-def456.css").write_text("body{}")
    with TestClient(create_app(make_settings(tmp_path, frontend_dist=dist))) as client:
        zipped = client.get("/assets/index-abc123.js", headers={"Accept-Encoding": "gzip, br"})
        assert zipped.status_code == 200 and zipped.headers["content-encoding"] == "gzip"
        assert zipped.text == script  # the client undid the gzip
        assert int(zipped.headers["content-length"]) < len(script) / 5
        assert zipped.headers["content-type"].startswith(("text/javascript", "application/javascript"))
        assert zipped.headers["cache-control"] == IMMUTABLE
        plain = client.get("/assets/index-abc123.js", headers={"Accept-Encoding": "identity"})
        assert "content-encoding" not in plain.headers and plain.text == script
        assert plain.headers["cache-control"] == IMMUTABLE
        other = client.get("/assets/plain-def456.css", headers={"Accept-Encoding": "gzip"})
        assert other.text == "body{}" and "content-encoding" not in other.headers  # no twin: as it is
        assert client.get("/").headers["cache-control"] == "no-cache"  # the page itself is revalidated
