"""An imported robot's configuration is bounded and checked at import, and the public routes never
parse any robot's configuration."""

from __future__ import annotations

import sqlite3

from fastapi.testclient import TestClient
from server_testkit import make_settings

from babbler.server.app import create_app


def test_public_and_creating_routes_read_no_robots_config(tmp_path) -> None:
    settings = make_settings(tmp_path, max_robots=3)
    with TestClient(create_app(settings)) as client:
        for name in ("Ada", "Bo"):
            assert client.post("/api/robots", json={"name": name}).status_code == 201
        # A row whose configuration no route should need: were it parsed, the route would fail.
        with sqlite3.connect(settings.db_path) as db:
            db.execute("UPDATE robots SET config = ? WHERE name = 'Bo'", ("{" * 100_000,))
        access = client.get("/api/access")
        assert access.status_code == 200 and access.json()["robots"] == 2
        assert client.post("/api/robots", json={"name": "Cy"}).status_code == 201
        full = client.post("/api/robots", json={"name": "Di"})
        assert full.status_code == 409 and "maximum of 3" in full.json()["detail"]
