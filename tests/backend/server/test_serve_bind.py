"""`babbler serve` on a port that is taken: a clear message, and no access banner before it."""

from __future__ import annotations

import socket
import subprocess
import sys
from pathlib import Path


def test_a_taken_port_is_reported_and_no_banner_is_printed(tmp_path: Path) -> None:
    with socket.socket() as holder:
        holder.bind(("127.0.0.1", 0))
        holder.listen(1)
        port = holder.getsockname()[1]
        done = subprocess.run([sys.executable, "-m", "babbler", "serve", "--port", str(port), "--db",
                               str(tmp_path / "db.sqlite3")], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert f"port {port} on 127.0.0.1 is already in use" in done.stderr
    assert f"--port {port + 1}" in done.stderr
    assert "Host token" not in done.stdout and "Babbler on" not in done.stdout
