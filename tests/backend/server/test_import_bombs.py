"""Brain import bombs: every bound is applied before anything is allocated, and un-tickable brains are
refused with a 400 that says why.

Caps are proven with *declared* sizes (the zip's size fields rewritten) and small real members: no
test here allocates more than a few MiB. Peak memory under real bombs is measured by
``results/harden/import_bombs_rss.py``.
"""

from __future__ import annotations

import io
import json
import struct
import zipfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from server_testkit import make_settings

from babbler import serialization
from babbler.server.app import create_app
from babbler.server.brain_import import MAX_MANIFEST_BYTES, MAX_MEMBER_BYTES, MAX_VALUES
from babbler.store.brain_file import BRAIN_FILE_KIND, BRAIN_FILE_VERSION

OCTETS = {"content-type": "application/octet-stream"}


@pytest.fixture(scope="module")
def school(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[TestClient, bytes]]:
    """A server and the brain file of a robot that has ticked a little."""
    settings = make_settings(tmp_path_factory.mktemp("bombs"))
    with TestClient(create_app(settings)) as client:
        robot = client.post("/api/robots", json={"name": "Ada", "seed": 1}).json()["id"]
        with client.websocket_connect(f"/ws/robots/{robot}") as ws:
            ws.send_json({"type": "hello", "protocol": 1})
            for _ in range(30):
                ws.receive()
        yield client, client.get(f"/api/robots/{robot}/brain").content


def _import(client: TestClient, payload: bytes) -> Any:
    """Import under a fresh name (robot names are unique: a file's own name is taken by its robot)."""
    name = f"Import {client.get('/api/robots').json()['count'] + 1}"
    return client.post("/api/robots/import", params={"name": name}, content=payload, headers=OCTETS)


def _refused(client: TestClient, payload: bytes, *needles: str) -> str:
    before = client.get("/api/robots").json()["count"]
    response = _import(client, payload)
    assert response.status_code == 400, (response.status_code, response.text[:300])
    assert response.headers["x-content-type-options"] == "nosniff"
    detail = response.json()["detail"]
    for needle in needles:
        assert needle in detail, detail
    assert client.get("/api/robots").json()["count"] == before, "a robot was made"
    return detail


def _members(brain: bytes) -> dict[str, bytes]:
    with zipfile.ZipFile(io.BytesIO(brain)) as archive:
        return {name: archive.read(name) for name in archive.namelist()}


def _zip(members: dict[str, bytes], compression: int = zipfile.ZIP_DEFLATED) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=compression) as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return buffer.getvalue()


def _declare(data: bytes, name: str, size: int | None = None, flags: int | None = None) -> bytes:
    """The zip with member ``name``'s declared uncompressed size (and general flags) rewritten in its local
    and central headers."""
    raw = bytearray(data)
    encoded = name.encode()
    for signature, size_at, flags_at, name_at in ((b"PK\x03\x04", 22, 6, 30), (b"PK\x01\x02", 24, 8, 46)):
        start = 0
        while (start := raw.find(signature, start)) >= 0:
            length = struct.unpack_from("<H", raw, start + name_at - (4 if signature == b"PK\x03\x04" else 18))[0]
            if raw[start + name_at : start + name_at + length] == encoded:
                if size is not None:
                    struct.pack_into("<I", raw, start + size_at, size)
                if flags is not None:
                    struct.pack_into("<H", raw, start + flags_at, flags)
            start += 4
    return bytes(raw)


def _edit_tree(brain: bytes, edit: Callable[[dict], None]) -> bytes:
    tree, _ = serialization.loads(brain, BRAIN_FILE_KIND, [BRAIN_FILE_VERSION])
    edit(tree)
    return serialization.dumps(tree, BRAIN_FILE_KIND, BRAIN_FILE_VERSION)


def _npy(shape: tuple[int, ...], dtype: str, data: bytes) -> bytes:
    buffer = io.BytesIO()
    np.lib.format.write_array_header_1_0(buffer, {"descr": dtype, "fortran_order": False, "shape": shape})
    return buffer.getvalue() + data


def test_the_exported_file_imports_and_ticks(school) -> None:
    client, brain = school
    response = _import(client, brain)
    assert response.status_code == 201, response.text
    with client.websocket_connect(f"/ws/robots/{response.json()['id']}") as ws:
        ws.send_json({"type": "hello", "protocol": 1})
        assert ws.receive_json()["type"] == "welcome"
        assert any(ws.receive().get("text", "").startswith('{"type":"state"') for _ in range(20))


def test_an_unreferenced_member_is_refused_unread(school) -> None:
    client, brain = school
    members = _members(brain)
    members["arrays/a999.npy"] = b"\0" * 4096
    # Its deflate stream is broken: reading it would say "corrupt"; it is refused before that.
    payload = bytearray(_zip(members))
    header = payload.find(b"PK\x03\x04")
    while payload[header + 30 : header + 30 + 15] != b"arrays/a999.npy":
        header = payload.find(b"PK\x03\x04", header + 4)
    extra = struct.unpack_from("<H", payload, header + 28)[0]
    data_at = header + 30 + 15 + extra
    payload[data_at : data_at + 8] = b"\xff" * 8
    _refused(client, bytes(payload), "arrays/a999.npy", "not referenced")


