"""Microphone audio is bounded per second of wall time: a legal frame that carries half a minute of audio
at 4 kHz is dropped with a "rate_limited" error, while a page's ordinary second per second goes through."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fastapi.testclient import TestClient
from server_testkit import Page, make_settings

from babbler.server.app import create_app
from babbler.server.protocol import AUDIO_HEADER, KIND_MICROPHONE, encode_audio
from babbler.server.settings import Settings


def _round_trip(page: Page, tag: int) -> list[dict]:
    """The errors the page got for what it sent before (an undo is answered after them)."""
    page.send(type="undo", request_id=tag)
    page.wait_type("undo_ack", request_id=tag)
    return [m for m in page.texts if m.get("type") == "error"]


def test_half_a_minute_of_audio_in_one_frame_is_dropped(tmp_path: Path) -> None:
    settings = make_settings(tmp_path)
    samples = (settings.max_message_bytes - AUDIO_HEADER.size) // 2  # the largest legal frame
    long_frame = encode_audio(KIND_MICROPHONE, 0, 4000, np.zeros(samples, dtype=np.float32))
    assert samples / 4000 > 30
    with TestClient(create_app(settings)) as client:
        robot = client.post("/api/robots", json={"name": "Ada", "seed": 1}).json()["id"]
        with client.websocket_connect(f"/ws/robots/{robot}") as ws:
            page = Page(ws)
            page.hello()
            page.ws.send_bytes(encode_audio(KIND_MICROPHONE, 0, 11025, np.zeros(11025, dtype=np.float32)))
            assert _round_trip(page, 1) == []  # one second: fine
            page.ws.send_bytes(long_frame)
            errors = _round_trip(page, 2)
        assert [e["code"] for e in errors] == ["rate_limited"]
        assert "seconds of audio per second" in errors[0]["message"]
        assert client.get("/api/host/metrics").json()["limits"]["audio_rate"] == 1


@pytest.mark.parametrize("value", [0.5, 61.0, float("nan")])
def test_the_audio_rate_is_a_sane_setting(value: float) -> None:
    with pytest.raises(ValueError, match="max_audio_seconds_per_second"):
        Settings(max_audio_seconds_per_second=value)
