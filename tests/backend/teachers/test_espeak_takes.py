"""Other people's voices (espeak-ng, the synthesizer's man and woman) heard through the microphone."""

import numpy as np
import pytest

from babbler.brain.brain import Brain, BrainConfig
from babbler.ear.request import MEAN_VIEW
from babbler.teachers import espeak
from babbler.teachers.mic_stream import hear_take, stream_takes
from babbler.teachers.takes import SOURCES, Take, active_dbfs, render_take, same_sex

needs_espeak = pytest.mark.skipif(not espeak.available(), reason="espeak-ng is not installed (make install)")


@pytest.fixture(scope="module")
def brain() -> Brain:
    return Brain.create(BrainConfig(seed=3))


def _distance(brain: Brain, take: Take, other: Take, seed: int = 0) -> float:
    rng = np.random.default_rng(seed)
    contexts = [brain.normalizer.normalize(hear_take(render_take(t), t.onset_shift, brain.body.silence_features, rng),
                                           brain.body.rest_action) for t in (take, other)]
    return float(np.linalg.norm(contexts[0] - contexts[1]))


def test_sources_have_a_sex_and_takes_a_level() -> None:
    assert set(SOURCES.values()) == {"male", "female"} and same_sex("man")[0] == "man"
    assert all(SOURCES[s] == "female" for s in same_sex("woman"))
    take = render_take(Take("man", "a", gain_db=-6.0, seconds=0.4))
    assert active_dbfs(take) == pytest.approx(-28.0, abs=0.01)
    with pytest.raises(ValueError):
        render_take(Take("robot", "a"))


def test_a_shifted_higher_louder_take_is_the_same_context_and_another_vowel_is_not(brain) -> None:
    delta = brain.config.delta
    plain = Take("woman", "a", seconds=0.45)
    for variant in (Take("woman", "a", onset_shift=0.15, seconds=0.45), Take("woman", "a", pitch=1.1, seconds=0.5),
                    Take("woman", "a", gain_db=6.0, onset_shift=-0.12, seconds=0.4)):
        assert _distance(brain, plain, variant) < delta
    assert _distance(brain, plain, Take("woman", "i", seconds=0.45)) > 2 * delta


def test_a_held_vowel_streamed_in_voice_mode_is_one_context() -> None:
    brain = Brain.create(BrainConfig(seed=5))
    rng = np.random.default_rng(5)
    hearings = stream_takes(brain, [(render_take(Take("man", "e", held=2.0)), 0.0),
                                    (render_take(Take("man", "e", pitch=0.92, gain_db=-4.0)), 0.1),
                                    (render_take(Take("man", "u")), -0.1)], rng)
    assert len(hearings[0].new_contexts) == 1 and hearings[0].ticks >= 2
    assert hearings[1].context_id == hearings[0].context_id and not hearings[1].new_contexts
    assert hearings[2].context_id not in (None, hearings[0].context_id)


@needs_espeak
def test_espeak_renders_vowels_at_the_ears_rate() -> None:
    audio = espeak.render_espeak_vowel("i", "en+f2")
    assert audio.ndim == 1 and 0.2 < audio.size / 11025 < 1.5 and np.abs(audio).max() > 0.05
    higher = espeak.render_espeak_vowel("i", "en+f2", pitch=1.1)
    assert higher.shape != audio.shape or not np.array_equal(higher, audio)
    held = espeak.hold(espeak.render_espeak_vowel("a", "en+m3", slow=True), 2.0)
    assert held.size / 11025 > 2.0
    with pytest.raises(ValueError):
        espeak.render_espeak_vowel("a", "klingon")


@needs_espeak
def test_espeak_repeats_land_together_and_vowels_apart(brain) -> None:
    delta = brain.config.delta
    for voice in ("en+m3", "en+f2"):
        plain = Take(voice, "a")
        assert _distance(brain, plain, Take(voice, "a", onset_shift=-0.15, pitch=0.9, gain_db=6.0)) < delta
        assert _distance(brain, plain, Take(voice, "i")) > 2 * delta


@needs_espeak
def test_another_speaker_of_the_same_vowel_lands_within_delta_where_the_mean_cepstrum_did_not() -> None:
    """en+f4 is en+f2's phonemes with its formants scaled (espeak-ng's voice variants); en-us says the
    man's /e/ and /ae/ nearly as the synthesizer's Peterson & Barney man does."""
    envelope = Brain.create(BrainConfig(seed=3))
    mean = Brain.create(BrainConfig(seed=3, delta=5.5), ear_view=MEAN_VIEW)
    for first, second, vowel, other in (("en+f2", "en+f4", "e", "i"), ("man", "en-us", "ae", "e")):
        plain, said, different = Take(first, vowel), Take(second, vowel), Take(first, other)
        assert _distance(envelope, plain, said) < envelope.config.delta < _distance(envelope, plain, different)
        assert _distance(mean, plain, said) > mean.config.delta
