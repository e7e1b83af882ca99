"""``babbler robots …`` and ``babbler brain …``: outputs and exit codes."""

import json

import numpy as np
import pytest

import babbler.brain
from babbler.cli import main
from babbler.store import open_store


@pytest.fixture
def brain_check(monkeypatch):
    """Stand in for the brain's deep check (``babbler.brain.validate_brain_tree``); records what it saw."""
    seen = []
    monkeypatch.setattr(babbler.brain, "validate_brain_tree", seen.append, raising=False)
    return seen


@pytest.fixture
def db(store_url):
    """A database (SQLite, then PostgreSQL) with two robots; the first has a checkpoint.

    Returns (its URL, first id, second id).
    """
    path = store_url
    with open_store(path) as store:
        first = store.create_robot("Ada", "default", "child", {"seed": 1})
        second = store.create_robot("Bob", "dudc", "man", {})
        store.update_robot_stats(first, ticks=40, contexts=3)
        store.save_checkpoint(first, 40, {"w": np.arange(3.0), "tick_count": 40})
    return path, first, second


def test_robots_list_table_and_json(db, capsys):
    path, first, second = db
    assert main(["robots", "list", "--db", str(path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["ID", "NAME", "LEARNER", "VOICE", "TICKS", "CONTEXTS", "CREATED"]
    assert lines[1].split()[:6] == [str(first), "Ada", "default", "child", "40", "3"]
    assert lines[2].split()[:4] == [str(second), "Bob", "dudc", "man"]

    assert main(["robots", "list", "--db", str(path), "--json"]) == 0
    robots = json.loads(capsys.readouterr().out)
    assert [(r["id"], r["name"], r["config"]) for r in robots] == [(first, "Ada", {"seed": 1}), (second, "Bob", {})]


def test_robots_list_of_an_empty_or_missing_database(tmp_path, capsys):
    open_store(tmp_path / "empty.sqlite3").close()
    assert main(["robots", "list", "--db", str(tmp_path / "empty.sqlite3")]) == 0
    assert "no robots" in capsys.readouterr().out
    assert main(["robots", "list", "--db", str(tmp_path / "missing.sqlite3")]) == 2
    assert capsys.readouterr().err.strip() == f"babbler robots: error: no database at {tmp_path / 'missing.sqlite3'}"
    assert not (tmp_path / "missing.sqlite3").exists()


def test_robots_delete(db, capsys):
    path, first, second = db
    assert main(["robots", "delete", str(second), "--db", str(path)]) == 0
    assert capsys.readouterr().out.strip() == f"deleted robot {second} (Bob)"
    assert main(["robots", "delete", str(second), "--db", str(path)]) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and f"robot {second} does not exist" in error
    with open_store(path) as store:
        assert [robot.id for robot in store.list_robots()] == [first]


def test_brain_export_then_import(db, tmp_path, capsys, brain_check):
    path, first, _ = db
    brain_path = tmp_path / "ada.babbler"
    assert main(["brain", "export", "--robot", str(first), "-o", str(brain_path), "--db", str(path)]) == 0
    assert brain_path.exists() and str(brain_path) in capsys.readouterr().out

    assert main(["brain", "import", str(brain_path), "--name", "Ada II", "--db", str(path)]) == 0
    new_id = int(capsys.readouterr().out.strip())
    with open_store(path) as store:
        robot = store.get_robot(new_id)
        checkpoint = store.latest_checkpoint(new_id)
    assert (robot.name, robot.learner, robot.ticks, robot.contexts) == ("Ada II", "default", 40, 3)
    assert checkpoint.tick == 40
    np.testing.assert_array_equal(checkpoint.brain_tree["w"], np.arange(3.0))
    assert len(brain_check) == 1 and brain_check[0]["tick_count"] == 40


def test_brain_import_runs_the_brains_deep_check(db, tmp_path, capsys, monkeypatch):
    path, first, _ = db
    brain_path = tmp_path / "ada.babbler"
    main(["brain", "export", "--robot", str(first), "-o", str(brain_path), "--db", str(path)])

    def refuse(tree):
        raise ValueError("learner 0 is malformed")

    monkeypatch.setattr(babbler.brain, "validate_brain_tree", refuse, raising=False)
    assert main(["brain", "import", str(brain_path), "--db", str(path)]) == 2
    assert "learner 0 is malformed" in capsys.readouterr().err
    with open_store(path) as store:
        assert len(store.list_robots()) == 2


def test_brain_import_into_a_new_database(db, tmp_path, capsys, brain_check):
    path, first, _ = db
    brain_path = tmp_path / "ada.babbler"
    main(["brain", "export", "--robot", str(first), "-o", str(brain_path), "--db", str(path)])
    fresh = tmp_path / "elsewhere" / "fresh.sqlite3"
    assert main(["brain", "import", str(brain_path), "--db", str(fresh)]) == 0
    capsys.readouterr()
    with open_store(fresh) as store:
        assert [robot.name for robot in store.list_robots()] == ["Ada"]


def test_brain_import_rejects_a_bad_file_in_one_line(db, tmp_path, capsys):
    path, *_ = db
    bad = tmp_path / "bad.babbler"
    bad.write_bytes(b"PK\x03\x04 not really a zip")
    assert main(["brain", "import", str(bad), "--db", str(path)]) == 2
    error = capsys.readouterr().err
    assert error.startswith("babbler brain: error: ") and "not a valid brain file" in error and error.count("\n") == 1
    assert main(["brain", "import", str(tmp_path / "nowhere.babbler"), "--db", str(path)]) == 2
    assert "cannot read" in capsys.readouterr().err
    with open_store(path) as store:
        assert len(store.list_robots()) == 2


def test_brain_export_errors(db, tmp_path, capsys):
    path, _, second = db
    assert main(["brain", "export", "--robot", str(second), "-o", str(tmp_path / "x.babbler"), "--db", str(path)]) == 2
    assert "no checkpoint" in capsys.readouterr().err
    assert main(["brain", "export", "--robot", "99", "-o", str(tmp_path / "x.babbler"), "--db", str(path)]) == 2
    assert "robot 99 does not exist" in capsys.readouterr().err
    target = tmp_path / "no" / "such" / "dir" / "x.babbler"
    assert main(["brain", "export", "--robot", "1", "-o", str(target), "--db", str(path)]) == 2
    assert "cannot write" in capsys.readouterr().err
