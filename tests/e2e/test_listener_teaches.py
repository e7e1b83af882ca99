"""The whole loop, as a person: the perceptual listener teaches /i/ through the page (``babbler bench page``'s
harness, :mod:`babbler.bench.pageloop`), at a fast pacing and for at most a minute.

It hears the PCM the page played (captured at its AudioBufferSourceNodes), presses the page's Good /
None / Bad buttons a moment after each sound ends, and stops once an utterance it heard was learned as /i/
(within 1 Bark and heard as /i/, babbler.perceived_vowel) and the page's own progress tile showed it within 1 Bark.
"""

from __future__ import annotations

import numpy as np
from playwright.sync_api import Page

from babbler.bench.pageloop import Manner, PagePacing, Press, teach_vowel
from babbler.perceived_vowel import LEARNED_BARK

SECONDS = 60.0
# Turn-taking: the robot speaks as soon as the press has landed; a quicker person than the bench's.
PACING = PagePacing("turn-taking", 0.1)
MANNER = Manner(hesitation=(0.1, 0.3))


def reached(press: Press) -> bool:
    return press.learned and press.page_bark is not None and press.page_bark <= LEARNED_BARK


def test_the_listener_teaches_i_through_the_page(page: Page, watch, shot) -> None:
    run = teach_vowel(page, "i", SECONDS, MANNER, np.random.default_rng(1), PACING, until=reached)
    summary = run.summary()
    print(f"\n/i/ through the page ({run.pacing}): {summary['utterances']} utterances in {run.seconds:.0f} s, "
          f"first within 1 Bark at {summary['first_within_s']} s, best {summary['best_bark']} Bark, "
          f"heard as {summary['last_minute_heard_as']}, presses {summary['presses']}, acks {summary['acks']}")
    print(" ".join(f"{p.distance:.1f}/{p.page_bark}" for p in run.presses))
    shot("listener-teaches-i")
    # Every press named the utterance the listener had just heard, and the server learned from it.
    pressed = [p for p in run.presses if p.label != "unpressed"]
    assert all(p.named_id == p.heard_id is not None for p in pressed), [(p.heard_id, p.named_id) for p in pressed]
    assert all(p.status == "applied" for p in pressed[:-1]), summary["acks"]
    assert summary["first_within_s"] is not None, f"no utterance learned as /i/ in {SECONDS:.0f} s: {summary}"
    assert any(reached(p) for p in run.presses), "the page's progress tile showed an utterance within 1 Bark"
    assert run.strip["best"] is not None and run.strip["best"] <= LEARNED_BARK, run.strip
    watch.assert_clean()
