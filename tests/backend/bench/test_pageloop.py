"""The page bench's listener and its figures, on sounds the robot's mouth renders (no browser)."""

from __future__ import annotations

import numpy as np
from scipy.signal import resample_poly

from babbler.bench.pageloop import LISTEN_RATE, Manner, PageListener, Press, Sound, VowelRun, _to_listen_rate
from babbler.body import Body


def sound(seq: int, audio: np.ndarray) -> Sound:
    return Sound(seq, audio, 0.0, 1000.0, False)


def test_the_listener_hears_the_target_in_its_voice_and_presses_by_comparison() -> None:
    body = Body("man")
    # The target as the page plays it: the WAV decoded at the AudioContext's 44.1 kHz, heard back at 11025 Hz.
    target = _to_listen_rate(resample_poly(body.utter(body.target_action("i"), seed=0), 4, 1).astype(np.float32),
                             44100)
    listener = PageListener("i", sound(0, target), "man", Manner(jnd=0.3, undecided=0.0), np.random.default_rng(0))
    far = listener.judge(sound(1, body.utter(body.target_action("a"), seed=1)))
    near = listener.judge(sound(2, body.utter(body.target_action("i"), seed=2)))
    again = listener.judge(sound(3, body.utter(body.target_action("i"), seed=3)))
    back = listener.judge(sound(4, body.utter(body.target_action("a"), seed=4)))
    assert far.nearest == "a" and far.distance > 3.0
    assert near.nearest == "i" and near.distance < 0.5 and near.learned and not far.learned
    assert [far.label, near.label, again.label, back.label] == ["none", "good", "none", "bad"]
    silent = listener.judge(sound(5, np.zeros(LISTEN_RATE, dtype=np.float32)))
    assert silent.nearest is None and silent.formants is None and silent.distance == 40.0
    assert 0.5 <= listener.hesitation() <= 1.0


def test_a_run_says_when_it_first_came_within_one_bark_and_whether_the_last_minute_held() -> None:
    def press(t: float, distance: float, nearest: str) -> Press:
        return Press(t, distance, nearest, 0.1, "good", None, False, learned=distance <= 1.0 and nearest == "i",
                     heard_id=1, named_id=1, status="applied")

    early = [press(float(t), 3.0, "ae") for t in range(0, 100, 2)]
    held = [press(float(t), 0.6, "i") for t in range(100, 300, 2)]
    run = VowelRun("i", "man", 1, 300.0, (388.0, 2007.0, 2572.0), "default", early + held)
    summary = run.summary()
    assert summary["first_within_s"] == 100.0 and summary["first_within_as_itself_s"] == 100.0
    assert summary["last_minute_within"] == 1.0 and summary["last_minute_as_itself"] == 1.0 and summary["held"]
    slipped = VowelRun("i", "man", 1, 300.0, (388.0, 2007.0, 2572.0), "default",
                       early + held[:50] + [press(float(t), 1.5, "e") for t in range(200, 300, 2)])
    assert slipped.summary()["first_within_s"] == 100.0 and not slipped.summary()["held"]
    assert slipped.summary()["last_minute_heard_as"] == {"e": 30}
