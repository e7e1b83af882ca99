"""Brain files: export → import round trip; hostile or invalid files leave the database untouched."""

import hashlib
import io
import json
import zipfile

import numpy as np
import pytest

from babbler import serialization
from babbler.store import BRAIN_FILE_VERSION, BrainFileError, NotFoundError


def _brain():
    rng = np.random.default_rng(7)
    return {
        "version": 1,
        "memory": {"prototypes": rng.standard_normal((4, 725)).astype(np.float32), "ids": np.arange(4)},
        "learners": {"0": {"x": rng.random(10), "n": 3}},
        "tick_count": 50,
    }


def _file_tree(**overrides):
    tree = {
        "robot": {"name": "Ada", "learner": "default", "voice": "child", "config": {"seed": 3}, "ticks": 50,
                  "contexts": 4},
        "tick": 50,
        "brain": _brain(),
    }
    tree.update(overrides)
    return tree


def _file(tree=None, kind="brain", version=BRAIN_FILE_VERSION):
    return serialization.dumps(_file_tree() if tree is None else tree, kind=kind, version=version)


def _with_robot(**fields):
    tree = _file_tree()
    tree["robot"] = {**tree["robot"], **fields}
    return tree


def _without(mapping, key):
    return {k: v for k, v in mapping.items() if k != key}


def _manifest_with_nan():
    buffer = io.BytesIO()
    structure = {**_file_tree(brain={"w": 1.0}), "tick": 1}
    text = json.dumps({"format": "babbler", "kind": "brain", "version": 1, "structure": structure})
    with zipfile.ZipFile(buffer, "w") as archive:
        archive.writestr("manifest.json", text.replace('"w": 1.0', '"w": NaN'))
    return buffer.getvalue()


def test_export_import_round_trip(store, robot, tmp_path):
    store.update_robot_stats(robot, ticks=50, contexts=4)
    store.save_checkpoint(robot, 50, _brain())
    path = tmp_path / "ada.babbler"
    store.export_brain(robot, path)

    seen = []
    imported = store.import_brain(path, validate=seen.append)

    assert imported != robot
    original, copy = store.get_robot(robot), store.get_robot(imported)
    for name in ("name", "learner", "voice", "config", "ticks", "contexts"):
        assert getattr(copy, name) == getattr(original, name)
    checkpoint = store.latest_checkpoint(imported)
    assert checkpoint.tick == 50 and checkpoint.seq == 0
    expected = _brain()
    np.testing.assert_array_equal(checkpoint.brain_tree["memory"]["prototypes"], expected["memory"]["prototypes"])
    assert checkpoint.brain_tree["memory"]["prototypes"].dtype == np.float32
    np.testing.assert_array_equal(checkpoint.brain_tree["learners"]["0"]["x"], expected["learners"]["0"]["x"])
    assert checkpoint.brain_tree["tick_count"] == 50
    assert len(seen) == 1 and set(seen[0]) == set(expected)


def test_import_from_bytes_with_a_new_name(store):
    robot_id = store.import_brain(_file(), name="Copy of Ada")
    assert store.get_robot(robot_id).name == "Copy of Ada"
    assert store.latest_checkpoint(robot_id).tick == 50


def test_export_needs_a_checkpoint(store, robot, tmp_path):
    with pytest.raises(NotFoundError, match="no checkpoint"):
        store.export_brain(robot, tmp_path / "x.babbler")
    with pytest.raises(NotFoundError):
        store.export_brain(999, tmp_path / "x.babbler")


def _refuse(_tree):
    raise ValueError("learner 0 has the wrong dimension")


def _trip(tree):
    return tree["memory"].lower()  # an AttributeError, as a careless check meets a hostile tree


