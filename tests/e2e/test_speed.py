"""How fast the page is with a class on the server: 30 robots ticking, a cold browser cache.

Measured (printed, see docs/page-speed.md): the time from navigation to an interactive page
(Start teaching rendered and enabled), from the click on Start to the first babble and to the
first chart drawn, and the bytes of script sent (gzip) against their size.
"""

from __future__ import annotations

import contextlib
import json
import threading
import time

from pagewait import wait_js
from playwright.sync_api import Browser
from websockets.sync.client import connect

ROBOTS = 30


def keep_ticking(url: str, robot_ids: list[int], stop: threading.Event, ticks: list[int]) -> None:
    """Hold a socket to each robot (so each ticks, once a second) until ``stop``; count their states."""
    with contextlib.ExitStack() as stack:
        sockets = []
        for rid in robot_ids:
            ws = stack.enter_context(connect(url.replace("http://", "ws://") + f"/ws/robots/{rid}",
                                             open_timeout=30, origin=url))
            ws.send(json.dumps({"type": "hello", "protocol": 1}))
            sockets.append(ws)
        while not stop.is_set():
            for ws in sockets:
                try:
                    while True:
                        message = ws.recv(timeout=0.01)
                        if isinstance(message, str) and '"type":"state"' in message:
                            ticks[0] += 1
                except TimeoutError:
                    pass


def test_the_page_is_fast_while_thirty_robots_tick(browser: Browser, server) -> None:
    context = browser.new_context(base_url=server.url, viewport={"width": 1366, "height": 768})
    page = context.new_page()
    ids = [page.request.post("/api/robots", data={"name": f"Load {i} {time.time_ns()}", "voice": "man"}).json()["id"]
           for i in range(ROBOTS)]
    stop, ticks = threading.Event(), [0]
    holder = threading.Thread(target=keep_ticking, args=(server.url, ids, stop, ticks), daemon=True)
    holder.start()
    try:
        wait_js(page, "true")
        time.sleep(3)  # the class is ticking
        before = ticks[0]
        page.goto("/?probe")
        wait_js(page, "document.querySelector('[data-testid=start]:not([disabled])') !== null", interval=0.01)
        interactive = page.evaluate("performance.now()")
        clicked = page.evaluate("performance.now()")
        page.get_by_test_id("start").click()
        wait_js(page, "window.babblerProbe.teaching.plays.some(p => p.kind === 0 && p.startedAt !== null)",
                timeout=20_000, interval=0.01)
        babble = page.evaluate("window.babblerProbe.teaching.plays.find(p => p.kind === 0).startedAt")
        wait_js(page, "document.querySelector('#plot-convergence .main-svg') !== null", timeout=20_000, interval=0.01)
        charts = page.evaluate("performance.now()")
        scripts = page.evaluate("""performance.getEntriesByType('resource').filter(r => r.name.endsWith('.js'))
                                   .map(r => [r.name.split('/').pop(), r.encodedBodySize, r.decodedBodySize])""")
        print(f"\npage speed, {ROBOTS} robots ticking ({ticks[0] - before} of their states while the page loaded): "
              f"interactive {interactive:.0f} ms after navigation; Start → first babble {babble - clicked:.0f} ms, "
              f"→ first chart {charts - clicked:.0f} ms; scripts (sent/size, bytes) {scripts}")
        assert interactive < 2000
        assert all(sent < size / 2 for _, sent, size in scripts if size > 10_000), "scripts are sent compressed"
        assert charts - clicked < 4000
    finally:
        stop.set()
        holder.join(30)
        context.close()
