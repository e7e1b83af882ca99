"""Peak resident memory of reading hostile brain files the way ``POST /api/robots/import`` does.

Each bomb is built in a temporary folder and read in a fresh Python process (its peak RSS is
that process's ``VmHWM``); the baseline is the same process reading the exported file of a
new robot. Run: ``PYTHONPATH=backend python results/harden/import_bombs_rss.py``.
"""

from __future__ import annotations

import io
import json
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import numpy as np

MIB = 1024 * 1024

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


def _zip(members: dict[str, bytes]) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=9) as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return buffer.getvalue()


def _npy(array: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, array, allow_pickle=False)
    return buffer.getvalue()


def _fresh_brain() -> bytes:
    from babbler.brain.brain import Brain, BrainConfig
    from babbler.server.live import checkpoint_tree
    from babbler.store.brain_file import BRAIN_FILE_KIND, BRAIN_FILE_VERSION
    from babbler import serialization

    config = BrainConfig(seed=1)
    tree = {"robot": {"name": "Ada", "learner": config.learner, "voice": config.voice, "config": config.to_dict(),
                      "ticks": 0, "contexts": 0}, "tick": 0,
            "brain": checkpoint_tree(Brain.create(config), {}, {})}
    return serialization.dumps(tree, BRAIN_FILE_KIND, BRAIN_FILE_VERSION)


def _padded(members: dict[str, bytes], arrays: list[np.ndarray]) -> dict[str, bytes]:
    """The members with ``arrays`` added, each referenced from a top-level key "padding"."""
    padded = dict(members)
    structure = json.loads(members["manifest.json"])
    structure["structure"]["padding"] = [{"__ndarray__": f"a{9000 + i}"} for i in range(len(arrays))]
    padded["manifest.json"] = json.dumps(structure).encode()
    for i, array in enumerate(arrays):
        padded[f"arrays/a{9000 + i}.npy"] = _npy(array)
    return padded


def bombs() -> dict[str, bytes]:
    brain = _fresh_brain()
    with zipfile.ZipFile(io.BytesIO(brain)) as archive:
        members = {name: archive.read(name) for name in archive.namelist()}
    unused = dict(members)
    unused["arrays/a9999.npy"] = _npy(np.zeros(500 * MIB // 8))
    manifest = dict(members)
    manifest["manifest.json"] = b'{"format":"babbler","kind":"brain","version":1,"structure":[' + b" " * (256 * MIB) + b"]}"
    values = dict(members)
    values["manifest.json"] = json.dumps({"format": "babbler", "kind": "brain", "version": 1, "structure": {
        "pad": {"__ndarray__": "a9000"}, "x": [[] for _ in range(2_000_000)]}}).encode()
    values = {name: data for name, data in values.items() if name == "manifest.json"}
    values["arrays/a9000.npy"] = _npy(np.random.default_rng(0).integers(0, 255, 128 * 1024, dtype=np.uint8))
    # The most the caps let through: 4 members of 60 MiB, in a file big enough for the expansion ratio.
    noise = np.random.default_rng(0).integers(0, 255, 3 * MIB, dtype=np.uint8)
    worst = _padded(members, [np.zeros(60 * MIB // 8)] * 4 + [noise])
    referenced = _padded(members, [np.zeros(60 * MIB // 8)] * 8)
    return {"fresh robot (baseline)": brain, "unused 500 MiB member": _zip(unused),
            "256 MiB manifest": _zip(manifest), "2 million manifest values": _zip(values),
            "8 referenced 60 MiB members": _zip(referenced), "worst the caps let through": _zip(worst)}


def main() -> None:
    with tempfile.TemporaryDirectory() as folder:
        for name, data in bombs().items():
            path = Path(folder) / "bomb.brain"
            path.write_bytes(data)
            out = subprocess.run([sys.executable, "-c", CHILD, str(path)], capture_output=True, text=True, check=True)
            rss, seconds, outcome = out.stdout.split(" ", 2)
            print(f"{name:30s} file {len(data) / 1024:8.0f} KiB  peak RSS {rss:>5s} MiB  {seconds:>6s} s  {outcome.strip()}")


if __name__ == "__main__":
    main()
