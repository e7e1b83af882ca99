"""The classroom in strict-token mode (``strict_server``): a student's page without and with its join
link, and the host view (``/?view=host``) with the host token, a wrong one, and its actions.

One robot is taught by a student's page (opened from its join link); another is driven by the
synthetic teacher through a plain WebSocket client with its own token, at 0.1 s ticks, so the host
view's curve has something to follow.
"""

from __future__ import annotations

import json
import re
import threading
import time
from collections.abc import Iterator

import pytest
from conftest import StrictServer, watch_page
from pagewait import wait_js
from playwright.sync_api import Page, expect
from websockets.sync.client import connect


def post_robot(page: Page, strict: StrictServer, name: str) -> dict:
    """A robot created as a student does, with the class join link's token (a classroom server reserves
    creation to it and the host); the answer has the robot's own token. Names are unique on a server:
    a name taken by an earlier test of the module gets a number."""
    link = page.request.get(f"{strict.url}/api/host/class-link", headers={"Authorization": f"Bearer {strict.host_token}"})
    assert link.status == 200, link.text()
    student = {"Authorization": f"Bearer {link.json()['token']}"}
    response = page.request.post(f"{strict.url}/api/robots", data={"name": name, "learner": "default", "voice": "woman"},
                                 headers=student)
    for number in range(2, 20):
        if response.status != 409 or "exists already" not in response.text():
            break
        response = page.request.post(f"{strict.url}/api/robots",
                                      data={"name": f"{name} {number}", "learner": "default", "voice": "woman"},
                                      headers=student)
    assert response.status == 201, response.text()
    body = response.json()
    assert body["join_path"] == f"/?robot={body['id']}&token={body['token']}"
    return body


def drive_with_stage2(strict: StrictServer, robot: dict, stop: threading.Event, ticks: list[int]) -> None:
    """Robot ``robot`` taught /a/ by the synthetic teacher, 0.1 s ticks, until ``stop``."""
    with connect(strict.url.replace("http://", "ws://") + f"/ws/robots/{robot['id']}", open_timeout=10) as ws:
        ws.send(json.dumps({"type": "hello", "protocol": 1, "token": robot["token"]}))
        ws.send(json.dumps({"type": "pacing", "mode": "continuous", "tick_seconds": 0.1}))
        ws.send(json.dumps({"type": "teacher", "mode": "stage2", "vowels": ["a"], "error_rate": 0}))
        while not stop.is_set():
            try:
                message = ws.recv(timeout=1)
            except TimeoutError:
                continue
            if isinstance(message, str) and (state := json.loads(message))["type"] == "state":
                ticks.append(state["tick"])


@pytest.fixture
def demo_robot(page: Page, strict_server: StrictServer) -> Iterator[tuple[dict, list[int]]]:
    robot = post_robot(page, strict_server, "Demo")
    stop, ticks = threading.Event(), []
    driver = threading.Thread(target=drive_with_stage2, args=(strict_server, robot, stop, ticks), daemon=True)
    driver.start()
    try:
        yield robot, ticks
    finally:
        stop.set()
        driver.join(10)


def curve_last_tick(page: Page, robot_id: int) -> int:
    """The newest tick drawn in the robot's curve on the host view (-1 before any)."""
    return page.evaluate(f"(document.getElementById('host-curve-{robot_id}')?.data?.[0]?.x || [-1]).at(-1)")


