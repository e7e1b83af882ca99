"""Peak resident memory of reading hostile brain files the way ``POST /api/robots/import`` does.

Each bomb (:mod:`babbler.bench.bombs`) is written to a temporary folder and read in a fresh Python
process (its peak RSS is that process's ``VmHWM``); the baseline is the same process reading the
file of a new robot. Run: ``PYTHONPATH=backend python results/harden/import_bombs_rss.py``.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

from babbler.bench import bombs

CHILD = """
import sys, time
from babbler.server.brain_import import check_importable, import_limits
from babbler.server.settings import Settings
from babbler.store import BrainFileError
from babbler.store.brain_file import read_brain_file
data = open(sys.argv[1], "rb").read()
start = time.perf_counter()
try:
    check_importable(read_brain_file(data, import_limits(Settings())))
    outcome = "imported"
except BrainFileError as error:
    outcome = "refused: " + str(error)[:110]
peak = next(int(line.split()[1]) for line in open("/proc/self/status") if line.startswith("VmHWM"))
print(peak // 1024, round(time.perf_counter() - start, 3), outcome)
"""


def files() -> dict[str, bytes]:
    brain = bombs.fresh_brain_file()
    mib = bombs.MIB
    return {"fresh robot (baseline)": brain, "unused 500 MiB member": bombs.unused_member(brain),
            "256 MiB manifest": bombs.huge_manifest(brain), "2 million manifest values": bombs.many_values(),
            "8 referenced 60 MiB members": bombs.padded(brain, [60 * mib] * 8),
            # the most the caps let through: 4 members of 60 MiB, in a file big enough for the expansion ratio
            "worst the caps let through": bombs.padded(brain, [60 * mib] * 4, noise_bytes=3 * mib)}


def main() -> None:
    with tempfile.TemporaryDirectory() as folder:
        for name, data in files().items():
            path = Path(folder) / "bomb.brain"
            path.write_bytes(data)
            out = subprocess.run([sys.executable, "-c", CHILD, str(path)], capture_output=True, text=True, check=True)
            rss, seconds, outcome = out.stdout.split(" ", 2)
            print(f"{name:30s} file {len(data) / 1024:8.0f} KiB  peak RSS {rss:>5s} MiB  {seconds:>6s} s  {outcome.strip()}")


if __name__ == "__main__":
    main()
