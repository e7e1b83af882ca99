"""The WebSocket protocol end to end: hello, ticks (state + utterance frames), rewards and their
statuses, undo, pause/resume, pacing, several pages, the classroom demo and the microphone."""

from __future__ import annotations

import time

import numpy as np
import pytest
from fastapi.testclient import TestClient
from scipy.signal import resample_poly
from server_testkit import live_session

from babbler.body import Body
from babbler.brain.babbling import ROBOT_LEARNER
from babbler.server.protocol import KIND_MICROPHONE, encode_audio


def test_hello_welcome_then_states_and_utterance_frames(client: TestClient, robot: int, connect) -> None:
    with connect(robot) as page:
        welcome = page.hello()
        assert welcome["robot_id"] == robot and welcome["name"] == "Ada" and welcome["learner"] == ROBOT_LEARNER
        assert welcome["teacher"] == "human" and welcome["pacing"] == "continuous"
        assert welcome["sample_rate"] == 11025 and welcome["tick_seconds"] == 0.1 and welcome["paused"] is False
        first = page.wait_state()
        assert first["tick"] == 0 and first["is_new_context"] and first["utterance_id"] is None
        utterance = page.wait_utterance()
        kind, uid, rate, raw = page.frames[-1]
        assert (kind, uid, rate) == (0, utterance, 11025) and len(raw) == 16 + 2 * 11025
        state = page.wait_state(lambda s: s["utterance_id"] == utterance)
        assert state["reason"] == "spoke" and len(state["action"]) == 10 and len(state["hl"]) == 10
        assert len(state["formants"]) == 3 and len(state["spectrum_db"]) == 128 and state["contexts"] >= 1
        assert state["target"] is None and state["distance"] is None
        # A few rewarded rounds give the learner distinct actions, and the PCA a plane.
        for _ in range(12):
            page.send(type="reward", utterance_id=utterance, label="bad")
            utterance = page.wait_utterance()
            if page.wait_state(lambda s, u=utterance: s["utterance_id"] == u)["pca"] is not None:
                break
        state = page.texts[-1]
        assert len(state["pca"]) == 2 and all(np.isfinite(state["pca"]))


def test_reward_statuses_applied_duplicate_unknown_late(client: TestClient, robot: int, connect) -> None:
    with connect(robot) as page:
        page.hello()
        utterance = page.wait_utterance()
        page.send(type="reward", utterance_id=utterance, label="good", request_id=1)
        ack = page.wait_type("ack", request_id=1)
        assert ack["status"] == "applied" and ack["utterance_id"] == utterance and ack["context_id"] is not None
        page.send(type="reward", utterance_id=utterance, label="bad", request_id=2)
        assert page.wait_type("ack", request_id=2)["status"] == "duplicate"
        page.send(type="reward", utterance_id=999_999, label="good", request_id=3)
        assert page.wait_type("ack", request_id=3)["status"] == "unknown"
        state = page.wait_state(lambda s: any(r["utterance_id"] == 999_999 for r in s["rewards"]))
        assert [r["status"] for r in state["rewards"][-3:]] == ["applied", "duplicate", "unknown"]
        assert state["reward_balance"] == 1
        # An utterance left without reward: once its window (3 s) has closed, a reward is late.
        silent = page.wait_utterance()
        spoken_at = page.wait_state(lambda s: s["utterance_id"] == silent)["time"]
        page.wait_state(lambda s: s["time"] > spoken_at + 3.5, "a state 3.5 s after the utterance")
        page.send(type="reward", utterance_id=silent, label="good", request_id=4)
        assert page.wait_type("ack", request_id=4)["status"] == "late"
    rewards = client.get(f"/api/robots/{robot}/history").json()["data"]
    assert [row["reward"] for row in rewards if row["reward"]] == ["good"]


def test_undo_marks_the_last_reward_of_this_page(client: TestClient, robot: int, connect) -> None:
    with connect(robot) as page:
        page.hello()
        utterance = page.wait_utterance()
        page.send(type="reward", utterance_id=utterance, label="good")
        page.wait_type("ack", utterance_id=utterance)
        page.send(type="undo", request_id=5)
        undo = page.wait_type("undo_ack", request_id=5)
        assert undo["undone"] is True and undo["utterance_id"] == utterance and undo["learner_affected"] is True
        page.send(type="undo", request_id=6)
        nothing = page.wait_type("undo_ack", request_id=6)
        assert nothing["undone"] is False and nothing["utterance_id"] is None
        state = page.wait_state(lambda s: s["rewards"] and s["rewards"][-1]["status"] != "applied")
        assert [r["status"] for r in state["rewards"]] == ["undone"] and state["reward_balance"] == 0
    history = client.get(f"/api/robots/{robot}/history").json()["data"]
    assert all(row["reward"] is None for row in history)


