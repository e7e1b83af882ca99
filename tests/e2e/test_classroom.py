"""A classroom on a strict server: the host makes a class in one step and prints its join links;
a student's robot survives a reload and a browser restart, and a student is never offered the host view; a
replaced link says so."""

from __future__ import annotations

import re

from playwright.sync_api import Browser, expect

from conftest import REPO_ROOT

SCREENSHOTS = REPO_ROOT / "docs" / "screenshots"


def test_a_class_in_one_step_printable_links_and_robots_that_survive(browser: Browser, strict_server) -> None:
    host_context = browser.new_context(viewport={"width": 1366, "height": 900})
    host = host_context.new_page()
    student_context = browser.new_context(viewport={"width": 390, "height": 844})
    try:
        host.goto(f"{strict_server.url}/?view=host&token={strict_server.host_token}")
        host.get_by_test_id("class-names").fill("Ana\nBen")
        host.get_by_test_id("class-count").fill("3")
        host.get_by_test_id("class-create").click()
        cards = host.get_by_test_id("class-links").locator("li")
        expect(cards).to_have_count(3)
        expect(cards.nth(0)).to_contain_text("Ana")
        expect(cards.nth(1)).to_contain_text("Ben")
        assert host.locator(".join-card svg.qr rect").count() > 3 * 200  # three QR codes drawn
        links = [c.locator("code").inner_text() for c in cards.all()]
        assert all(re.fullmatch(rf"{re.escape(strict_server.url)}/\?robot=\d+&token=[\w-]+", link) for link in links)
        host.screenshot(path=str(SCREENSHOTS / "class-links.png"), full_page=True)
        host.emulate_media(media="print")
        host.screenshot(path=str(SCREENSHOTS / "class-links-print.png"), full_page=True)
        host.emulate_media(media="screen")

        # The host's teaching page offers the host view (the tab keeps the host token).
        host.get_by_test_id("teaching-link").click()
        expect(host.get_by_test_id("host-view-link")).to_be_visible()
        host.get_by_test_id("host-view-link").click()

        # Ana opens her link on a phone: her robot; a reload and a browser restart keep it. She is
        # never offered the host view (once the page knows the server's access mode).
        def open_as_student(url: str) -> None:
            with student.expect_response(lambda r: r.url.endswith("/api/access")):
                student.goto(url) if url else student.reload()
            expect(student.locator(".robot-name")).to_have_text("Ana")
            expect(student.get_by_test_id("host-view-link")).to_have_count(0)

        student = student_context.new_page()
        open_as_student(links[0])
        open_as_student("")
        saved = student_context.storage_state()  # what survives a restart: localStorage, not sessionStorage
        student_context.close()
        student_context = browser.new_context(viewport={"width": 390, "height": 844}, storage_state=saved)
        student = student_context.new_page()
        open_as_student(f"{strict_server.url}/")
        student.get_by_test_id("start").click()
        expect(student.get_by_test_id("conn-state")).to_have_text("connected", timeout=30_000)

        # The host replaces Ana's link (it asks first); the old one then says that it was replaced.
        host.reload()
        ana = re.search(r"robot=(\d+)", links[0]).group(1)
        card = host.get_by_test_id(f"host-robot-{ana}")
        host.once("dialog", lambda dialog: dialog.accept())
        card.get_by_test_id("host-issue-token").click()
        expect(card.get_by_test_id("join-link-url")).to_have_value(re.compile(r"token="))
        stale = browser.new_context()
        try:
            old = stale.new_page()
            old.goto(links[0])
            expect(old.get_by_test_id("robot-problem")).to_contain_text("was replaced by a newer one")
        finally:
            stale.close()
    finally:
        host_context.close()
        student_context.close()
