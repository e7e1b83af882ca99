"""Safe files: round trips, and hostile archives rejected with clear errors."""

import io
import json
import zipfile

import numpy as np
import pytest

from babbler import serialization as ser


def _tree():
    rng = np.random.default_rng(3)
    return {
        "name": "x",
        "n": 3,
        "big": rng.bit_generator.state["state"]["state"],  # a >64-bit int, as RNG states have
        "ok": True,
        "none": None,
        "values": [1.5, {"a": rng.standard_normal((4, 3)).astype(np.float32)}],
        "ids": np.arange(5, dtype=np.int64),
    }


def test_round_trip_preserves_values_and_dtypes(tmp_path):
    tree = _tree()
    ser.save(tmp_path / "f.babbler", tree, kind="test", version=1)
    loaded, version = ser.load(tmp_path / "f.babbler", kind="test", versions=[1])
    assert version == 1
    assert loaded["big"] == tree["big"] and loaded["ok"] is True and loaded["none"] is None
    np.testing.assert_array_equal(loaded["values"][1]["a"], tree["values"][1]["a"])
    assert loaded["values"][1]["a"].dtype == np.float32
    np.testing.assert_array_equal(loaded["ids"], tree["ids"])


def test_bytes_are_deterministic():
    assert ser.dumps(_tree(), "test", 1) == ser.dumps(_tree(), "test", 1)


@pytest.mark.parametrize("value", [object(), {1: 2}, np.array([object()]), float("nan")])
def test_pack_rejects_non_plain_values(value):
    with pytest.raises((TypeError, ValueError)):
        ser.pack({"v": value})


def _zip(members: dict[str, bytes]) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, body in members.items():
            archive.writestr(name, body)
    return buffer.getvalue()


def _manifest(**overrides):
    manifest = {"format": "babbler", "kind": "test", "version": 1, "structure": {"a": {"__ndarray__": "a0"}}}
    manifest.update(overrides)
    return json.dumps(manifest).encode()


def _npy(array):
    buffer = io.BytesIO()
    np.save(buffer, array, allow_pickle=True)
    return buffer.getvalue()


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (b"", "not a zip"),
        (np.random.default_rng(0).bytes(1000), "not a zip"),
        (ser.dumps({"a": np.zeros(50)}, "test", 1)[:-40], "not a zip|corrupt"),
        (_zip({"../evil": b"x", "manifest.json": _manifest()}), "unexpected entry"),
        (_zip({"/etc/passwd": b"x", "manifest.json": _manifest()}), "unexpected entry"),
        (_zip({"arrays/a0.npy": _npy(np.zeros(2))}), "no manifest"),
        (_zip({"manifest.json": b"{not json"}), "not valid JSON"),
        (_zip({"manifest.json": _manifest(format="other")}), "not a Babbler file"),
        (_zip({"manifest.json": _manifest(kind="brain")}), "expected 'test'"),
        (_zip({"manifest.json": _manifest(version=99)}), "unsupported test file version 99"),
        (_zip({"manifest.json": _manifest()}), "missing array"),
        (_zip({"manifest.json": _manifest(), "arrays/a0.npy": _npy(np.array([{"x": 1}], dtype=object))}), "forbidden dtype"),
        (_zip({"manifest.json": _manifest(), "arrays/a0.npy": b"garbage"}), "not a valid array"),
    ],
)
def test_hostile_files_are_rejected_with_a_reason(data, message):
    with pytest.raises(ser.UnsafeFileError, match=message):
        ser.loads(data, kind="test", versions=[1])


def test_decompression_bomb_is_rejected_before_expansion():
    bomb = _zip({"manifest.json": _manifest(), "arrays/a0.npy": b"\0" * (20 * 1024 * 1024)})
    assert len(bomb) < 100_000
    with pytest.raises(ser.UnsafeFileError, match="over the limit"):
        ser.loads(bomb, kind="test", versions=[1], limits=ser.Limits(max_total_bytes=1024 * 1024))


def test_oversize_file_is_rejected(tmp_path):
    path = tmp_path / "big.babbler"
    path.write_bytes(b"\0" * 2048)
    with pytest.raises(ser.UnsafeFileError, match="over the limit"):
        ser.load(path, kind="test", versions=[1], limits=ser.Limits(max_file_bytes=1024))