def test_a_manifest_declared_over_its_cap_is_refused(school) -> None:
    client, brain = school
    payload = _declare(brain, "manifest.json", MAX_MANIFEST_BYTES + 1)
    _refused(client, payload, "manifest.json", "over the limit")


def test_a_manifest_that_lies_about_its_size_is_refused(school) -> None:
    client, brain = school
    real = _members(brain)["manifest.json"]
    for size in (len(real) - 10, len(real) + 10):
        detail = _refused(client, _declare(brain, "manifest.json", size), "manifest.json")
        assert "declared size" in detail or "corrupt" in detail


def test_a_manifest_of_too_many_values_is_refused_before_parsing(school) -> None:
    client, brain = school
    members = _members(brain)
    members["manifest.json"] = b"[" + b"[]," * MAX_VALUES + b"[]]"  # 3 MB: a million empty lists
    _refused(client, _zip(members), "values")


def test_an_array_member_declared_over_its_cap_is_refused(school) -> None:
    client, brain = school
    _refused(client, _declare(brain, "arrays/a0.npy", MAX_MEMBER_BYTES + 1), "arrays/a0.npy", "over the limit")


def test_a_huge_shape_is_refused_before_allocating(school) -> None:
    client, brain = school
    members = _members(brain)
    members["arrays/a0.npy"] = _npy((2**40,), "<f8", b"\0" * 8)
    _refused(client, _zip(members), "arrays/a0.npy", "does not fit")


def test_an_expansion_far_beyond_a_brain_files_is_refused(school) -> None:
    client, brain = school
    members = _members(brain)
    members["arrays/a0.npy"] = _npy((2 * 1024 * 1024,), "<f8", bytes(16 * 1024 * 1024))  # 16 MiB of zeros
    _refused(client, _zip(members), "expands")


def test_an_encrypted_member_is_a_clear_400(school) -> None:
    client, brain = school
    _refused(client, _declare(brain, "arrays/a0.npy", flags=0x1), "encrypted")


def test_other_compression_methods_are_refused(school) -> None:
    client, brain = school
    _refused(client, _zip(_members(brain), compression=zipfile.ZIP_LZMA), "compression")


def _learner(tree: dict) -> dict:
    learners = tree["brain"]["brain"]["learners"]
    assert learners, "the robot has no context yet"
    return learners[sorted(learners)[0]]["learner"]


def _float_array(state: dict) -> tuple[dict, str]:
    """The first float array in a learner's state (depth first), as (its dict, its key): any learner's."""
    for key, value in state.items():
        if isinstance(value, np.ndarray) and value.dtype.kind == "f" and value.ndim == 1 and value.size:
            return state, key
        if isinstance(value, dict):
            try:
                return _float_array(value)
            except LookupError:
                continue
    raise LookupError("the learner's state holds no float array")


@pytest.mark.parametrize("field, value", [("next_utterance_id", 2**63 - 2), ("tick_count", 2**62)])
def test_counters_near_the_int64_limit_are_refused(school, field: str, value: int) -> None:
    client, brain = school
    _refused(client, _edit_tree(brain, lambda tree: tree["brain"]["brain"].__setitem__(field, value)),
             "cannot tick", field, "2**53")


def test_file_counters_near_the_int64_limit_are_refused(school) -> None:
    client, brain = school
    _refused(client, _edit_tree(brain, lambda tree: tree.__setitem__("tick", 2**63 - 1)), "tick", "2**53")


@pytest.mark.parametrize("value", [np.nan, np.inf, 1e300])
def test_non_finite_or_huge_learner_state_is_refused(school, value: float) -> None:
    client, brain = school

    def poison(tree: dict) -> None:
        holder, key = _float_array(_learner(tree))
        holder[key][0] = value
        names.append(key)

    names: list[str] = []
    edited = _edit_tree(brain, poison)
    _refused(client, edited, "cannot tick", names[0])


def test_a_learner_whose_shapes_do_not_match_the_config_is_refused(school) -> None:
    client, brain = school

    def reshape(tree: dict) -> None:
        holder, key = _float_array(_learner(tree))
        holder[key] = np.concatenate([holder[key], [0.5]])

    detail = _refused(client, _edit_tree(brain, reshape))
    assert "brain" in detail


def test_a_huge_robot_config_is_refused(school) -> None:
    client, brain = school

    def bloat(tree: dict) -> None:
        tree["robot"]["config"]["padding"] = "x" * 8192

    _refused(client, _edit_tree(brain, bloat), "robot.config", "over the limit")


def test_a_robot_config_that_is_not_the_brains_is_refused(school) -> None:
    client, brain = school

    def other_seed(tree: dict) -> None:
        tree["robot"]["config"]["seed"] = tree["robot"]["config"]["seed"] + 1

    _refused(client, _edit_tree(brain, other_seed), "robot.config", "brain's own")


def test_the_stored_config_is_the_brains(school) -> None:
    client, brain = school
    response = _import(client, brain)
    assert response.status_code == 201
    stored = serialization.loads(client.get(f"/api/robots/{response.json()['id']}/brain").content,
                                 BRAIN_FILE_KIND, [BRAIN_FILE_VERSION])[0]
    assert stored["robot"]["config"] == stored["brain"]["brain"]["config"]
    assert json.dumps(stored["robot"]["config"]).count(":") == 7
