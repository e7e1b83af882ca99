"""Brains saved before the request view (state version 1) still load, and keep hearing raw frames; brains born
with another request view (voiced-mean, or the compared voiced-envelope-f3) keep it."""

import numpy as np
import pytest

from babbler.brain.brain import BRAIN_STATE_VERSION, Brain, BrainConfig
from babbler.ear.request import (
    CURRENT_VIEW,
    LEGACY_VIEW,
    MEAN_VIEW,
    WARP_VIEW,
    voiced_envelope,
    voiced_envelope_f3,
    voiced_mean,
)
from babbler.mouth import render_vowel


def _version_one(state: dict) -> dict:
    """A state as version 1 wrote it: no view in the normaliser."""
    normalizer = {key: value for key, value in state["normalizer"].items() if key != "ear_view"}
    return {**state, "version": 1, "normalizer": normalizer}


def test_an_old_brain_loads_with_the_raw_frames_and_a_new_one_keeps_its_view() -> None:
    old = Brain.create(BrainConfig(seed=2, delta=3.5), ear_view=LEGACY_VIEW)
    ear = old.body.hear(render_vowel("a", "man"), 11025)
    old.tick(ear, now=0.0)
    restored = Brain.from_state_dict(_version_one(old.state_dict()))
    assert restored.normalizer.ear_view == LEGACY_VIEW and restored.config.delta == 3.5
    np.testing.assert_array_equal(restored.normalizer.normalize(ear, restored.body.rest_action),
                                  old.normalizer.normalize(ear, old.body.rest_action))
    assert restored.lookup(ear) == old.lookup(ear)
    new = Brain.create(BrainConfig(seed=2))
    state = new.state_dict()
    assert state["version"] == BRAIN_STATE_VERSION == 2 and state["normalizer"]["ear_view"] == CURRENT_VIEW
    assert Brain.from_state_dict(state).normalizer.ear_view == CURRENT_VIEW


def test_the_new_brain_files_the_view_and_logs_the_raw_ear() -> None:
    brain = Brain.create(BrainConfig(seed=1))
    ear = brain.body.hear(render_vowel("i", "man", duration=0.5), 11025)
    result = brain.tick(ear, now=0.0)
    np.testing.assert_array_equal(result.raw_context[:715], ear.astype(np.float32))
    scale = brain.normalizer.scales[0]
    np.testing.assert_allclose(brain.normalizer.normalize(ear, brain.body.rest_action)[:715],
                               (voiced_envelope(ear) - brain.normalizer.ear_center) * scale)


@pytest.mark.parametrize(("view", "read", "delta"), [(MEAN_VIEW, voiced_mean, 5.5),
                                                     (WARP_VIEW, voiced_envelope_f3, 7.0)])
def test_a_brain_born_with_another_view_keeps_it_and_its_delta(view, read, delta) -> None:
    old = Brain.create(BrainConfig(seed=4, delta=delta), ear_view=view)
    ear = old.body.hear(render_vowel("e", "man", duration=0.5), 11025)
    old.tick(ear, now=0.0)
    restored = Brain.from_state_dict(old.state_dict())
    assert restored.normalizer.ear_view == view != CURRENT_VIEW and restored.config.delta == delta
    scale = restored.normalizer.scales[0]
    np.testing.assert_allclose(restored.normalizer.normalize(ear, restored.body.rest_action)[:715],
                               (read(ear) - restored.normalizer.ear_center) * scale)
    assert restored.lookup(ear) == old.lookup(ear)


@pytest.mark.parametrize("bad", [3, True, "2"])
def test_unknown_versions_and_views_are_refused(bad) -> None:
    state = Brain.create(BrainConfig()).state_dict()
    with pytest.raises(ValueError, match="version"):
        Brain.from_state_dict({**state, "version": bad})
    with pytest.raises(ValueError, match="view"):
        Brain.from_state_dict({**state, "normalizer": {**state["normalizer"], "ear_view": "spectrogram"}})
