"""The live PCA trajectory plot, as a classroom's projector shows it (1920 x 1080).

A synthetic teacher prompts /a/ and /i/ at fast ticks: each context's trajectory is coloured by the
vowel it learns, with that vowel's target marked, older points fading and the current utterance
ringed; the "Show" select (by keyboard) shows one context alone; axe-core finds no serious
violation. The screenshot of the plot goes to docs/screenshots/pca-trajectory.png.
"""

from __future__ import annotations

from axe import serious_violations
from pagewait import wait_js
from playwright.sync_api import Page, expect

from conftest import REPO_ROOT

SCREENSHOT = REPO_ROOT / "docs" / "screenshots" / "pca-trajectory.png"
PLOT = "document.getElementById('plot-pca')"
VOWEL_COLORS = {"a": "#ffd24a", "i": "#7cc4ff"}  # frontend/src/plots/figures.ts


def traces(page: Page) -> list[dict]:
    return page.evaluate(f"({PLOT}.data || []).map(t => ({{ uid: t.uid, name: t.name, n: (t.x || []).length, "
                         f"color: t.line && t.line.color, opacity: t.marker && t.marker.opacity }}))")


def test_the_pca_plot_reads_at_a_glance_and_shows_a_context_alone(page: Page, watch, api) -> None:
    robot = api.create_robot("Projector", voice="child")
    page.goto(f"/?probe&robot={robot['id']}")
    page.get_by_test_id("start").click()
    expect(page.get_by_test_id("conn-state")).to_have_text("connected", timeout=30_000)
    page.get_by_test_id("teacher-mode").select_option("stage2")
    for vowel in ("e", "ae", "u"):
        page.get_by_test_id(f"vowel-{vowel}").click()
    page.get_by_test_id("tick-seconds").fill("0.1")
    page.get_by_test_id("apply-pacing").click()
    page.get_by_test_id("apply-teacher").click()
    expect(page.get_by_test_id("teacher")).to_have_text("synthetic")

    # Two contexts learning a vowel each, with a few points: one trajectory each, in its vowel's colour.
    wait_js(page, f"({PLOT}.data || []).filter(t => t.uid.startsWith('ctx-') && / \\(\\/(a|i)\\/\\)$/.test(t.name) "
                  "&& t.x.length >= 6).length >= 2", timeout=90_000)
    page.wait_for_timeout(400)  # the chart redraws at most 4 times a second
    drawn = traces(page)
    learning = [t for t in drawn if t["uid"].startswith("ctx-") and t["name"].endswith(("(/a/)", "(/i/)"))]
    for t in learning:
        vowel = t["name"][-3]
        assert t["color"] == VOWEL_COLORS[vowel], t
        assert t["opacity"][0] < t["opacity"][-1] == 1, "older points fade"
        assert f"target-{vowel}" in {d["uid"] for d in drawn}, "the vowel's target is marked"
    current = next(t for t in drawn if t["uid"] == "current")
    assert current["n"] == 1, "the current utterance is ringed"
    page.get_by_test_id("plot-pca").screenshot(path=str(SCREENSHOT))

    # One context alone, chosen by keyboard on the labelled select.
    show = page.get_by_label("Show")
    expect(show).to_have_attribute("data-testid", "pca-context")
    show.focus()
    page.keyboard.press("ArrowDown")  # the first context
    chosen = int(show.input_value())
    wait_js(page, f"({PLOT}.data || []).filter(t => t.uid.startsWith('ctx-')).length === 1", timeout=5_000)
    alone = traces(page)
    assert [t["uid"] for t in alone if t["uid"].startswith("ctx-")] == [f"ctx-{chosen}"]
    expect(page.get_by_test_id("plot-pca")).to_have_attribute("aria-label", f"The robot's actions in context {chosen}, "
                                                              "in PCA space")
    assert page.evaluate(f"{PLOT}.layout.title.text") == f"Context {chosen} in PCA space"
    assert serious_violations(page) == []
    show.select_option("")
    wait_js(page, f"({PLOT}.data || []).filter(t => t.uid.startsWith('ctx-')).length >= 2", timeout=5_000)
    watch.assert_clean()
