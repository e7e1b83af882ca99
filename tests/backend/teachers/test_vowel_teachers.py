"""The whole robot's teachers: prompt voices, per-context judges, state."""

from __future__ import annotations

import numpy as np

from babbler.body import Body
from babbler.teachers.vowel_teachers import Stage2Teacher, create_teacher


def test_prompts_come_in_another_voice_that_repeats_like_a_recording():
    assert Stage2Teacher(Body("child"), ("a",)).prompt_voice == "man"
    assert Stage2Teacher(Body("woman"), ("a",)).prompt_voice == "man"
    assert Stage2Teacher(Body("man"), ("a",)).prompt_voice == "child"


def test_each_context_answering_a_vowel_is_compared_with_its_own_answers():
    body = Body("child")
    teacher = create_teacher("stage2", body, ("a",), seed=0)
    target = teacher.targets["a"]
    near, far = body.repair(target + 0.02), body.repair(target + 0.3)
    audio = np.zeros(body.sample_rate, dtype=np.float32)

    def answer(action, context):
        teacher.prompt()
        return teacher.judge(action, audio, context=context)

    assert answer(near, 1).true_label == "good"
    # Context 2's first answer is compared with the rest posture, not with context 1's good answer.
    assert answer(far, 2).true_label == "bad"
    first_far = teacher.judges["a@2"].prev
    assert answer(far, 2).true_label == "none" and teacher.judges["a@2"].prev == first_far
    assert answer(near, 1).true_label != "bad"
    assert set(teacher.judges) == {"a@1", "a@2"}


def test_judges_without_a_context_are_per_vowel_and_state_round_trips():
    body = Body("child")
    teacher = create_teacher("stage1", body, ("a", "i"), seed=3)
    for vowel in ("a", "i"):
        teacher.prompt()
        teacher.judge(teacher.targets[vowel], np.zeros(body.sample_rate, dtype=np.float32))
    clone = create_teacher("stage1", body, ("a", "i"), seed=3)
    clone.load_state_dict(teacher.state_dict())
    assert set(clone.judges) == {"a", "i"} and clone.state_dict()["judges"] == teacher.state_dict()["judges"]


def test_the_listening_teacher_converges_by_ear_not_by_hl_settings():
    body = Body("child")
    teacher = create_teacher("listening", body, ("a",), seed=0)
    target = teacher.targets["a"]
    narrower_lips = target.copy()
    narrower_lips[8] -= 0.1  # al: 10 mm² less lip opening, which the ear barely hears
    teacher.prompt()
    judgement = teacher.judge(narrower_lips, body.utter(narrower_lips, seed=0))
    assert judgement.hl_distance > teacher.start_hl_distance["a"] / 20
    assert judgement.judged_distance <= teacher.start_listening_distance["a"] / 20
    assert judgement.converged
    teacher.prompt()
    rest = teacher.judge(body.rest_action, body.utter(body.rest_action, seed=0))
    assert not rest.converged and rest.judged_distance == teacher.start_listening_distance["a"]
