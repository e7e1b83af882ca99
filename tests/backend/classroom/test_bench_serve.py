"""``babbler bench serve`` on a real server, briefly (three robots for a few seconds; no timing targets)."""

from __future__ import annotations

import json

import pytest

from babbler.bench.serve import FLAT_MB_PER_MIN, _memory, measure
from babbler.cli import build_parser

KEYS = {"tick_p50_ms", "tick_p99_ms", "ack_p50_ms", "ack_p99_ms", "errors", "rss_start_mb", "rss_warm_mb",
        "rss_end_mb", "rss_max_mb", "rss_growth_mb_per_min", "memory_flat"}


@pytest.mark.slow
def test_a_short_classroom_run_reports_every_number_and_no_error() -> None:
    summary = measure(clients=3, seconds=6.0, warmup=2.0)
    json.dumps(summary)
    assert KEYS <= set(summary)
    assert summary["errors"] == 0, summary
    assert summary["ticks"] >= 3 and summary["acks"] >= 3 and summary["mic_frames_sent"] >= 3 * 50
    assert 0 < summary["tick_p50_ms"] <= summary["tick_p99_ms"]
    assert 0 < summary["ack_p50_ms"] <= summary["ack_p99_ms"]
    assert summary["rss_start_mb"] > 10 and summary["rss_end_mb"] > 10
    assert summary["rss_warm_mb"] > 10 and summary["rss_max_mb"] >= summary["rss_end_mb"]


def test_it_is_a_cli_command_with_bounds() -> None:
    args = build_parser().parse_args(["bench", "serve", "--clients", "30", "--seconds", "60", "--json"])
    assert args.clients == 30 and args.seconds == 60 and args.json
    for bad in ({"clients": 0}, {"clients": 10_000}, {"seconds": 1}, {"seconds": 10, "warmup": 10},
                {"seconds": 10, "memory_warmup": 10}):
        with pytest.raises(ValueError):
            measure(**bad)


def test_memory_flatness_is_the_slope_after_the_memory_warm_up() -> None:
    """A steep warm-up then a plateau is flat; a steady creep of 3 MiB a minute is not; too few samples: unknown."""
    warming = [(t, 150.0 + min(t, 30.0)) for t in range(0, 300)]
    summary = _memory(warming, memory_warmup=60.0)
    assert summary["rss_warm_mb"] == 180.0 and summary["rss_max_mb"] == 180.0
    assert summary["rss_growth_mb_per_min"] == 0.0 and summary["memory_flat"] is True
    creeping = [(t, 180.0 + 0.05 * t) for t in range(0, 300)]
    summary = _memory(creeping, memory_warmup=60.0)
    assert summary["rss_growth_mb_per_min"] == 3.0 > FLAT_MB_PER_MIN and summary["memory_flat"] is False
    assert _memory(creeping[:62], memory_warmup=60.0)["memory_flat"] is None
