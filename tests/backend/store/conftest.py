"""Fixtures for the store tests: a fresh database, a robot with a running session, tick records."""

import numpy as np
import pytest
from sqlalchemy import create_engine, text

from babbler.mouth.hl_space import CONTROLS
from babbler.store import TickRecord, open_store



@pytest.fixture
def store(store_url):
    """An empty store, once on SQLite and once on PostgreSQL (``store_url`` is parametrised)."""
    # "rewards" keeps the suite fast; the crash test and the schema tests run the default ("full").
    with open_store(store_url, durability="rewards") as opened:
        yield opened


@pytest.fixture
def sql(store_url):
    """``sql(query, **params)`` -> the rows (tuples) of ``query`` run on the test's database, committed.

    A connection of the test's own, beside the store's, to look at (or damage) what the store wrote.
    """
    engine = create_engine(store_url.replace("postgresql://", "postgresql+psycopg://", 1))

    def run(query, **params):
        with engine.begin() as connection:
            result = connection.execute(text(query), params)
            return [tuple(row) for row in result] if result.returns_rows else []

    yield run
    engine.dispose()


@pytest.fixture
def robot(store):
    return store.create_robot("Ada", "default", "child", {"seed": 3, "delta": 7.0})


@pytest.fixture
def session(store, robot):
    return store.start_session(robot, "st1", {"vowel": "a"}, started_at=100.0)


@pytest.fixture
def make_tick(robot, session):
    """``make_tick(tick, silent=False, **fields)`` -> a valid :class:`TickRecord` with seeded random arrays."""

    def make(tick, silent=False, **fields):
        rng = np.random.default_rng(tick)
        action = None if silent else rng.random(10)
        values = dict(
            session_id=session,
            robot_id=robot,
            tick=tick,
            context_id=tick % 5,
            is_new_context=tick % 5 == 0,
            context=rng.standard_normal(725).astype(np.float32),
            action=action,
            # the mouth's HL values of the action: what the loop logs, and what a row read back computes
            hl=None if silent else {c.name: c.low + float(a) * c.span for c, a in zip(CONTROLS, action)},
            teacher="st1",
            target=None if silent else "a",
            distance=None if silent else float(rng.random()),
            created_at=100.0 + tick,
        )
        values.update(fields)
        return TickRecord(**values)

    return make
