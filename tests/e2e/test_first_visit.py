"""A first visit, as a new user: one primary action above the fold, one click to the first babble.

At 1366 x 768 (a laptop) and 390 x 844 (a phone): Start teaching is on the first screen, the
page is no wider than the screen (every control reachable), and one click creates a robot with
a friendly unique name and plays its first utterance within 3 s.
"""

from __future__ import annotations

import pytest
from pagewait import wait_js
from playwright.sync_api import Browser, expect

from conftest import REPO_ROOT

SCREENSHOTS = REPO_ROOT / "docs" / "screenshots"
PROBE = "window.babblerProbe.teaching"


def overflow(page) -> list[str]:
    """The controls that stick out of the viewport on the right (and the page's extra width)."""
    return page.evaluate("""(() => {
        const w = document.documentElement.clientWidth, out = [];
        if (document.documentElement.scrollWidth > w) out.push(`page ${document.documentElement.scrollWidth} > ${w}`);
        for (const el of document.querySelectorAll('button, a, input, select')) {
            const r = el.getBoundingClientRect();
            if (r.width > 0 && r.right > w + 0.5) out.push(`${el.dataset.testid || el.textContent.trim().slice(0, 30)}: ${r.right}`);
        }
        return out; })()""")


@pytest.mark.parametrize("width, height, name", [(1366, 768, "laptop"), (390, 844, "phone")])
def test_first_visit_one_click_to_the_first_babble(browser: Browser, server, width: int, height: int,
                                                   name: str) -> None:
    context = browser.new_context(base_url=server.url, viewport={"width": width, "height": height},
                                  is_mobile=name == "phone", has_touch=name == "phone")
    page = context.new_page()
    try:
        page.goto("/?probe")
        start = page.get_by_test_id("start")
        expect(start).to_have_text("Start teaching")
        expect(start).to_be_enabled()
        box = start.bounding_box()
        assert box is not None and box["y"] + box["height"] <= height, f"Start is below the fold: {box}"
        assert overflow(page) == []
        page.screenshot(path=str(SCREENSHOTS / f"first-visit-{name}.png"))

        clicked = page.evaluate("performance.now()")
        start.click()
        wait_js(page, f"{PROBE}.plays.some(p => p.kind === 0 && p.startedAt !== null)", timeout=10_000)
        first = page.evaluate(f"{PROBE}.plays.find(p => p.kind === 0 && p.startedAt !== null).startedAt")
        print(f"\nfirst visit ({width}x{height}): click → first babble {first - clicked:.0f} ms")
        assert first - clicked < 3000
        robot = page.evaluate(f"{PROBE}.welcome")
        assert len(robot["name"].split()) == 2, robot  # a friendly name, e.g. "Sunny Otter"
        expect(page.locator(".robot-name")).to_have_text(robot["name"])
        page.wait_for_timeout(300)
        assert overflow(page) == []
        page.screenshot(path=str(SCREENSHOTS / f"first-babble-{name}.png"))

        # A reload comes back to the same robot (the browser keeps which one it taught).
        page.reload()
        expect(page.locator(".robot-name")).to_have_text(robot["name"])
    finally:
        context.close()


def test_a_teacher_chosen_before_start_is_kept(page, api) -> None:
    robot = api.create_robot(f"Early {id(page)}")
    page.goto(f"/?robot={robot['id']}")
    expect(page.locator(".robot-name")).to_have_text(robot["name"])
    page.get_by_test_id("teacher-mode").select_option("stage2")
    page.get_by_test_id("start").click()
    expect(page.get_by_test_id("conn-state")).to_have_text("connected", timeout=30_000)
    expect(page.get_by_test_id("teacher")).to_have_text("synthetic", timeout=10_000)
    expect(page.get_by_test_id("teacher-mode")).to_have_value("stage2")
