"""Every teacher behind the one port: the person's queue and microphone, the synthetic teachers' schedule."""

from __future__ import annotations

import numpy as np
import pytest

from babbler.body import Body
from babbler.teachers.human import PAGE_SOURCE, HumanTeacher
from babbler.teachers.port import Reward, RobotTeacher, SchedulesRewards, Utterance
from babbler.teachers.robot import ROBOT_TEACHERS, build_teacher
from babbler.teachers.vowel_teachers import TEACHERS


@pytest.fixture(scope="module")
def body() -> Body:
    return Body("child")


def test_every_registered_teacher_is_a_robot_teacher(body: Body) -> None:
    assert set(ROBOT_TEACHERS) == {"human", *TEACHERS}
    for name in ROBOT_TEACHERS:
        teacher = build_teacher(name, body, {"vowels": ["a"], "seed": 1})
        assert isinstance(teacher, RobotTeacher) and teacher.name == name
        assert isinstance(teacher, SchedulesRewards) == (name != "human")
    with pytest.raises(ValueError, match="unknown teacher"):
        build_teacher("robot", body, {})
    with pytest.raises(ValueError, match="vowels"):
        build_teacher("stage2", body, {})


def test_the_human_queue_hands_each_reward_once_in_arrival_order(body: Body) -> None:
    teacher = HumanTeacher(body.silence_features, voice_rms=0.01)
    teacher.give(2, "bad", arrival=5.0)
    teacher.give(1, "good", arrival=3.0)
    teacher.give(3, "none", arrival=9.0)
    assert teacher.rewards(2.9) == []
    assert teacher.rewards(5.0) == [Reward(1, "good", 3.0, PAGE_SOURCE), Reward(2, "bad", 5.0, PAGE_SOURCE)]
    assert teacher.rewards(5.0) == [] and teacher.waiting == 1
    assert teacher.rewards(100.0) == [Reward(3, "none", 9.0, PAGE_SOURCE)]
    with pytest.raises(ValueError):
        teacher.give(4, "great", arrival=10.0)
    with pytest.raises(TypeError):
        teacher.give("4", "good", arrival=10.0)
    assert teacher.waiting == 0 and teacher.state_dict() == {}


def test_the_human_prompt_is_the_microphone_when_it_is_heard(body: Body) -> None:
    teacher = HumanTeacher(body.silence_features, voice_rms=0.01)
    prompt = teacher.prompt(0.0)
    assert prompt.audio is None
    np.testing.assert_array_equal(prompt.cue, body.silence_features)
    vowel = body.render_prompt("a", "man", np.random.default_rng(0), 0.0)
    assert teacher.listen(vowel, body.sample_rate)
    # The prompt of the second that has passed reads what the microphone holds at its end.
    heard = prompt.cue
    assert heard.shape == (715,) and not np.allclose(heard, body.silence_features)
    teacher.hear(Utterance(7, body.rest_action))
    assert teacher.last_heard == 7


def test_a_synthetic_teacher_schedules_its_label_after_the_utterance(body: Body) -> None:
    teacher = build_teacher("stage2", body, {"vowels": ["a"], "seed": 3, "delay": 0.5})
    teacher.prompt(0.0)
    action = body.rest_action
    judgement = teacher.hear(Utterance(1, action, body.utter(action, seed=1), body.sample_rate, 4, time=10.0))
    assert judgement.vowel == "a" and judgement.label is not None
    due = 10.0 + body.utterance_seconds + 0.5
    assert teacher.reward_due(1) == due and teacher.reward_due(2) is None
    clone = build_teacher("stage2", body, {"vowels": ["a"], "seed": 3, "delay": 0.5})
    clone.load_state_dict(teacher.state_dict())
    assert teacher.rewards(due - 0.01) == [] and clone.reward_due(1) == due
    assert teacher.rewards(due) == clone.rewards(due) == [Reward(1, judgement.label, due, "stage2")]
    assert teacher.reward_due(1) is None
    with pytest.raises(ValueError, match="audio"):
        teacher.hear(Utterance(2, action))
