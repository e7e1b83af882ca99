"""Fixtures shared by the backend tests: one throwaway PostgreSQL server per test session."""

import pytest

from babbler.store.scratch_postgres import PostgresServer


@pytest.fixture(scope="session")
def postgres():
    """A running PostgreSQL server (started on first use, stopped at the end of the session)."""
    server = PostgresServer().start()
    yield server
    server.stop()


@pytest.fixture(params=["sqlite", "postgresql"])
def store_url(request, tmp_path):
    """The URL of a new, empty database: an SQLite file, then a PostgreSQL database."""
    if request.param == "sqlite":
        return f"sqlite:///{tmp_path / 'data' / 'babbler.sqlite3'}"
    return request.getfixturevalue("postgres").new_database()


@pytest.fixture(autouse=True)
def _no_babbler_variables(monkeypatch):
    """Server settings read ``BABBLER_*`` variables whenever they are made: the tests' come from the
    tests alone, not from the shell that runs them."""
    import os

    for name in [name for name in os.environ if name.upper().startswith("BABBLER_")]:
        monkeypatch.delenv(name)
