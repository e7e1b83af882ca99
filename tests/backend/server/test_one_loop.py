"""The server runs no robot of its own: a live robot's ticks are the headless loop's for the same inputs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from fastapi.testclient import TestClient
from server_testkit import Page, brain_bytes, live_session, make_settings

from babbler.brain.brain import Brain, BrainConfig
from babbler.brain.session import Pacing, TeachingSession
from babbler.server.app import create_app
from babbler.store import RewardRow, TickRow, open_store
from babbler.store.records import as_logged
from babbler.teachers.robot import build_teacher


def test_a_live_synthetic_lesson_is_the_headless_loop_at_the_same_times(tmp_path: Path) -> None:
    settings = make_settings(tmp_path, teacher="stage2", checkpoint_every=1000)
    with TestClient(create_app(settings)) as client:
        robot = client.post("/api/robots", json={"name": "Ada", "seed": 6}).json()["id"]
        with client.websocket_connect(f"/ws/robots/{robot}") as ws:
            page = Page(ws)
            assert page.hello()["teacher"] == "stage2"
            page.wait_state(lambda s: s["tick"] >= 24 and len(s["rewards"]) >= 3, "24 ticks and some rewards")
            page.send(type="control", action="pause")
            page.wait_type("status", paused=True)
            live_brain = brain_bytes(live_session(client, robot).brain)
        store = client.app.state.store
        record = store.list_sessions(robot)[-1]
        events = list(store.events_after(robot, 0))
        config = BrainConfig.from_dict(store.get_robot(robot).config)
    ticks = [e for e in events if isinstance(e, TickRow)]
    rewards = [e for e in events if isinstance(e, RewardRow)]
    assert record.teacher == "stage2" and {t.session_id for t in ticks} == {record.id} and rewards

    # The same brain and teacher, on a virtual clock, stepped at the times the live robot ticked.
    with open_store(tmp_path / "headless.sqlite3") as headless:
        brain = Brain.create(config)
        twin = headless.create_robot("Ada", learner=config.learner, voice=config.voice, config=config.to_dict())
        session = headless.start_session(twin, teacher="stage2", config=record.config)
        loop = TeachingSession(brain, build_teacher("stage2", brain.body, record.config), headless, twin, session,
                               Pacing(tick_seconds=settings.tick_seconds), checkpoint_every=0)
        delivered = []
        for row in ticks:
            loop.next_at = row.created_at
            tick = loop.step()
            delivered += tick.rewards
            assert (tick.tick, tick.context_id, tick.reason == "spoke") == (
                row.tick, row.context_id, row.action is not None)
            np.testing.assert_array_equal(tick.raw_context, row.context)
            if row.action is not None:
                np.testing.assert_array_equal(as_logged(tick.action), row.action)
                assert (tick.judgement.vowel, round(tick.judgement.hl_distance, 9)) == (
                    row.target, round(row.distance, 9))
        assert [(r.label, r.arrival, r.status == "applied") for r in delivered] == [
            (r.label, r.received_at, r.applied) for r in rewards]
        assert brain_bytes(loop.brain) == live_brain
