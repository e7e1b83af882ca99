"""The live session's parts on plain arrays: PCA, spectrum, formants, microphone context, settings."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from babbler.body import Body
from babbler.server.live.microphone import MicrophoneContext
from babbler.server.live.views import ActionPCA, log_spectrum, utterance_formants
from babbler.server.settings import Settings


def test_log_spectrum_peaks_at_the_tone() -> None:
    t = np.arange(11025) / 11025
    levels = log_spectrum(0.5 * np.sin(2 * np.pi * 1000 * t), 11025)
    assert len(levels) == 128
    assert int(np.argmax(levels)) == int(1000 / (11025 / 2) * 128)
    assert min(log_spectrum(np.zeros(11025), 11025)) == -120.0
    with pytest.raises(ValueError):
        log_spectrum(np.zeros(10), 11025)


def test_formants_of_a_rendered_vowel_are_near_its_targets() -> None:
    body = Body("man")
    target = body.target_action("a")
    f1, f2, _ = utterance_formants(body.utter(target, seed=0), body.sample_rate)
    hl = body.hl_values(target)
    assert abs(f1 - hl["f1"]) < 0.15 * hl["f1"] and abs(f2 - hl["f2"]) < 0.15 * hl["f2"]
    assert utterance_formants(np.zeros(11025), 11025) == [None, None, None]


def test_pca_needs_two_distinct_actions_then_keeps_its_orientation() -> None:
    rng = np.random.default_rng(0)
    points = rng.random((40, 10)) * np.array([1.0, 0.5] + [0.01] * 8)
    pca = ActionPCA(refresh_every=3)
    assert pca.project(np.zeros(10)) is None
    pca.add(points[0])
    pca.add(points[0])
    assert pca.project(points[0]) is None
    for point in points[:20]:
        pca.add(point)
    before = np.array([pca.project(p) for p in points[:5]])
    assert np.allclose(pca.project(pca.mean), pca.offset, atol=1e-5)
    for point in points[20:]:
        pca.add(point)
    after = np.array([pca.project(p) for p in points[:5]])
    assert np.all(np.sign(before[:, 0]) == np.sign(after[:, 0]))  # refreshed, not mirrored
    spread = np.array([pca.project(p) for p in points]).var(axis=0)
    assert spread[0] > spread[1]  # the first component is the widest direction


def _drawn(pca: ActionPCA, points: np.ndarray) -> np.ndarray:
    return np.array([pca.project(p) for p in points])


def test_pca_refits_keep_old_points_where_they_were_drawn() -> None:
    """Actions whose two widest directions trade places (the order of the components swaps) and turn:
    between refits the points already drawn move by under 2 % of the picture's size (RMS), where a bare
    refit (the components as the SVD gives them, signs aligned) jumps by over a tenth of it."""
    rng = np.random.default_rng(7)
    widths = np.concatenate([np.linspace([1.0, 0.3], [0.3, 1.0], 240), np.full((240, 8), 0.05)], axis=1)
    angle = np.linspace(0.0, 0.6, 240)
    points = rng.standard_normal((240, 10)) * widths
    points[:, 0], points[:, 2] = (np.cos(angle) * points[:, 0] - np.sin(angle) * points[:, 2],
                                  np.sin(angle) * points[:, 0] + np.cos(angle) * points[:, 2])
    points = 0.5 + 0.1 * points
    pca = ActionPCA(refresh_every=5)
    moves, bare_moves, bare = [], [], None
    for n in range(1, points.shape[0] + 1):
        basis, before = pca.basis, _drawn(pca, points[: n - 1]) if n > 20 else None
        pca.add(points[n - 1])
        if before is None or pca.basis is basis:  # no refit on this action
            continue
        after = _drawn(pca, points[: n - 1])
        size = np.sqrt(np.mean(np.sum((after - after.mean(axis=0)) ** 2, axis=1)))
        moves.append(np.sqrt(np.mean(np.sum((after - before) ** 2, axis=1))) / size)
        centred = points[:n] - points[:n].mean(axis=0)
        vt = np.linalg.svd(centred, full_matrices=False)[2][:2]
        if bare is not None:
            vt = vt * np.sign(np.sum(vt * bare[0], axis=1))[:, None]
            bare_moves.append(np.sqrt(np.mean(np.sum((centred[:-1] @ (vt - bare[0]).T) ** 2, axis=1))) / size)
        bare = (vt,)
    assert len(moves) > 40
    assert max(moves) < 0.02, max(moves)
    assert max(bare_moves) > 0.1, "the data set makes a bare refit jump (the components swap)"


def test_microphone_keeps_the_last_voiced_second() -> None:
    body = Body("child")
    mic = MicrophoneContext(body.silence_features, voice_rms=0.01)
    assert not mic.has_voice and np.array_equal(mic.ear(), body.silence_features)
    vowel = body.render_prompt("a", "man", np.random.default_rng(0), 0.0)
    voiced = [mic.push(vowel[i : i + 1024], 11025) for i in range(0, vowel.size, 1024)]
    assert any(voiced) and mic.has_voice
    heard = mic.ear()
    assert not np.array_equal(heard, body.silence_features)
    assert mic.push(np.zeros(4410), 11025) is False  # silence after speech keeps the vowel
    assert np.array_equal(mic.ear(), heard)
    assert mic.push(vowel[:4410] * 3, 11025, echo=True) is False  # the robot's own voice never counts
    assert np.array_equal(mic.ear(), heard)
    other = body.render_prompt("i", "man", np.random.default_rng(1), 0.0)
    for rate in (48000,):  # a new rate restarts the stream; a new vowel replaces the old
        from scipy.signal import resample_poly

        loud = resample_poly(other.astype(np.float64), 640, 147)
        for i in range(0, loud.size, 4800):
            mic.push(loud[i : i + 4800], rate)
    assert not np.array_equal(mic.ear(), heard)
    with pytest.raises(ValueError):
        mic.push(np.ones(100) * 0.5, 2000)
    with pytest.raises(ValueError):
        mic.push(np.array([np.nan, 0.0]), 11025)


def test_settings_validate_and_read_the_environment(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("BABBLER_DB", str(tmp_path / "x.sqlite3"))
    monkeypatch.setenv("BABBLER_TICK_SECONDS", "0.5")
    monkeypatch.setenv("BABBLER_ALLOWED_ORIGINS", "http://a:1, http://B:2/")
    monkeypatch.setenv("BABBLER_MAX_MESSAGES_PER_SECOND", "7")
    settings = Settings.from_env(port=9000)
    assert settings.db_path == tmp_path / "x.sqlite3" and settings.port == 9000
    assert settings.tick_seconds == 0.5 and settings.max_messages_per_second == 7
    assert settings.allowed_origins == ("http://a:1", "http://b:2")
    monkeypatch.setenv("BABBLER_CHECKPOINT_EVERY", "lots")
    with pytest.raises(ValueError, match="CHECKPOINT_EVERY"):
        Settings.from_env()
    for bad in ({"tick_seconds": 0.01}, {"pacing": "jazz"}, {"teacher": "robot"}, {"max_message_bytes": 10},
                {"checkpoint_every": 0}, {"voice_rms": 2.0}, {"turn_timeout": float("nan")}):
        with pytest.raises(ValueError):
            Settings(**bad)
