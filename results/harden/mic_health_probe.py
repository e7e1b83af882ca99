"""How long ``GET /api/health`` takes while pages stream the most microphone audio the server takes.

On a real server (``babbler bench attack``'s, :func:`babbler.bench.attack.run_attacks`), ``--pages``
pages of the student's robot switch it to the human teacher and each sends, every second, a 4 kHz
frame of 2 s of voiced audio (the audio budget's rate: 2 s of audio per second of wall time) and
one largest legal frame (32.8 s at 4 kHz, which the budget drops), for ``--seconds`` seconds;
meanwhile ``/api/health`` is requested every 50 ms. Prints the latencies' median, 95th percentile
and maximum in ms. Run: ``OPENBLAS_NUM_THREADS=1 PYTHONPATH=backend python results/harden/mic_health_probe.py``.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import time
from functools import partial

import httpx
import numpy as np

from babbler.bench.attack import run_attacks
from babbler.bench.attack_kit import Outcome, Target, hello, row
from babbler.server.protocol import AUDIO_HEADER, KIND_MICROPHONE, encode_audio
from babbler.server.settings import Settings


async def _page(target: Target, stop: float) -> None:
    ws, _ = await hello(target.url(f"/ws/robots/{target.student['id']}", "ws"), target.student["token"])
    await ws.send(json.dumps({"type": "teacher", "mode": "human"}))
    tone = (0.3 * np.sin(2 * np.pi * 300 * np.arange(8000) / 4000)).astype(np.float32)
    voiced = encode_audio(KIND_MICROPHONE, 0, 4000, tone)
    largest = (Settings.from_env().max_message_bytes - AUDIO_HEADER.size) // 2
    huge = encode_audio(KIND_MICROPHONE, 0, 4000, np.zeros(largest, dtype=np.float32))
    while time.monotonic() < stop:
        await ws.send(voiced)
        await ws.send(huge)
        await asyncio.sleep(1.0)
    await ws.close()


async def _probe(target: Target, pages: int, seconds: float) -> list[Outcome]:
    stop = time.monotonic() + seconds
    senders = [asyncio.create_task(_page(target, stop)) for _ in range(pages)]
    latencies = []
    async with httpx.AsyncClient(timeout=30.0) as client:
        await asyncio.sleep(1.0)
        while time.monotonic() < stop:
            start = time.perf_counter()
            await client.get(target.url("/api/health"))
            latencies.append(1000 * (time.perf_counter() - start))
            await asyncio.sleep(0.05)
    await asyncio.gather(*senders)
    p50, p95, top = np.percentile(latencies, 50), np.percentile(latencies, 95), max(latencies)
    figures = f"{len(latencies)} requests: median {p50:.1f} ms, p95 {p95:.1f} ms, max {top:.1f} ms"
    return [row(f"GET /api/health while {pages} pages stream audio at 4 kHz", "answered", figures, True)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pages", type=int, default=4)
    parser.add_argument("--seconds", type=float, default=15.0)
    args = parser.parse_args()
    probe = partial(lambda target: asyncio.run(_probe(target, args.pages, args.seconds)))
    for outcome in run_attacks(("mic",), attacks={"mic": probe}):
        print(f"{outcome.attack}: {outcome.observed} ({'held' if outcome.held else 'NOT held'})")


if __name__ == "__main__":
    main()
