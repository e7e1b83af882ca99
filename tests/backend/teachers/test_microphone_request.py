"""The microphone counts an utterance once it is long enough, or once it has ended."""

import numpy as np

from babbler.body import Body
from babbler.mouth import render_vowel
from babbler.teachers.microphone import MIN_VOICED_SECONDS, MicrophoneContext

BLOCK = 1024


def _push(mic: MicrophoneContext, audio: np.ndarray) -> None:
    for start in range(0, audio.size, BLOCK):
        mic.push(audio[start : start + BLOCK], 11025)


def test_the_first_instants_of_a_vowel_do_not_replace_the_last_one() -> None:
    body = Body("child")
    mic = MicrophoneContext(body.silence_features, voice_rms=0.01)
    a = render_vowel("a", "man", duration=0.6).astype(np.float64) * 3
    i = render_vowel("i", "man", duration=0.6).astype(np.float64) * 3
    _push(mic, a)
    heard_a = mic.ear()
    _push(mic, np.zeros(4 * BLOCK))
    _push(mic, i[:BLOCK])  # one block of /i/: shorter than MIN_VOICED_SECONDS
    assert BLOCK / 11025 < MIN_VOICED_SECONDS
    np.testing.assert_array_equal(mic.ear(), heard_a)
    _push(mic, i[BLOCK:])  # the rest of it: now /i/ counts
    heard_i = mic.ear()
    assert not np.array_equal(heard_i, heard_a)
    _push(mic, np.zeros(2 * BLOCK))
    np.testing.assert_array_equal(mic.ear(), heard_i)


def test_a_short_utterance_counts_when_it_ends() -> None:
    body = Body("child")
    mic = MicrophoneContext(body.silence_features, voice_rms=0.01)
    blip = render_vowel("u", "man", duration=0.09).astype(np.float64) * 3
    _push(mic, np.zeros(BLOCK))
    mic.push(blip[:BLOCK], 11025)
    assert mic.has_voice
    np.testing.assert_array_equal(mic.ear(), body.silence_features)  # still under way: not yet
    mic.push(np.zeros(BLOCK), 11025)
    assert not np.array_equal(mic.ear(), body.silence_features)  # it ended: heard