def test_strict_tokens_student_pages_and_the_host_view(page: Page, strict_server: StrictServer, demo_robot, shot) -> None:
    strict = strict_server
    demo, demo_ticks = demo_robot
    student = post_robot(page, strict, "Ada")
    spare = post_robot(page, strict, "Spare")

    # Without a token the teaching page says plainly what is missing, and the robot is not opened.
    page.goto(f"{strict.url}/?robot={student['id']}")
    notice = page.get_by_test_id("access-notice")
    expect(notice).to_contain_text(f"Robot {student['id']} needs its access token")
    expect(notice).to_contain_text("join link")
    expect(page.get_by_test_id("robot-select")).to_have_value("")
    shot("strict-no-token")

    # From its join link it works: the robot speaks.
    alone = watch_page(page, strict.url)
    page.goto(f"{strict.url}{student['join_path']}&probe")
    expect(page.get_by_test_id("robot-select")).to_have_value(str(student["id"]))
    assert "token=" not in page.url  # taken out of the address bar
    expect(notice).to_have_count(0)
    page.get_by_test_id("start").click()
    expect(page.get_by_test_id("conn-state")).to_have_text("connected", timeout=30_000)
    wait_js(page, "window.babblerProbe.teaching.plays.some(p => p.kind === 0 && p.startedAt !== null)", timeout=15_000)
    assert alone.page_errors == [] and alone.foreign_requests == []

    # The host view, from a link with the host token in its fragment.
    host = page.context.new_page()
    host_watch = watch_page(host, strict.url)
    host.goto(f"{strict.url}/?view=host&probe#token={strict.host_token}")
    assert strict.host_token not in host.url
    expect(host.get_by_test_id("host-feed-mode")).to_have_text("live", timeout=15_000)
    for robot in (demo, student, spare):
        expect(host.get_by_test_id(f"host-robot-{robot['id']}").get_by_test_id("host-robot-name")).to_have_text(robot["name"])
    ada_card = host.get_by_test_id(f"host-robot-{student['id']}")
    expect(ada_card.get_by_test_id("host-robot-status")).to_have_text("live")
    expect(host.get_by_test_id(f"host-robot-{spare['id']}").get_by_test_id("host-robot-status")).to_have_text("idle")
    expect(host.get_by_test_id("host-counts")).to_contain_text("3 robots · 2 live")

    # The synthetic teacher's robot: its curve (distance to /a/) follows the ticks.
    wait_js(host, f"(document.getElementById('host-curve-{demo['id']}')?.data?.[0]?.x || []).length >= 3", timeout=20_000)
    demo_card = host.get_by_test_id(f"host-robot-{demo['id']}")
    expect(host.get_by_test_id(f"host-curve-{demo['id']}")).to_have_attribute("aria-label", re.compile(r"^Demo: Distance to the target, ticks \d+–\d+"))
    def seen() -> tuple[int, int]:
        return curve_last_tick(host, demo["id"]), int(demo_card.get_by_test_id("host-robot-ticks").inner_text())

    first = seen()
    deadline = time.monotonic() + 20
    while not ((now := seen())[0] >= first[0] + 10 and now[1] > first[1]) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert now[0] >= first[0] + 10 and now[1] > first[1], f"the curve and the ticks follow the robot: {first} -> {now}"
    assert len(demo_ticks) > 0
    expect(demo_card).to_contain_text("taught by synthetic (stage2)")
    host.wait_for_timeout(400)
    shot("host-view-1920", host, full_page=False)

    # A new join link for Ada (from the keyboard): it asks first (the old link stops working);
    # declined, nothing changes; accepted, it is shown to copy, and it opens her robot.
    asked: list[str] = []
    host.once("dialog", lambda dialog: (asked.append(dialog.message), dialog.dismiss()))
    ada_card.get_by_test_id("host-issue-token").focus()
    host.keyboard.press("Enter")
    expect(ada_card.get_by_test_id("join-link-url")).to_have_count(0)
    assert asked and "stops working" in asked[0]
    host.once("dialog", lambda dialog: dialog.accept())
    host.keyboard.press("Enter")
    link = ada_card.get_by_test_id("join-link-url")
    expect(link).to_have_value(re.compile(rf"^{re.escape(strict.url)}/\?robot={student['id']}&token=[\w-]+$"))
    new_token = link.input_value().rsplit("token=", 1)[1]
    assert new_token != student["token"]
    opened = host.request.get(f"{strict.url}/api/robots/{student['id']}", headers={"Authorization": f"Bearer {new_token}"})
    assert opened.status == 200
    shot("host-view-join-link", host)

    # Deleting a robot asks first; accepted, its card goes and the server has it no more.
    host.once("dialog", lambda dialog: dialog.accept())
    host.get_by_test_id(f"host-robot-{spare['id']}").get_by_test_id("host-delete").click()
    expect(host.get_by_test_id(f"host-robot-{spare['id']}")).to_have_count(0)
    gone = host.request.get(f"{strict.url}/api/robots/{spare['id']}", headers={"Authorization": f"Bearer {strict.host_token}"})
    assert gone.status == 404
    host.wait_for_timeout(1500)  # the next snapshots no longer have it either
    expect(host.get_by_test_id(f"host-robot-{spare['id']}")).to_have_count(0)
    assert host.evaluate("window.babblerProbe.errors") == []
    host_watch.assert_clean()

    # A wrong host token: refused, with the server's reason, and the token is asked for.
    wrong = page.context.new_page()
    wrong_watch = watch_page(wrong, strict.url)
    wrong.goto(f"{strict.url}/?view=host#token=not-the-host-token")
    expect(wrong.get_by_test_id("host-error")).to_contain_text("this token is not the host token", timeout=15_000)
    expect(wrong.get_by_test_id("host-feed-mode")).to_have_text("refused")
    expect(wrong.get_by_test_id("host-grid")).to_have_count(0)
    shot("host-view-wrong-token", wrong)
    assert wrong_watch.page_errors == []
    # Typing the right one opens the view.
    wrong.get_by_label("Host token").fill(strict.host_token)
    wrong.keyboard.press("Enter")
    expect(wrong.get_by_test_id("host-feed-mode")).to_have_text("live", timeout=15_000)
    expect(wrong.get_by_test_id(f"host-robot-{demo['id']}")).to_be_visible()


