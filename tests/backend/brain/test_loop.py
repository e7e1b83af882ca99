"""The one tick loop: the person as a teacher like any other, one resume path, older checkpoints."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from babbler.brain.brain import Brain, BrainConfig
from babbler.brain.session import Checkpointed, NewContext, Pacing, TeachingSession
from babbler.brain.training import TrainingRequest, open_session
from babbler.store import RewardRow, Store, open_store
from babbler.store.brain_file import encode_brain
from babbler.teachers.human import HumanTeacher
from babbler.teachers.microphone import MicrophoneContext

LABELS = ("good", "bad", "none")


def _state(brain: Brain) -> bytes:
    return encode_brain({"brain": brain.state_dict()})


@pytest.fixture(scope="module")
def vowels() -> dict[str, np.ndarray]:
    body = Brain.create(BrainConfig()).body
    return {v: body.render_prompt(v, "man", np.random.default_rng(i), 0.0) for i, v in enumerate(("a", "i"))}


def _human_loop(store: Store, pacing: Pacing, checkpoint_every: int) -> TeachingSession:
    config = BrainConfig(seed=7)
    brain = Brain.create(config)
    robot = store.create_robot("Ada", learner=config.learner, voice=config.voice, config=config.to_dict())
    session = store.start_session(robot, teacher="human", config={"pacing": pacing.mode,
                                                                  "tick_seconds": pacing.tick_seconds})
    teacher = HumanTeacher(brain.body.silence_features, voice_rms=0.01)
    return TeachingSession(brain, teacher, store, robot, session, pacing, checkpoint_every=checkpoint_every)


def _lesson(loop: TeachingSession, vowels: dict[str, np.ndarray], ticks: range, fresh_microphone_at: int = -1
            ) -> list:
    """The page's part, tick by tick: a vowel into the microphone, a click on every utterance.

    ``fresh_microphone_at``: the microphone's stream starts afresh at that tick, as a resumed
    robot's does (the ear's frames follow the stream, so the same vowel sounds a little
    different in another stream).
    """
    out = []
    for i in ticks:
        if i == fresh_microphone_at:
            loop.teacher.microphone = MicrophoneContext(loop.brain.body.silence_features, 0.01)
        loop.teacher.listen(vowels["a" if (i // 6) % 2 == 0 else "i"], 11025)
        tick = loop.step()
        if tick.utterance_id is not None:
            loop.teacher.give(tick.utterance_id, LABELS[i % 3], arrival=tick.time + 0.25)
            loop.clock.wait_until(tick.time + 0.25)
            loop.deliver()
        out.append(tick)
    return out


@pytest.mark.parametrize("mode", ["continuous", "turn-taking"])
def test_a_person_teaches_through_the_port_and_a_crash_resumes_exactly(tmp_path: Path, vowels, mode) -> None:
    pacing = Pacing(mode=mode, tick_seconds=1.0, turn_timeout=3.0)
    with open_store(tmp_path / "straight.sqlite3") as store:
        straight = _human_loop(store, pacing, checkpoint_every=10)
        reference = _lesson(straight, vowels, range(40), fresh_microphone_at=27)
        spoken = [t for t in reference if t.utterance_id is not None]
        assert len(spoken) > 10 and {t.reason for t in reference} >= {"spoke", "new context"}
        applied = [r for t in reference for r in t.rewards] + [
            r for r in store.events_after(1, 0) if isinstance(r, RewardRow)]
        assert applied and store.integrity_check() == "ok"
    with open_store(tmp_path / "crashed.sqlite3") as store:
        crashed = _lesson(_human_loop(store, pacing, checkpoint_every=10), vowels, range(27))
        expected = _state_after(tmp_path, pacing, vowels, 27)
        del crashed  # the process "dies": ticks 20-26 and their rewards are only in the log
    with open_store(tmp_path / "crashed.sqlite3") as store:
        resumed = TeachingSession.resume(store, 1, checkpoint_every=10)
        assert resumed.replayed > 7 and resumed.mismatches == 0
        assert resumed.brain.tick_count == 27 and _state(resumed.brain) == expected
        assert isinstance(resumed.teacher, HumanTeacher) and resumed.pacing == pacing
        for want, got in zip(reference[27:], _lesson(resumed, vowels, range(27, 40)), strict=True):
            assert (got.tick, got.time, got.context_id, got.utterance_id) == (
                want.tick, want.time, want.context_id, want.utterance_id)
            np.testing.assert_array_equal(got.raw_context, want.raw_context)


def _state_after(tmp_path: Path, pacing: Pacing, vowels, ticks: int) -> bytes:
    with open_store(tmp_path / f"reference-{ticks}.sqlite3") as store:
        loop = _human_loop(store, pacing, checkpoint_every=10)
        _lesson(loop, vowels, range(ticks))
        return _state(loop.brain)


def test_the_turn_taking_robot_answers_the_click_at_once(tmp_path: Path, vowels) -> None:
    with open_store(tmp_path / "db.sqlite3") as store:
        loop = _human_loop(store, Pacing(mode="turn-taking", tick_seconds=1.0, turn_timeout=3.0), 0)
        loop.teacher.listen(vowels["a"], 11025)
        while (tick := loop.step()).utterance_id is None:
            pass
        assert loop.awaiting == tick.utterance_id and loop.next_at == tick.time + 3.0
        loop.teacher.give(tick.utterance_id, "good", arrival=tick.time + 0.4)
        loop.clock.wait_until(tick.time + 0.4)
        (outcome,) = loop.deliver()
        assert outcome.status == "applied" and outcome.reward_id is not None
        assert loop.awaiting is None and loop.next_at == tick.time + 0.4


def test_the_loop_emits_ticks_rewards_new_contexts_and_checkpoints(tmp_path: Path) -> None:
    with open_store(tmp_path / "db.sqlite3") as store:
        loop = open_session(TrainingRequest(vowels=("a",), teacher="stage2", seed=2), store)
        loop.checkpoint_every = 5
        events: list = []
        loop.listeners.append(events.append)
        ticks = [loop.step() for _ in range(10)]
        kinds = [type(e).__name__ for e in events]
        assert kinds.count("TickResult") == 10 and kinds.count("Checkpointed") == 2
        assert [e.tick for e in events if isinstance(e, Checkpointed)] == [5, 10]
        assert [e.context_id for e in events if isinstance(e, NewContext)] == [
            t.context_id for t in ticks if t.is_new_context]
        delivered = [r for t in ticks for r in t.rewards]
        assert delivered and [e for e in events if type(e).__name__ == "RewardOutcome"] == delivered
        # A reward's event comes before the tick it was delivered at.
        first = next(t for t in ticks if t.rewards)
        assert events.index(first.rewards[0]) < events.index(first)


def test_a_checkpoint_of_the_older_training_shape_still_resumes_exactly(tmp_path: Path) -> None:
    request = TrainingRequest(vowels=("a", "e"), teacher="stage2", seed=5, error=0.25, delay=0.5)
    with open_store(tmp_path / "straight.sqlite3") as store:
        straight = open_session(request, store)
        reference = [straight.step() for _ in range(45)]
    with open_store(tmp_path / "old.sqlite3") as store:
        loop = open_session(request, store)
        loop.checkpoint_every = 0
        for _ in range(31):
            loop.step()
        assert loop.teacher.state_dict()["scheduled"], "a reward is on its way at the checkpoint"
        store.save_checkpoint(loop.robot_id, loop.brain.tick_count, _training_shape(loop))
        for _ in range(4):
            loop.step()
    with open_store(tmp_path / "old.sqlite3") as store:
        resumed = TeachingSession.resume(store, 1)
        assert resumed.mismatches == 0 and resumed.brain.tick_count == 35
        for want in reference[35:]:
            got = resumed.step()
            assert (got.tick, got.time, got.utterance_id) == (want.tick, want.time, want.utterance_id)
            assert [(r.utterance_id, r.label, r.status) for r in got.rewards] == [
                (r.utterance_id, r.label, r.status) for r in want.rewards]
            if want.action is not None:
                np.testing.assert_array_equal(got.action, want.action)


def _training_shape(loop: TeachingSession) -> dict:
    """The tree ``babbler train`` wrote before the loop was one: scheduled rewards in the session."""
    teacher = loop.teacher.state_dict()
    scheduled, seq = teacher.pop("scheduled"), teacher.pop("reward_seq")
    return {"brain": loop.brain.state_dict(), "teacher": teacher, "session_id": loop.session_id, "session": {
        "now": loop.next_at, "air": loop.air, "air_is_self": loop.air_is_self, "air_cue": loop.air_cue,
        "rewards": scheduled, "reward_seq": seq,
        "utterance_rows": [[u, r] for u, r in loop.utterance_rows.items()]}}


def test_a_checkpoint_of_the_older_live_shape_still_restores_the_brain(tmp_path: Path, vowels) -> None:
    pacing = Pacing(mode="continuous", tick_seconds=0.5)
    with open_store(tmp_path / "db.sqlite3") as store:
        loop = _human_loop(store, pacing, checkpoint_every=0)
        _lesson(loop, vowels, range(12))
        store.save_checkpoint(loop.robot_id, loop.brain.tick_count, {"brain": loop.brain.state_dict(), "live": {
            "clock": loop.latest, "teacher": "human", "teacher_options": {}, "pacing": "continuous",
            "tick_seconds": 0.5, "utterance_rows": [[u, r] for u, r in loop.utterance_rows.items()]}})
        _lesson(loop, vowels, range(12, 20))
        resumed = TeachingSession.resume(store, loop.robot_id)
        assert resumed.mismatches == 0 and _state(resumed.brain) == _state(loop.brain)
        assert dict(resumed.utterance_rows.items()) == dict(loop.utterance_rows.items())
        assert resumed.pacing.tick_seconds == 0.5 and resumed.latest == pytest.approx(loop.latest)
        assert resumed.state_dict()["teacher"]["name"] == "human"
