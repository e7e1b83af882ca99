"""Brain import through the REST route treats every file as hostile: random bytes, truncated files,
path-traversal names, decompression bombs, wrong formats and versions, pickles, bad fields — each is
refused with a 4xx naming the problem, and the database is left exactly as it was."""

from __future__ import annotations

import io
import json
import sqlite3
import struct
import zipfile
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from server_testkit import make_settings

from babbler.server.app import create_app

LIMIT = 2 * 1024 * 1024


@pytest.fixture(scope="module")
def school(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[TestClient, Path, bytes]]:
    """A server with one robot, its exported brain file, and the database path (shared by the module:
    each test compares the database before and after its own request)."""
    settings = make_settings(tmp_path_factory.mktemp("school"), max_brain_file_bytes=LIMIT,
                             max_brain_unpacked_bytes=8 * LIMIT)
    with TestClient(create_app(settings)) as client:
        robot = client.post("/api/robots", json={"name": "Ada", "seed": 1}).json()["id"]
        with client.websocket_connect(f"/ws/robots/{robot}") as ws:  # a brain with something in it
            ws.send_json({"type": "hello", "protocol": 1})
            for _ in range(12):
                ws.receive()
        brain = client.get(f"/api/robots/{robot}/brain").content
        yield client, settings.db_path, brain


def _dump(db: Path) -> list[object]:
    """A fingerprint of the whole database: every table's rows counted, its newest id, the robots."""
    with sqlite3.connect(db) as connection:
        tables = [row[0] for row in connection.execute("SELECT name FROM sqlite_master WHERE type = 'table'")]
        counts = [connection.execute(f"SELECT COUNT(*), MAX(rowid) FROM {table}").fetchone() for table in tables]
        return [tables, counts, connection.execute("SELECT * FROM robots ORDER BY id").fetchall()]


def _refused(client: TestClient, db: Path, payload: bytes, statuses: tuple[int, ...] = (400,)) -> str:
    before = _dump(db)
    response = client.post("/api/robots/import", content=payload,
                           headers={"content-type": "application/octet-stream"})
    assert response.status_code in statuses, (response.status_code, response.text[:300])
    assert _dump(db) == before, "the database changed"
    return response.json()["detail"]


def _members(brain: bytes) -> dict[str, bytes]:
    with zipfile.ZipFile(io.BytesIO(brain)) as archive:
        return {name: archive.read(name) for name in archive.namelist()}


def _zip(members: dict[str, bytes]) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return buffer.getvalue()


def _edit_manifest(brain: bytes, edit: Callable[[dict], None]) -> bytes:
    members = _members(brain)
    manifest = json.loads(members["manifest.json"])
    edit(manifest)
    members["manifest.json"] = json.dumps(manifest).encode()
    return _zip(members)


def test_the_untouched_file_imports(school) -> None:
    client, _, brain = school
    response = client.post("/api/robots/import", params={"name": "Ada again"}, content=brain)
    assert response.status_code == 201, response.text


@settings(max_examples=150, deadline=None, database=None, suppress_health_check=list(HealthCheck))
@given(payload=st.binary(min_size=1, max_size=5000)
       | st.binary(min_size=1, max_size=200).map(lambda b: b"PK\x03\x04" + b))
def test_random_bytes_are_refused(school, payload: bytes) -> None:
    client, db, _ = school
    assert "brain file" in _refused(client, db, payload)