_BAD_FILES = {
    "random bytes": (np.random.default_rng(0).bytes(4096), {}),
    "empty": (b"", {}),
    "truncated": (_file()[:-200], {}),
    "wrong kind": (_file(kind="ihdr"), {}),
    "wrong version": (_file(version=BRAIN_FILE_VERSION + 1), {}),
    "not a mapping": (_file(tree=[1, 2, 3]), {}),
    "missing brain": (_file(tree=_without(_file_tree(), "brain")), {}),
    "missing robot voice": (_file(tree={**_file_tree(), "robot": _without(_file_tree()["robot"], "voice")}), {}),
    "unexpected key": (_file(tree={**_file_tree(), "extra": 1}), {}),
    "tick as text": (_file(tree=_file_tree(tick="50")), {}),
    "tick negative": (_file(tree=_file_tree(tick=-1)), {}),
    "tick beyond 64 bits": (_file(tree=_file_tree(tick=2**70)), {}),
    "ticks as bool": (_file(tree=_with_robot(ticks=True)), {}),
    "name as number": (_file(tree=_with_robot(name=7)), {}),
    "empty name": (_file(tree=_with_robot(name="")), {}),
    "name too long": (_file(tree=_with_robot(name="x" * 10_000)), {}),
    "config as list": (_file(tree=_with_robot(config=[1])), {}),
    "array in config": (_file(tree=_with_robot(config={"a": np.zeros(3)})), {}),
    "brain as list": (_file(tree=_file_tree(brain=[1])), {}),
    "NaN in the manifest": (_manifest_with_nan(), {}),
    "validate hook refuses": (_file(), {"validate": _refuse}),
    "validate hook trips on a lookup": (_file(), {"validate": _trip}),
    "over the size limit": (_file(), {"limits": serialization.Limits(max_file_bytes=1024)}),
}


def _snapshot(store, sql):
    """Every row of every table, and (SQLite) the bytes of the file and its WAL."""
    def digest(path):
        return hashlib.sha256(path.read_bytes()).hexdigest() if path.exists() else None

    tables = ("robots", "sessions", "utterances", "rewards", "checkpoints", "schema_version")
    rows = {table: sql(f"SELECT * FROM {table} ORDER BY 1") for table in tables}
    if store.path is None:
        return rows
    return digest(store.path), digest(store.path.with_name(store.path.name + "-wal")), rows


@pytest.mark.parametrize("as_path", [False, True], ids=["bytes", "path"])
def test_bad_files_are_rejected_and_leave_the_database_untouched(store, robot, make_tick, tmp_path, as_path, sql):
    store.record_tick(make_tick(0))
    store.save_checkpoint(robot, 1, _brain())
    before = _snapshot(store, sql)
    for reason, (data, kwargs) in _BAD_FILES.items():
        source = data
        if as_path:
            source = tmp_path / "bad.babbler"
            source.write_bytes(data)
            file_digest = hashlib.sha256(data).hexdigest()
        with pytest.raises(BrainFileError) as raised:
            store.import_brain(source, **kwargs)
        assert str(raised.value), reason
        assert _snapshot(store, sql) == before, reason
        if as_path:
            assert hashlib.sha256(source.read_bytes()).hexdigest() == file_digest, reason
    assert [r.id for r in store.list_robots()] == [robot]


@pytest.mark.parametrize(
    "reason, needle",
    [
        ("wrong kind", "expected 'brain'"),
        ("wrong version", "unsupported brain file version"),
        ("missing brain", "lacks the key(s) ['brain']"),
        ("unexpected key", "unexpected key(s) ['extra']"),
        ("tick as text", "tick must be an int"),
        ("array in config", "robot.config must be plain JSON"),
        ("validate hook refuses", "learner 0 has the wrong dimension"),
        ("over the size limit", "over the limit of 1024"),
    ],
)
def test_rejections_say_why(store, reason, needle):
    data, kwargs = _BAD_FILES[reason]
    prefix = "^(not a valid brain file|the brain in this file is not valid): "
    with pytest.raises(BrainFileError, match=prefix) as raised:
        store.import_brain(data, **kwargs)
    assert needle in str(raised.value)


def test_bad_name_argument_is_refused(store):
    with pytest.raises(ValueError, match="name"):
        store.import_brain(_file(), name="")
    assert store.list_robots() == []
