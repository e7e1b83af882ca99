"""End-to-end harness: the real server as a subprocess, the built page in Debian's headless Chromium.

- ``server`` (session): ``python -m babbler serve`` on 127.0.0.1 and a free port, with a fresh
  database in a temporary folder; it needs ``frontend/dist`` (``make install`` builds it).
- ``strict_server`` (module): the same with tokens required (``BABBLER_REQUIRE_TOKENS=true``, as in
  a classroom) and a host token the test knows (``BABBLER_HOST_TOKEN``); pages reach it by absolute URL.
- ``base_url`` (session): the server's address, so ``page.goto("/")`` works (pytest-playwright
  passes it to every browser context).
- ``browser_type_launch_args`` (session): /usr/bin/chromium (Playwright's own browser download
  cannot work here) with a fake microphone that plays ``fake_mic`` and autoplay allowed.
- ``watch`` (per test; ``watch_page(page, origin)`` for another server): records console errors,
  uncaught page errors, failed responses and any request that leaves the server's origin;
  ``watch.assert_clean()`` fails the test on any of them.
- ``shot`` (per test): saves a full-page screenshot as ``test-results/e2e/<name>.png`` (of the
  test's ``page``, or of the page it is given).
- ``vowel_mic`` (session): a WAV of the vowel /a/ (``babbler.mouth.render_vowel``), then silence;
  ``vowel_page`` (per test): a page in a second Chromium whose fake microphone plays it (the
  fake-device file is a command-line flag: one file per browser).
- ``api`` (per test): the server's REST routes, through the page's request context.
"""

from __future__ import annotations

import os
import secrets
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
import wave
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from playwright.sync_api import ConsoleMessage, Page, Request, Response

REPO_ROOT = Path(__file__).resolve().parents[2]
FRONTEND_DIST = REPO_ROOT / "frontend" / "dist"
ARTIFACTS = REPO_ROOT / "test-results" / "e2e"
CHROMIUM = "/usr/bin/chromium"

# Playwright adds --headless, --no-sandbox, --mute-audio (the Web Audio graph still runs) and a
# fresh profile itself; these are the ones it does not add.
CHROMIUM_FLAGS = ["--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync"]

SILENCE_SECONDS = 0.3
STARTUP_TIMEOUT_S = 30.0


@dataclass(frozen=True)
class FakeMic:
    """What Chromium's fake microphone plays (from getUserMedia on, looping)."""

    path: Path
    frequency: float = 440.0  # in Hz
    amplitude: float = 0.5
    seconds: float = 3.0  # of tone, then SILENCE_SECONDS of silence
    rate: int = 48000  # in Hz, 16-bit PCM


