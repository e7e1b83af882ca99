"""Hostile brain files, built without holding their expanded size in memory.

Each bomb starts from a real brain file (:func:`fresh_brain_file`, or one a server exported)
and breaks one bound of :func:`babbler.server.brain_import.import_limits` or
:func:`~babbler.server.brain_import.check_importable`. Big members are streamed into the zip
in chunks, so building a 500 MiB member takes a few MiB of memory (and about a second of
deflate). Used by ``babbler bench attack`` and ``results/harden/import_bombs_rss.py``.
"""

from __future__ import annotations

import io
import json
import zipfile
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from babbler import serialization
from babbler.store.brain_file import BRAIN_FILE_KIND, BRAIN_FILE_VERSION

__all__ = ["MIB", "edited", "fresh_brain_file", "huge_manifest", "many_values", "members", "padded", "unused_member",
           "zipped"]

MIB = 1024 * 1024
_CHUNK = 4 * MIB
_PAD_ID = 9000  # array ids the padding takes: far above a small brain's own


def fresh_brain_file(seed: int = 1) -> bytes:
    """The brain file of a new robot (a default brain, never ticked), as the export route writes it."""
    from babbler.brain.brain import Brain, BrainConfig
    from babbler.brain.checkpoint import checkpoint_tree

    config = BrainConfig(seed=seed)
    tree = {"robot": {"name": "Ada", "learner": config.learner, "voice": config.voice, "config": config.to_dict(),
                      "ticks": 0, "contexts": 0}, "tick": 0,
            "brain": checkpoint_tree(Brain.create(config).state_dict())}
    return serialization.dumps(tree, BRAIN_FILE_KIND, BRAIN_FILE_VERSION)


def members(brain: bytes) -> dict[str, bytes]:
    """The members of a brain file by name."""
    with zipfile.ZipFile(io.BytesIO(brain)) as archive:
        return {name: archive.read(name) for name in archive.namelist()}


Member = bytes | Callable[[Any], None]  # the bytes, or a writer that streams them into an open member


def zipped(content: dict[str, Member]) -> bytes:
    """A deflated zip of ``content`` (a writer member is called with the member's open handle)."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=6) as archive:
        for name, data in content.items():
            if isinstance(data, bytes):
                archive.writestr(name, data)
            else:
                with archive.open(name, "w", force_zip64=True) as handle:
                    data(handle)
    return buffer.getvalue()


def _chunks(total: int, fill: bytes = b"\0") -> Iterator[bytes]:
    block = fill * (_CHUNK // len(fill))
    while total > 0:
        yield block[: min(total, len(block))]
        total -= len(block)


def _zeros_npy(nbytes: int) -> Callable[[Any], None]:
    """A writer of a float64 ``.npy`` of ``nbytes`` bytes of zeros."""
    def write(handle: Any) -> None:
        np.lib.format.write_array_header_1_0(handle, {"descr": "<f8", "fortran_order": False,
                                                       "shape": (nbytes // 8,)})
        for chunk in _chunks(nbytes // 8 * 8):
            handle.write(chunk)
    return write


def unused_member(brain: bytes, nbytes: int = 500 * MIB) -> bytes:
    """The brain with one more array member of ``nbytes`` that the manifest does not reference."""
    content: dict[str, Member] = dict(members(brain))
    content[f"arrays/a{_PAD_ID + 999}.npy"] = _zeros_npy(nbytes)
    return zipped(content)


def huge_manifest(brain: bytes, nbytes: int = 256 * MIB) -> bytes:
    """The brain with a manifest of ``nbytes`` (a valid one padded with spaces)."""
    content: dict[str, Member] = dict(members(brain))

    def write(handle: Any) -> None:
        handle.write(b'{"format":"babbler","kind":"brain","version":1,"structure":[')
        for chunk in _chunks(nbytes, b" "):
            handle.write(chunk)
        handle.write(b"]}")
    content["manifest.json"] = write
    return zipped(content)


def many_values(count: int = 2_000_000) -> bytes:
    """A file whose manifest holds ``count`` empty lists (small on disk, costly to parse)."""
    structure = {"pad": {"__ndarray__": f"a{_PAD_ID}"}, "x": [[] for _ in range(count)]}
    manifest = json.dumps({"format": "babbler", "kind": BRAIN_FILE_KIND, "version": BRAIN_FILE_VERSION,
                           "structure": structure}).encode()
    noise = np.random.default_rng(0).integers(0, 255, 128 * 1024, dtype=np.uint8)
    return zipped({"manifest.json": manifest, f"arrays/a{_PAD_ID}.npy": _npy(noise)})


def padded(brain: bytes, sizes: list[int], noise_bytes: int = 0) -> bytes:
    """The brain with zero arrays of ``sizes`` bytes (and ``noise_bytes`` of random bytes, which do not
    compress) referenced from a top-level key "padding"."""
    content: dict[str, Member] = dict(members(brain))
    manifest = json.loads(content["manifest.json"])  # type: ignore[arg-type]
    count = len(sizes) + (1 if noise_bytes else 0)
    manifest["structure"]["padding"] = [{"__ndarray__": f"a{_PAD_ID + i}"} for i in range(count)]
    content["manifest.json"] = json.dumps(manifest).encode()
    for i, size in enumerate(sizes):
        content[f"arrays/a{_PAD_ID + i}.npy"] = _zeros_npy(size)
    if noise_bytes:
        noise = np.random.default_rng(0).integers(0, 255, noise_bytes, dtype=np.uint8)
        content[f"arrays/a{_PAD_ID + len(sizes)}.npy"] = _npy(noise)
    return zipped(content)


def edited(brain: bytes, edit: Callable[[dict[str, Any]], None]) -> bytes:
    """The brain file with its tree changed in place by ``edit``."""
    tree, _ = serialization.loads(brain, BRAIN_FILE_KIND, [BRAIN_FILE_VERSION])
    edit(tree)
    return serialization.dumps(tree, BRAIN_FILE_KIND, BRAIN_FILE_VERSION)


def _npy(array: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, array, allow_pickle=False)
    return buffer.getvalue()