def test_pause_stops_the_ticks_and_resume_restarts_them(client: TestClient, robot: int, connect) -> None:
    with connect(robot) as page:
        page.hello()
        page.wait_state(lambda s: s["tick"] >= 2)
        page.send(type="control", action="pause")
        assert page.wait_type("status", paused=True)["teacher"] == "human"
        session = live_session(client, robot)
        stopped = session.brain.tick_count
        page.send(type="control", action="pause")  # a round trip through the session while paused
        assert page.wait_type("status")["message"] == "already paused"
        assert session.brain.tick_count == stopped
        page.send(type="control", action="resume")
        page.wait_type("status", paused=False)
        assert page.wait_state(lambda s: s["tick"] >= stopped)["tick"] >= stopped


def test_turn_taking_reward_starts_the_next_utterance(client: TestClient, robot: int, connect) -> None:
    with connect(robot) as page:
        page.hello()
        page.send(type="pacing", mode="turn-taking", tick_seconds=0.5)
        status = page.wait_type("status", pacing="turn-taking")
        assert status["tick_seconds"] == 0.5
        utterance = page.wait_utterance()
        for label in ("good", "none", "bad"):
            page.send(type="reward", utterance_id=utterance, label=label)
            following = page.wait_utterance()
            assert following == utterance + 1
            utterance = following
        assert len(live_session(client, robot).latencies) == 3  # the server measured each reward -> utterance


def test_turn_taking_a_late_reward_is_recorded_not_learned_and_ends_the_wait(client: TestClient, robot: int,
                                                                           connect) -> None:
    with connect(robot) as page:
        welcome = page.hello()
        page.send(type="pacing", mode="turn-taking", tick_seconds=0.1, turn_timeout=30)
        page.wait_type("status", pacing="turn-taking")
        waiting = page.wait_utterance()
        spoken_at = page.wait_state(lambda s: s["utterance_id"] == waiting)["time"]
        session = live_session(client, robot)
        while session.clock.now() - session.opened_at < spoken_at + welcome["reward_window"] + 0.3:
            assert session.loop.awaiting == waiting, "the robot waits for the reward, past its reward window"
            time.sleep(0.1)
        page.send(type="reward", utterance_id=waiting, label="good", request_id=9)
        assert page.wait_type("ack", request_id=9)["status"] == "late"
        assert page.wait_utterance() == waiting + 1  # the teacher answered: the robot takes its turn
    rows = client.get(f"/api/robots/{robot}/history").json()["data"]
    assert all(row["reward"] is None for row in rows)  # nothing learned: the history holds applied rewards only


def test_two_pages_see_the_same_robot(client: TestClient, robot: int, connect) -> None:
    with connect(robot) as laptop, connect(robot) as projector:
        laptop.hello()
        projector.hello()
        utterance = laptop.wait_utterance()
        assert projector.wait_utterance() == utterance
        laptop.send(type="reward", utterance_id=utterance, label="good")
        laptop.wait_type("ack", utterance_id=utterance)
        seen = projector.wait_state(lambda s: any(r["utterance_id"] == utterance for r in s["rewards"]))
        assert seen["reward_balance"] == 1
        ticks_laptop = {s["tick"] for s in laptop.texts if s["type"] == "state"}
        projector.wait_state(lambda s: s["tick"] >= max(ticks_laptop))
        ticks_projector = {s["tick"] for s in projector.texts if s["type"] == "state"}
        assert ticks_laptop <= ticks_projector | set(range(min(ticks_projector)))


