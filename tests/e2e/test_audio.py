"""The audio modules in a real browser: the player plays, the capture worklet resamples the mic.

The page's sound check exercises them; with ``?probe`` in the URL it reports what it measured in
``window.babblerProbe`` (see frontend/src/diagnostics.ts), and ``?ctxrate=`` picks the
AudioContext's rate (headless Chromium defaults to 44100 Hz, an exact multiple of 11025).
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from pagewait import wait_js
from playwright.sync_api import Page, expect

TARGET_RATE = 11025


def dominant_frequency(x: np.ndarray, rate: int) -> float:
    """Peak of the Hann-windowed spectrum, refined by parabolic interpolation (in Hz)."""
    spectrum = np.abs(np.fft.rfft(x * np.hanning(len(x))))
    k = int(np.argmax(spectrum[1:])) + 1
    a, b, c = np.log(spectrum[k - 1 : k + 2] + 1e-12)
    return (k + 0.5 * (a - c) / (a - 2 * b + c)) * rate / len(x)


def test_test_tone_plays(page: Page, watch, shot) -> None:
    page.goto("/?probe")
    page.get_by_test_id("play-tone").click()
    wait_js(page, "window.babblerProbe.tone !== null", timeout=10_000)
    tone = page.evaluate("window.babblerProbe.tone")
    assert tone["samples"] == TARGET_RATE
    assert tone["sampleRate"] == TARGET_RATE
    assert tone["duration"] == pytest.approx(1.0)
    assert tone["interrupted"] is False
    assert tone["peakRms"] > 0.05  # a 0.3-amplitude sine has RMS 0.21
    assert tone["elapsed"] == pytest.approx(1.0, abs=0.25)
    expect(page.get_by_test_id("tone-result")).to_have_text(re.compile(r"^Played 1\.00 s at 11025 Hz"))
    expect(page.get_by_role("meter", name="Speaker level")).to_have_attribute("aria-valuetext", "silent")
    shot("tone-played")
    assert page.evaluate("window.babblerProbe.errors") == []
    watch.assert_clean()


@pytest.mark.parametrize("ctxrate", [None, 48000], ids=["default-rate", "ctx-48000"])
def test_microphone_reaches_11025_hz_through_the_worklet(page: Page, watch, shot, server, fake_mic, ctxrate) -> None:
    page.goto("/?probe" + (f"&ctxrate={ctxrate}" if ctxrate else ""))
    page.get_by_test_id("toggle-mic").click()
    wait_js(page, f"(window.babblerProbe.mic?.samples.length ?? 0) >= {2 * TARGET_RATE}", timeout=15_000)
    mic = page.evaluate("window.babblerProbe.mic")
    assert mic["contextRate"] == (ctxrate or 44100)
    assert mic["label"] == "Fake Default Audio Input"
    assert mic["blocks"] >= 2 * TARGET_RATE // 1024

    x = np.asarray(mic["samples"], dtype=np.float64) / 32768
    assert np.all(np.abs(x) <= 1)
    window = x[int(0.25 * TARGET_RATE) : int(1.75 * TARGET_RATE)]
    assert dominant_frequency(window, TARGET_RATE) == pytest.approx(fake_mic.frequency, abs=3)
    assert np.sqrt(np.mean(window**2)) > 0.5 * fake_mic.amplitude / np.sqrt(2)  # RMS 0.354 measured

    expect(page.get_by_test_id("mic-result")).to_have_text(re.compile(r"The microphone works: the robot hears you"))
    level = page.get_by_role("meter", name="Microphone level")
    assert int(level.get_attribute("aria-valuenow")) > -30
    # Playwright does not see a worklet's fetch; the server's access log does.
    assert re.search(r'"GET /assets/capture\.worklet-[\w-]+\.js HTTP/1\.1" 200', server.log_text())
    shot(f"microphone-{ctxrate or 'default'}")

    page.get_by_test_id("toggle-mic").click()
    expect(page.get_by_test_id("mic-result")).to_have_text("Off.")
    assert page.evaluate("window.babblerProbe.errors") == []
    watch.assert_clean()
