"""Host sockets share one snapshot per period: twenty projectors cost the server one build, not twenty."""

from __future__ import annotations

from contextlib import ExitStack
from pathlib import Path

from fastapi.testclient import TestClient
from server_testkit import Page, make_settings

from babbler.server.app import create_app


def test_host_sockets_share_one_snapshot_per_period(tmp_path: Path) -> None:
    with TestClient(create_app(make_settings(tmp_path, host_update_seconds=60))) as client:
        for name in ("Ada", "Bo", "Cy"):
            client.post("/api/robots", json={"name": name})
        with ExitStack() as stack:
            texts = []
            for _ in range(5):
                ws = stack.enter_context(client.websocket_connect("/ws/host"))
                page = Page(ws)
                page.send(type="hello", protocol=1)
                texts.append(ws.receive_text())
        assert len(set(texts)) == 1 and '"count":3' in texts[0]
        assert client.app.state.board.builds == 1
