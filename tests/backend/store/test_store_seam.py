"""The seam: open_store's URLs, files written before it, two stores on one database, durability."""

import shutil

import pytest

from babbler.store import LATEST_VERSION, MIGRATIONS, Migration, SchemaVersionError, StoreError, open_store
from babbler.store.records import RewardTally

_DATA = __import__("pathlib").Path(__file__).parent / "data"


def test_a_file_written_before_the_seam_opens_with_its_rows(tmp_path):
    path = tmp_path / "old.sqlite3"
    shutil.copy(_DATA / "written-before-the-seam.sqlite3", path)
    with open_store(f"sqlite:///{path}") as store:
        assert store.schema_version == LATEST_VERSION
        [robot] = store.list_robots()
        assert (robot.name, robot.voice, robot.config) == ("Ada", "child", {"seed": 3})
        events = list(store.events_after(robot.id, 0))
        assert [type(e).__name__ for e in events] == ["TickRow", "RewardRow"]
        covered = store.latest_checkpoint(robot.id)  # its tick is behind it: the context was dropped
        assert events[0].context.shape == ((0,) if covered and events[0].seq <= covered.seq else (725,))
        assert events[0].action.shape == (10,)
        assert store.reward_tally(robot.id) == RewardTally(good=1)
        assert store.latest_checkpoint(robot.id).brain_tree == {"w": [1, 2, 3]}
        new = store.create_robot("Bob", "default", "man", {})  # and it takes new rows
        assert new == robot.id + 1
        assert store.integrity_check() == "ok"


def test_a_plain_path_is_an_sqlite_file(tmp_path):
    with open_store(tmp_path / "a.sqlite3") as store:
        store.create_robot("Ada", "default", "child", {})
    with open_store(f"sqlite:///{tmp_path / 'a.sqlite3'}") as store:
        assert [r.name for r in store.list_robots()] == ["Ada"]


def test_an_unknown_scheme_is_refused(tmp_path):
    with pytest.raises(ValueError, match="unknown database URL scheme 'mysql'"):
        open_store("mysql://localhost/babbler")


def test_two_stores_on_one_database_see_each_others_commits(store_url):
    with open_store(store_url) as first, open_store(store_url) as second:
        robot = first.create_robot("Ada", "default", "child", {})
        session = second.start_session(robot, "st1", {})
        assert [s.id for s in first.list_sessions(robot)] == [session]


def test_a_live_robot_is_claimed_by_one_store_at_a_time(store_url):
    with open_store(store_url) as first:
        robot = first.create_robot("Ada", "default", "child", {})
        assert first.claim_robot(robot)
        assert not first.claim_robot(robot)  # served already, by this process
        if store_url.startswith("postgresql"):
            with open_store(store_url) as second:
                assert not second.claim_robot(robot)
                first.release_robot(robot)
                assert second.claim_robot(robot)
            assert first.claim_robot(robot)  # the second store closed: its claim went with it
        else:
            first.release_robot(robot)
            assert first.claim_robot(robot)


@pytest.mark.parametrize("durability", ["full", "rewards"])
def test_make_durable_returns_after_commits(store_url, durability):
    with open_store(store_url, durability=durability) as store:
        robot = store.create_robot("Ada", "default", "child", {})
        store.make_durable()
        assert store.get_robot(robot).name == "Ada"


def test_postgresql_migrates_once_and_refuses_a_newer_database(postgres):
    url = postgres.new_database()
    v2 = Migration(2, ("ALTER TABLE robots ADD COLUMN colour TEXT NOT NULL DEFAULT 'grey'",))
    with open_store(url, migrations=MIGRATIONS[:1]) as store:
        robot = store.create_robot("Ada", "default", "child", {})
    with open_store(url, migrations=(*MIGRATIONS[:1], v2)) as store:
        assert store.schema_version == 2
        assert store.get_robot(robot).name == "Ada"
    with pytest.raises(SchemaVersionError, match="schema version 2"):
        open_store(url, migrations=MIGRATIONS[:1])


def test_postgresql_a_failing_migration_changes_nothing(postgres):
    url = postgres.new_database()
    open_store(url, migrations=MIGRATIONS[:1]).close()
    broken = Migration(2, ("CREATE TABLE fine (x INTEGER)", "THIS IS NOT SQL"))
    with pytest.raises(StoreError, match="migration to version 2 failed"):
        open_store(url, migrations=(*MIGRATIONS[:1], broken))
    with open_store(url, migrations=MIGRATIONS[:1]) as store:
        assert store.schema_version == 1
    import psycopg

    with psycopg.connect(url) as connection:
        assert connection.execute("SELECT to_regclass('fine')").fetchone() == (None,)
