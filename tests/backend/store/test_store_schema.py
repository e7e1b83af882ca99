"""Schema migrations: fresh databases, upgrades, failed upgrades, newer databases refused."""

import sqlite3

import pytest

from babbler.store import LATEST_VERSION, MIGRATIONS, Migration, SchemaVersionError, StoreError, open_store

_V2 = Migration(
    version=2,
    statements=(
        "ALTER TABLE robots ADD COLUMN colour TEXT NOT NULL DEFAULT 'grey'",
        "CREATE TABLE notes (id INTEGER PRIMARY KEY, robot_id INTEGER REFERENCES robots(id), text TEXT)",
    ),
)


def _versions(path):
    with sqlite3.connect(path) as db:
        return [row[0] for row in db.execute("SELECT version FROM schema_version ORDER BY version")]


def _tables(path):
    with sqlite3.connect(path) as db:
        return {row[0] for row in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}


def test_fresh_database_gets_the_latest_version_in_wal_mode(tmp_path):
    path = tmp_path / "nested" / "dir" / "db.sqlite3"
    with open_store(path) as store:
        assert store.schema_version == LATEST_VERSION
        assert store.integrity_check() == "ok"
    assert _versions(path) == [m.version for m in MIGRATIONS]
    assert {"robots", "sessions", "utterances", "rewards", "checkpoints", "schema_version"} <= _tables(path)
    with sqlite3.connect(path) as db:
        assert db.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
        columns = {row[1] for row in db.execute("PRAGMA table_info(robots)")}
    assert "token_hash" in columns


def test_reopening_applies_nothing_twice(tmp_path):
    path = tmp_path / "db.sqlite3"
    with open_store(path) as store:
        robot = store.create_robot("Ada", "default", "child", {})
    with open_store(path) as store:
        assert store.get_robot(robot).name == "Ada"
    assert _versions(path) == [m.version for m in MIGRATIONS]


def test_a_version_1_database_is_migrated_and_keeps_its_rows(tmp_path):
    path = tmp_path / "db.sqlite3"
    with open_store(path, migrations=MIGRATIONS[:1]) as store:
        robot = store.create_robot("Ada", "default", "child", {})
    with open_store(path, migrations=(*MIGRATIONS[:1], _V2)) as store:
        assert store.schema_version == 2
        assert store.get_robot(robot).name == "Ada"
    assert _versions(path) == [1, 2]
    assert "notes" in _tables(path)
    with sqlite3.connect(path) as db:
        assert db.execute("SELECT colour FROM robots").fetchone()[0] == "grey"


def test_a_failing_migration_leaves_the_database_at_its_version(tmp_path):
    path = tmp_path / "db.sqlite3"
    open_store(path, migrations=MIGRATIONS[:1]).close()
    broken = Migration(2, ("CREATE TABLE fine (x INTEGER)", "THIS IS NOT SQL"))
    with pytest.raises(StoreError, match="migration to version 2 failed"):
        open_store(path, migrations=(*MIGRATIONS[:1], broken))
    assert _versions(path) == [1]
    assert "fine" not in _tables(path)


def test_a_newer_database_is_refused_and_left_alone(tmp_path):
    path = tmp_path / "db.sqlite3"
    open_store(path, migrations=(*MIGRATIONS[:1], _V2)).close()
    before = path.read_bytes()
    with pytest.raises(SchemaVersionError, match="schema version 2, newer than this build of babbler knows"):
        open_store(path, migrations=MIGRATIONS[:1])
    assert path.read_bytes() == before


def test_migrations_must_be_numbered_in_order(tmp_path):
    with pytest.raises(ValueError, match="1, 2, … in order"):
        open_store(tmp_path / "db.sqlite3", migrations=(MIGRATIONS[0], Migration(3, ())))


def test_a_file_that_is_not_a_database_is_refused_clearly(tmp_path):
    path = tmp_path / "db.sqlite3"
    path.write_bytes(b"this is not sqlite" * 100)
    with pytest.raises(StoreError, match="not a usable Babbler database"):
        open_store(path)


def test_unknown_durability_mode_is_refused(tmp_path):
    with pytest.raises(ValueError, match="durability"):
        open_store(tmp_path / "db.sqlite3", durability="off")


def test_a_path_that_cannot_be_a_database_is_refused_clearly(tmp_path):
    (tmp_path / "db.sqlite3").mkdir()
    with pytest.raises(StoreError, match="db.sqlite3"):
        open_store(tmp_path / "db.sqlite3")
