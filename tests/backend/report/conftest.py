"""Report fixtures: a database with one synthetic stage-2 robot (see :mod:`report_db`)."""

import pytest

from babbler.store import open_store
from report_db import write_robot


@pytest.fixture
def db_path(tmp_path):
    """A database with one synthetic stage-2 robot (vowels /ɪ/ and /ɑ/); returns (path, robot id)."""
    path = tmp_path / "report.sqlite3"
    with open_store(path, durability="rewards") as store:
        robot = write_robot(store)
    return path, robot


@pytest.fixture
def store(db_path):
    path, _ = db_path
    with open_store(path, durability="rewards") as opened:
        yield opened


@pytest.fixture
def robot(db_path):
    return db_path[1]