@pytest.fixture(scope="session")
def fake_mic(tmp_path_factory: pytest.TempPathFactory) -> FakeMic:
    """Write the fake microphone's WAV: a sine, then silence (the fake device repeats its last
    ~10 ms forever when a file ends on sound)."""
    mic = FakeMic(path=tmp_path_factory.mktemp("audio") / "tone-440.wav")
    t = np.arange(int(mic.seconds * mic.rate)) / mic.rate
    tone = mic.amplitude * np.sin(2 * np.pi * mic.frequency * t)
    signal = np.concatenate([tone, np.zeros(int(SILENCE_SECONDS * mic.rate))])
    with wave.open(str(mic.path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(mic.rate)
        w.writeframes(np.round(signal * 32767).astype("<i2").tobytes())
    return mic


@dataclass(frozen=True)
class VowelMic:
    """A fake microphone file with the vowel /a/ (man's voice) and then silence."""

    path: Path
    vowel: str = "a"
    seconds: float = 1.5  # of vowel, then SILENCE_SECONDS of silence
    rate: int = 48000
    peak: float = 0.5  # normalised: a teacher close to the microphone


@pytest.fixture(scope="session")
def vowel_mic(tmp_path_factory: pytest.TempPathFactory) -> VowelMic:
    from babbler.mouth import render_vowel

    mic = VowelMic(path=tmp_path_factory.mktemp("audio") / "vowel-a.wav")
    voice = np.asarray(render_vowel(mic.vowel, "man", sample_rate=mic.rate, duration=mic.seconds), dtype=np.float64)
    voice *= mic.peak / np.max(np.abs(voice))
    signal = np.concatenate([voice, np.zeros(int(SILENCE_SECONDS * mic.rate))])
    with wave.open(str(mic.path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(mic.rate)
        w.writeframes(np.round(signal * 32767).astype("<i2").tobytes())
    return mic


@pytest.fixture
def vowel_page(browser_type, browser_type_launch_args: dict, vowel_mic: VowelMic, base_url: str) -> Iterator[Page]:
    """A page in its own Chromium, whose fake microphone plays the vowel WAV (looping)."""
    args = [a for a in browser_type_launch_args["args"] if not a.startswith("--use-file-for-fake-audio-capture=")]
    browser = browser_type.launch(**{**browser_type_launch_args, "args": args + [
        f"--use-file-for-fake-audio-capture={vowel_mic.path}"]})
    context = browser.new_context(base_url=base_url, viewport={"width": 1920, "height": 1080})
    try:
        yield context.new_page()
    finally:
        context.close()
        browser.close()


@pytest.fixture(scope="session")
def browser_type_launch_args(browser_type_launch_args: dict, fake_mic: FakeMic) -> dict:
    if not os.access(CHROMIUM, os.X_OK):
        pytest.fail(f"{CHROMIUM} is missing: run `make install-browser` (apt-get install chromium)")
    return {
        **browser_type_launch_args,
        "executable_path": CHROMIUM,
        "args": CHROMIUM_FLAGS + [
            "--use-fake-ui-for-media-stream",
            "--use-fake-device-for-media-stream",
            f"--use-file-for-fake-audio-capture={fake_mic.path}",
            "--autoplay-policy=no-user-gesture-required",
        ],
    }


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass
class Server:
    url: str
    log: Path
    process: subprocess.Popen

    def log_text(self) -> str:
        return self.log.read_text(errors="replace") if self.log.exists() else ""


@contextmanager
def serve(tmp: Path, env: dict[str, str] | None = None) -> Iterator[Server]:
    """`babbler serve` on 127.0.0.1 and a free port with a throw-away database in ``tmp``, the
    ``BABBLER_*`` variables of ``env`` added; stopped on exit."""
    if not (FRONTEND_DIST / "index.html").is_file():
        pytest.fail(f"{FRONTEND_DIST}/index.html is missing: the page is not built. Run `make install` first.")
    port = _free_port()
    url = f"http://127.0.0.1:{port}"
    log = tmp / "server.log"
    env = {**os.environ, "BABBLER_FRONTEND_DIST": str(FRONTEND_DIST), "PYTHONUNBUFFERED": "1", **(env or {})}
    cmd = [sys.executable, "-m", "babbler", "serve", "--host", "127.0.0.1", "--port", str(port),
           "--db", str(tmp / "test.sqlite3")]
    with log.open("wb") as out:
        process = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, env=env, cwd=REPO_ROOT)
    srv = Server(url=url, log=log, process=process)
    try:
        deadline = time.monotonic() + STARTUP_TIMEOUT_S
        while True:
            if process.poll() is not None:
                pytest.fail(f"the server exited with code {process.returncode} before answering:\n{srv.log_text()}")
            try:
                with urllib.request.urlopen(f"{url}/api/health", timeout=1) as response:
                    if response.status == 200:
                        break
            except (urllib.error.URLError, ConnectionError, TimeoutError):
                pass
            if time.monotonic() > deadline:
                pytest.fail(f"the server did not answer /api/health within {STARTUP_TIMEOUT_S} s:\n{srv.log_text()}")
            time.sleep(0.1)
        yield srv
    finally:
        process.terminate()
        try:
            process.wait(10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(5)


@pytest.fixture(scope="session")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    """The real app (`babbler serve`) on a free port with a throw-away database."""
    with serve(tmp_path_factory.mktemp("server")) as srv:
        yield srv


@dataclass(frozen=True)
class StrictServer:
    """A server that requires tokens even on loopback (``BABBLER_REQUIRE_TOKENS=true``)."""

    server: Server
    host_token: str

    @property
    def url(self) -> str:
        return self.server.url


@pytest.fixture(scope="module")
def strict_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[StrictServer]:
    """The real app in a classroom's access mode: every robot route and socket needs a token, and the
    host token is known to the test (``BABBLER_HOST_TOKEN``)."""
    host_token = secrets.token_urlsafe(24)
    env = {"BABBLER_REQUIRE_TOKENS": "true", "BABBLER_HOST_TOKEN": host_token}
    with serve(tmp_path_factory.mktemp("strict-server"), env) as srv:
        yield StrictServer(server=srv, host_token=host_token)


@pytest.fixture(scope="session")
def base_url(server: Server) -> str:
    return server.url


@pytest.fixture(scope="session")
def browser_context_args(browser_context_args: dict) -> dict:
    """A projector's screen (1920 x 1080): the teaching screen's two-column layout."""
    return {**browser_context_args, "viewport": {"width": 1920, "height": 1080}}


class Api:
    """The REST routes the tests use, through a page's request context (same origin)."""

    def __init__(self, page: Page) -> None:
        self.request = page.request

    def create_robot(self, name: str, learner: str = "default", voice: str = "man") -> dict:
        response = self.request.post("/api/robots", data={"name": name, "learner": learner, "voice": voice})
        assert response.status == 201, response.text()
        return response.json()

    def robots(self) -> list[dict]:
        return self.request.get("/api/robots").json()["data"]

    def history(self, robot_id: int) -> list[dict]:
        return self.request.get(f"/api/robots/{robot_id}/history").json()["data"]

    def gallery(self, robot_id: int) -> list[dict]:
        """Per context: what its learner would say now (its best action), with HL values and formants."""
        return self.request.get(f"/api/robots/{robot_id}/gallery").json()["contexts"]


@pytest.fixture
def api(page: Page) -> Api:
    return Api(page)


@dataclass
class Watch:
    """What a page did that a clean page does not: see the module docstring."""

    origin: str
    console_errors: list[str] = field(default_factory=list)
    page_errors: list[str] = field(default_factory=list)
    failed_responses: list[str] = field(default_factory=list)
    foreign_requests: list[str] = field(default_factory=list)
    requests: list[str] = field(default_factory=list)

    def on_console(self, message: ConsoleMessage) -> None:
        if message.type == "error":
            self.console_errors.append(f"{message.text} ({message.location.get('url', '')})")

    def on_request(self, request: Request) -> None:
        self.requests.append(request.url)
        if not (request.url == self.origin or request.url.startswith(self.origin + "/")):
            self.foreign_requests.append(request.url)

    def on_response(self, response: Response) -> None:
        if response.status >= 400:
            self.failed_responses.append(f"{response.status} {response.url}")

    def assert_clean(self) -> None:
        assert self.console_errors == [], "console errors"
        assert self.page_errors == [], "uncaught page errors"
        assert self.failed_responses == [], "failed responses"
        assert self.foreign_requests == [], "requests that left the app's own server"


def watch_page(page: Page, origin: str) -> Watch:
    """A :class:`Watch` of ``page`` (and its context) against the server at ``origin``."""
    w = Watch(origin=origin)
    page.on("console", w.on_console)
    page.on("pageerror", lambda error: w.page_errors.append(str(error)))
    # On the context, not the page, so that popups and workers count too. (An AudioWorklet's
    # module fetch is invisible to Playwright: check the server's log for that.)
    page.context.on("request", w.on_request)
    page.context.on("response", w.on_response)
    return w


@pytest.fixture
def watch(page: Page, server: Server) -> Watch:
    return watch_page(page, server.url)


@pytest.fixture
def shot(request: pytest.FixtureRequest) -> Callable[..., Path]:
    """Save a full-page screenshot under test-results/e2e/ and return its path: ``shot(name)`` of
    the test's ``page``, or ``shot(name, other_page)``; ``full_page=False`` keeps to the viewport (what
    a projector shows)."""

    def take(name: str, target: Page | None = None, full_page: bool = True) -> Path:
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        path = ARTIFACTS / f"{name}.png"
        (target or request.getfixturevalue("page")).screenshot(path=str(path), full_page=full_page)
        return path

    return take
