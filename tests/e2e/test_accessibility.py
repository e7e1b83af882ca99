"""axe-core on every screen, and the whole teaching loop by keyboard alone.

Screens: the first visit (laptop and phone), the teaching screen while a robot babbles (with the
gallery open and the synthetic teacher's settings shown), the host page asking for its token, and
the host page with its robots. Zero violations of impact serious or critical are allowed.
"""

from __future__ import annotations

import pytest
from axe import serious_violations
from pagewait import wait_js
from playwright.sync_api import Browser, Page, expect

from conftest import REPO_ROOT

SCREENSHOTS = REPO_ROOT / "docs" / "screenshots"

PROBE = "window.babblerProbe.teaching"


def focus(page: Page, testid: str, presses: int = 80) -> None:
    """Tab until the element with ``data-testid=testid`` has the focus."""
    for _ in range(presses):
        if page.evaluate("document.activeElement?.dataset?.testid") == testid:
            return
        page.keyboard.press("Tab")
    pytest.fail(f"Tab never reached {testid}")


@pytest.mark.parametrize("width, height", [(1366, 768), (390, 844)])
def test_the_first_screen_has_no_serious_violations(browser: Browser, server, width: int, height: int) -> None:
    context = browser.new_context(base_url=server.url, viewport={"width": width, "height": height})
    page = context.new_page()
    try:
        page.goto("/")
        expect(page.get_by_test_id("start")).to_be_enabled()
        assert serious_violations(page) == []
    finally:
        context.close()


def test_the_teaching_loop_by_keyboard_alone_and_axe_while_it_runs(page: Page, watch, api) -> None:
    robot = api.create_robot("Keys")
    page.goto(f"/?probe&robot={robot['id']}")
    expect(page.locator(".robot-name")).to_have_text("Keys")
    # Start by keyboard: Tab to it, Enter.
    focus(page, "start")
    page.keyboard.press("Enter")
    expect(page.get_by_test_id("conn-state")).to_have_text("connected", timeout=30_000)
    wait_js(page, f"{PROBE}.plays.some(p => p.kind === 0 && p.endedAt !== null)", timeout=15_000)
    # Say which vowel is taught, hear it, reward, replay, undo: all by keys.
    focus(page, "teaching-vowel")
    page.keyboard.press("ArrowDown")  # the first core vowel
    expect(page.get_by_test_id("teaching-vowel")).not_to_have_value("")
    focus(page, "hear-target")
    page.keyboard.press("Enter")
    wait_js(page, f"{PROBE}.plays.some(p => p.kind === -2 && p.endedAt !== null)", timeout=10_000)
    page.keyboard.press("Escape")
    page.evaluate("document.activeElement.blur()")
    page.keyboard.press("r")  # replay the last utterance: the next reward names it
    wait_js(page, f"{PROBE}.plays.some(p => p.kind === 0 && p.utteranceId > 0 && p.startedAt !== null)")
    page.keyboard.press("g")
    wait_js(page, f"{PROBE}.acks.length >= 1", timeout=10_000)
    expect(page.get_by_test_id("reward-feedback")).to_contain_text("✓ applied")
    page.keyboard.press("u")
    wait_js(page, f"{PROBE}.undoAcks.length >= 1", timeout=10_000)
    expect(page.get_by_test_id("reward-feedback")).to_contain_text("↶ undone")
    page.keyboard.press("p")
    expect(page.get_by_test_id("paused")).to_have_text("paused")
    page.keyboard.press("p")
    # The heard vowel is shown for what played.
    expect(page.get_by_test_id("heard")).to_contain_text("Bark")
    page.set_viewport_size({"width": 1366, "height": 768})
    page.evaluate("window.scrollTo(0, 0)")
    page.wait_for_timeout(400)
    page.screenshot(path=str(SCREENSHOTS / "teaching-keyboard.png"))
    page.set_viewport_size({"width": 1920, "height": 1080})
    # axe on the running screen, with the gallery and the synthetic teacher's settings open.
    page.get_by_test_id("load-gallery").click()
    expect(page.get_by_test_id("gallery")).to_be_visible()
    page.get_by_test_id("teacher-mode").select_option("stage2")
    assert serious_violations(page) == []
    watch.assert_clean()


def test_the_host_pages_have_no_serious_violations(browser: Browser, strict_server) -> None:
    context = browser.new_context(viewport={"width": 1920, "height": 1080})
    page = context.new_page()
    try:
        page.goto(f"{strict_server.url}/?view=host")
        expect(page.get_by_role("heading", level=1)).to_contain_text("host view")
        page.wait_for_timeout(500)
        assert serious_violations(page) == []  # the token form
        created = page.request.post(f"{strict_server.url}/api/robots", data={"name": "Axe", "voice": "man"},
                                    headers={"Authorization": f"Bearer {strict_server.host_token}"})
        assert created.status == 201, created.text()  # a classroom server lets the host create robots
        page.goto(f"{strict_server.url}/?view=host&token={strict_server.host_token}")
        expect(page.get_by_test_id("host-grid")).to_be_visible(timeout=15_000)
        assert serious_violations(page) == []
    finally:
        context.close()
