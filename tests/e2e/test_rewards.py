"""Rewards go to what the teacher heard: turn-taking really waits (with a countdown), Replay names
the utterance replayed, and a reward during a gallery clip is refused with a message."""

from __future__ import annotations

import time

from pagewait import wait_js
from playwright.sync_api import Page, expect

PROBE = "window.babblerProbe.teaching"


def newest_utterance(page: Page) -> int:
    return page.evaluate(f"Math.max(0, ...{PROBE}.plays.filter(p => p.kind === 0 && p.startedAt !== null).map(p => p.utteranceId))")


def test_turn_taking_waits_replay_and_gallery(page: Page, watch, api) -> None:
    robot = api.create_robot(f"Turns {time.time_ns()}")
    page.goto(f"/?probe&robot={robot['id']}")
    page.get_by_test_id("start").click()
    expect(page.get_by_test_id("conn-state")).to_have_text("connected", timeout=30_000)
    page.get_by_test_id("pacing-mode").select_option("turn-taking")
    page.get_by_test_id("tick-seconds").fill("0.5")
    page.get_by_test_id("turn-timeout").fill("30")
    page.get_by_test_id("apply-pacing").click()
    expect(page.get_by_test_id("pacing")).to_have_text("turn-taking, 0.5 s")
    wait_js(page, f"{PROBE}.plays.some(p => p.kind === 0 && p.endedAt !== null)", timeout=15_000)
    page.wait_for_timeout(1500)  # a tick in flight at the switch may still speak once
    waiting = newest_utterance(page)
    expect(page.get_by_test_id("countdown")).to_contain_text("The robot waits for your reward")
    page.wait_for_timeout(5000)
    assert newest_utterance(page) == waiting, "no new utterance while the robot waits for the reward"
    # Past the brain's reward window (3 s) the countdown says that a reward would only be recorded.
    expect(page.get_by_test_id("countdown")).to_contain_text(
        f"Too late for the robot to learn from utterance #{waiting} (it learns from a reward within 3 s)")

    # Replay: the same utterance again; the reward names it, and the robot then takes its turn.
    page.get_by_test_id("replay").click()
    wait_js(page, f"{PROBE}.plays.filter(p => p.kind === 0 && p.utteranceId === {waiting}).length >= 2")
    page.wait_for_timeout(300)
    page.get_by_test_id("reward-good").click()
    # Past the brain's reward window (3 s) the reward is recorded, not learned ("late"), and says so;
    # it still ends the robot's wait.
    wait_js(page, f"{PROBE}.acks.some(a => a.utterance_id === {waiting})", timeout=10_000)
    assert page.evaluate(f"{PROBE}.acks.find(a => a.utterance_id === {waiting}).status") == "late"
    expect(page.get_by_test_id("reward-feedback")).to_contain_text("too late: recorded, not learned")
    wait_js(page, f"{PROBE}.plays.some(p => p.kind === 0 && p.utteranceId > {waiting} && p.startedAt !== null)",
            timeout=10_000)

    # A reward during a gallery clip is refused, with a message.
    page.get_by_test_id("load-gallery").click()
    page.get_by_test_id("gallery").get_by_role("button").first.click()
    wait_js(page, f"{PROBE}.plays.some(p => p.kind === -1 && p.startedAt !== null && p.endedAt === null)",
            timeout=10_000, interval=0.01)
    acks = len(page.evaluate(f"{PROBE}.acks"))
    page.keyboard.press("b")
    expect(page.get_by_test_id("announcer")).to_contain_text("not sent: you are hearing context")
    assert page.evaluate(f"{PROBE}.clicks.at(-1).outcome") == "gallery"
    page.wait_for_timeout(500)
    assert len(page.evaluate(f"{PROBE}.acks")) == acks
    watch.assert_clean()