def test_the_host_view_polls_while_its_socket_is_down(page: Page, strict_server: StrictServer, demo_robot, shot) -> None:
    """With /ws/host closed at once (code 1011, retried), the page says it is polling and still follows the robots."""
    strict = strict_server
    demo, _ = demo_robot
    closed: list[str] = []

    def close_at_once(ws) -> None:
        closed.append(ws.url)
        ws.close(code=1011, reason="test: the host socket is down")

    page.route_web_socket(re.compile(r".*/ws/host$"), close_at_once)
    watch = watch_page(page, strict.url)
    page.goto(f"{strict.url}/?view=host#token={strict.host_token}")
    expect(page.get_by_test_id("host-feed-mode")).to_have_text("polling", timeout=15_000)
    expect(page.get_by_test_id("host-feed")).to_contain_text("polling every 2 s")
    ticks = page.get_by_test_id(f"host-robot-{demo['id']}").get_by_test_id("host-robot-ticks")
    expect(ticks).to_be_visible()
    first = int(ticks.inner_text())
    deadline = time.monotonic() + 15
    while int(ticks.inner_text()) <= first and time.monotonic() < deadline:
        time.sleep(0.2)
    assert int(ticks.inner_text()) > first, "the polled snapshots follow the robot"
    assert len(closed) >= 1
    expect(page.get_by_test_id("host-feed-mode")).to_have_text("polling")
    shot("host-view-polling", page, full_page=False)
    page.set_viewport_size({"width": 1280, "height": 720})
    page.wait_for_timeout(400)
    shot("host-view-1280x720", page, full_page=False)
    assert watch.page_errors == [] and watch.failed_responses == [] and watch.foreign_requests == []


def test_a_student_creates_a_robot_from_the_class_join_link(page: Page, strict_server: StrictServer) -> None:
    """A classroom server reserves creation: the bare page cannot create, the class join link can, and the
    new robot then opens with its own token."""
    strict = strict_server
    bare = page.request.post(f"{strict.url}/api/robots", data={"name": "Eve", "learner": "default", "voice": "woman"})
    assert bare.status == 401
    link = page.request.get(f"{strict.url}/api/host/class-link", headers={"Authorization": f"Bearer {strict.host_token}"})
    watch = watch_page(page, strict.url)
    page.goto(f"{strict.url}{link.json()['join_path']}")
    assert "token=" not in page.url  # taken out of the address bar
    page.get_by_test_id("robot-name").fill("Zoë")
    page.get_by_test_id("create-robot").click()
    expect(page.get_by_test_id("robot-message")).to_have_text(re.compile(r"^Created Zoë \(robot \d+"))
    page.get_by_test_id("start").click()
    expect(page.get_by_test_id("conn-state")).to_have_text("connected", timeout=30_000)
    assert watch.page_errors == []
