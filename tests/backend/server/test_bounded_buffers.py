"""The live server's per-robot and per-kind buffers are fixed-size rings: memory stays flat while they fill."""

from __future__ import annotations

from collections import deque

import numpy as np

from babbler.brain.session import UtteranceRows
from babbler.server.live.views import ActionPCA
from babbler.server.metrics import _Samples


def test_utterance_rows_keep_the_newest_ids_like_the_dict_they_replace() -> None:
    rows = UtteranceRows(capacity=8)
    reference: dict[int, int] = {}
    for uid in range(1, 21):
        rows[uid] = 100 + uid
        reference[uid] = 100 + uid
        while len(reference) > 8:
            reference.pop(next(iter(reference)))
        assert rows.items() == list(reference.items())
    assert rows.get(12) is None and rows.get(13) == 113 and 20 in rows and 5 not in rows
    assert len(rows) == 8 and list(rows) == list(range(13, 21)) and set(rows.values()) == set(range(113, 121))
    del rows[20]
    assert rows.get(20) is None and len(rows) == 7
    restored = UtteranceRows([(uid, row) for uid, row in reference.items()], capacity=8)
    assert restored.items() == list(reference.items())
    many = UtteranceRows((uid, uid) for uid in range(1, 50_000))
    assert len(many) == 8192 and many._ids.nbytes == 8192 * 8  # UTTERANCE_ROWS_KEPT, fixed


def test_action_pca_ring_gives_the_basis_of_the_newest_actions() -> None:
    rng = np.random.default_rng(3)
    ring, kept = ActionPCA(refresh_every=1, capacity=50), deque(maxlen=50)
    for _ in range(173):
        action = rng.random(10) * np.linspace(1.0, 0.1, 10)
        ring.add(action)
        kept.append(action)
    assert len(ring) == 50
    points = np.array(kept)
    np.testing.assert_array_equal(ring._points(), points)
    np.testing.assert_allclose(ring.mean, points.mean(axis=0))
    assert ring._ring is not None and ring._ring.shape == (50, 10)


def test_samples_keep_the_newest_and_summarise_a_window() -> None:
    samples = _Samples(kept=100)
    for ms in range(250):
        samples.add(ms / 1000.0)
    summary = samples.summary(None)
    assert summary["count"] == 100 and summary["max_ms"] == 249.0 and summary["p50_ms"] == 199.5
    assert samples.summary(60.0)["count"] == 100
    assert _Samples(kept=10).summary(None) == {"count": 0, "p50_ms": None, "p99_ms": None, "max_ms": None}