def test_stage2_demo_prompts_judges_and_refuses_page_rewards(client: TestClient, robot: int, connect) -> None:
    with connect(robot) as page:
        page.hello()
        page.send(type="teacher", mode="stage2", vowels=["a", "i"])
        assert page.wait_type("status", teacher="stage2")["paused"] is False
        prompt = page.wait(lambda m: isinstance(m, tuple) and m[0] == 1, "prompt frame")
        assert prompt[2] == 11025 and len(prompt[3]) == 16 + 2 * 11025
        answer = page.wait_state(lambda s: s["distance"] is not None)
        assert answer["target"] in ("a", "i") and answer["reason"] == "spoke"
        assert answer["target_pca"] is None or len(answer["target_pca"]) == 2
        page.send(type="reward", utterance_id=answer["utterance_id"], label="good")
        refused = page.wait_type("error")
        assert refused["code"] == "refused" and "stage2" in refused["message"]
        judged = page.wait_state(lambda s: any(r["utterance_id"] == answer["utterance_id"] for r in s["rewards"]))
        assert judged["rewards"][-1]["status"] == "applied"
        own = page.wait_state(lambda s: s["reason"] == "own voice")
        assert own["context_id"] is None
    sessions = client.get(f"/api/robots/{robot}/sessions").json()
    assert [s["teacher"] for s in sessions] == ["human", "stage2"]
    assert {row["teacher"] for row in client.get(f"/api/robots/{robot}/history").json()["data"]} == {"human", "stage2"}


def test_stage2_demo_gets_closer_to_the_vowel(client: TestClient, robot: int, connect) -> None:
    with connect(robot) as page:
        page.hello()
        page.send(type="teacher", mode="stage2", vowels=["a"])
        page.wait_type("status", teacher="stage2")
        judged = [page.wait_state(lambda s: s["distance"] is not None) for _ in range(39)]
        distances = [s["distance"] for s in judged]
        estimates = [s["estimate_distance"] for s in judged]
        # The utterances straddle the target (a bisection learner's cut moves cross it, half of them
        # away); what the learner would say now, its estimate, is what must close in.
        assert all(e is not None for e in estimates), estimates
        print("utterances", np.round(distances, 2), "estimates", np.round(estimates, 2))
        assert estimates[-1] < estimates[0] / 2, (distances, estimates)


def test_microphone_at_48_khz_becomes_the_context(client: TestClient, robot: int, connect) -> None:
    vowel = Body("child").render_prompt("a", "man", np.random.default_rng(0), 0.0)
    at_48k = resample_poly(vowel.astype(np.float64), 640, 147)
    with connect(robot) as page:
        page.hello()
        page.wait_state(lambda s: s["tick"] >= 8)
        for start in range(0, at_48k.size, 4800):
            page.ws.send_bytes(encode_audio(KIND_MICROPHONE, 0, 48000, at_48k[start : start + 4800]))
        session = live_session(client, robot)
        page.wait_state(lambda s: session.mic.has_voice, "the voice to be heard")
        tick = page.wait_state()["tick"]
        page.wait_state(lambda s: s["tick"] >= tick + 3)
        # The log tells which ticks heard the vowel and which heard silence.
        rows = list(client.app.state.store.ticks_after(robot, -1))
        silence = Body("child").silence_features.astype(np.float32)
        vowel_rows = [r for r in rows if not np.array_equal(r.context[:715], silence)]
        silent_ids = {r.context_id for r in rows if np.array_equal(r.context[:715], silence)}
        assert vowel_rows and vowel_rows[0].is_new_context
        assert silent_ids and vowel_rows[0].context_id not in silent_ids
        vowel_ids = {r.context_id for r in vowel_rows}
        answer = page.wait_state(lambda s: s["context_id"] in vowel_ids and s["utterance_id"])
        assert answer["reason"] == "spoke"


def test_switching_to_turn_taking_keeps_waiting_for_the_pending_reward(client: TestClient, robot: int,
                                                                      connect) -> None:
    with connect(robot) as page:
        page.hello()
        pending = page.wait_utterance()
        page.send(type="pacing", mode="turn-taking", tick_seconds=0.1)
        page.wait_type("status", pacing="turn-taking")
        session = live_session(client, robot)
        assert session._awaiting == pending or session.brain.next_utterance_id - 1 != pending
        page.send(type="reward", utterance_id=pending, label="good")
        assert page.wait_type("ack", utterance_id=pending)["status"] == "applied"
        assert page.wait_utterance() == pending + 1


def test_the_same_teacher_again_is_the_same_session(client: TestClient, robot: int, connect) -> None:
    with connect(robot) as page:
        page.hello()
        for _ in range(5):  # a page that repeats its teacher message (or a person clicking the same one)
            page.send(type="teacher", mode="human")
            page.wait_type("status", teacher="human")
        for _ in range(3):
            page.send(type="teacher", mode="stage2", vowels=["a", "i"])
            page.wait_type("status", teacher="stage2")
        page.send(type="teacher", mode="stage2", vowels=["a"])  # other options: another session
        page.wait_type("status", teacher="stage2")
    sessions = client.get(f"/api/robots/{robot}/sessions").json()
    assert [s["teacher"] for s in sessions] == ["human", "stage2", "stage2"]