def test_every_truncation_is_refused(school) -> None:
    client, db, brain = school
    cuts = sorted({1, 4, 22, len(brain) // 2, len(brain) - 22, len(brain) - 1}
                  | set(range(0, len(brain), max(1, len(brain) // 40))) - {0})
    for cut in cuts:
        _refused(client, db, brain[:cut])


@pytest.mark.parametrize("name", ["../evil.npy", "/etc/evil.npy", "arrays/../../evil.npy", "arrays/a0.npy/../x",
                                  "..\\evil.npy", "arrays/a0.npy;.txt", "arrays/evil.py", "manifest.json/.."])
def test_path_traversal_names_are_refused(school, tmp_path: Path, name: str) -> None:
    client, db, brain = school
    members = _members(brain)
    members[name] = np.lib.format.__name__.encode()  # anything: it must never be written anywhere
    detail = _refused(client, db, _zip(members))
    assert "unexpected entry" in detail or "brain file" in detail
    assert not (tmp_path / "evil.npy").exists() and not (tmp_path.parent / "evil.npy").exists()


def test_a_decompression_bomb_is_refused_before_it_is_read(school) -> None:
    client, db, brain = school
    bomb = _members(brain)
    bomb["arrays/a999.npy"] = b"\0" * (32 * LIMIT)  # 64 MiB of zeros, about 64 KiB zipped
    payload = _zip(bomb)
    assert len(payload) < LIMIT
    assert "expands to" in _refused(client, db, payload, statuses=(413,))


def _declare_size(payload: bytearray, name: bytes, size: int) -> None:
    """Rewrite the uncompressed size a zip declares for member ``name`` (central directory and local header)."""
    start, found = 0, False
    while (start := payload.find(b"PK\x01\x02", start)) >= 0:
        name_length, extra_length, comment_length = struct.unpack_from("<HHH", payload, start + 28)
        if payload[start + 46 : start + 46 + name_length] == name:
            struct.pack_into("<I", payload, start + 24, size)
            (local,) = struct.unpack_from("<I", payload, start + 42)
            struct.pack_into("<I", payload, local + 22, size)
            found = True
        start += 46 + name_length + extra_length + comment_length
    assert found


def test_a_member_that_lies_about_its_size_is_refused(school) -> None:
    client, db, brain = school
    members = _members(brain)
    members["arrays/a999.npy"] = b"\0" * (32 * LIMIT)  # expands far beyond the limit...
    payload = bytearray(_zip(members))
    _declare_size(payload, b"arrays/a999.npy", 100)  # ... but says it has 100 bytes: read no further than that
    assert "brain file" in _refused(client, db, bytes(payload))


@pytest.mark.parametrize("edit, words", [
    (lambda m: m.update(version=2), "version"),
    (lambda m: m.update(version="1"), "version"),
    (lambda m: m.update(version=True), "version"),
    (lambda m: m.update(kind="ihdr"), "'ihdr' file"),
    (lambda m: m.update(format="zip"), "format"),
    (lambda m: m.pop("structure"), "structure"),
    (lambda m: m.update(structure=[1, 2, 3]), "brain file"),
    (lambda m: m["structure"].pop("brain"), "brain"),
    (lambda m: m["structure"].update(extra=1), "unexpected"),
    (lambda m: m["structure"]["robot"].update(voice="robot"), "voice"),
    (lambda m: m["structure"]["robot"].update(learner="nope"), "learner"),
    (lambda m: m["structure"]["robot"].update(name=""), "name"),
    (lambda m: m["structure"]["robot"].update(name="x" * 500), "name"),
    (lambda m: m["structure"]["robot"].update(ticks=-1), "ticks"),
    (lambda m: m["structure"].update(tick="many"), "tick"),
    (lambda m: m["structure"]["brain"]["brain"].update(version=99), "version"),
    (lambda m: m["structure"]["brain"]["brain"]["config"].update(learner="nope"), "learner"),
    (lambda m: m["structure"]["brain"]["brain"].update(tick_count=-5), "counters"),
    (lambda m: m["structure"]["brain"].update(brain={"__ndarray__": "a424242"}), "missing array"),
])
def test_wrong_formats_versions_and_fields_are_refused(school, edit, words: str) -> None:
    client, db, brain = school
    assert words in _refused(client, db, _edit_manifest(brain, edit))


def test_a_pickle_inside_is_never_loaded(school) -> None:
    client, db, brain = school
    members = _members(brain)
    buffer = io.BytesIO()
    np.save(buffer, np.array([object()], dtype=object), allow_pickle=True)
    first = next(name for name in members if name.startswith("arrays/"))
    members[first] = buffer.getvalue()
    assert "brain file" in _refused(client, db, _zip(members))


def test_the_name_query_is_checked_too(school) -> None:
    client, db, brain = school
    before = _dump(db)
    for name in ("\u0007bell", "   "):
        response = client.post("/api/robots/import", params={"name": name}, content=brain)
        assert response.status_code == 400, name
    assert client.post("/api/robots/import", params={"name": "x" * 101}, content=brain).status_code == 422
    assert _dump(db) == before
