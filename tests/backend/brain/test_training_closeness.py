"""How close each vowel got, as ``babbler train`` and ``babbler bench train`` report it."""

import numpy as np

from babbler.bench.train import _summarise
from babbler.brain.training import TrainingRequest, train


def test_training_reports_each_vowels_recent_and_closest_distance(tmp_path):
    outcome = train(TrainingRequest(vowels=("a", "i"), teacher="stage1", max_ticks=80, seed=1,
                                    stop_when_converged=False, db=tmp_path / "r.sqlite3"), progress=False)
    for vowel in ("a", "i"):
        result = outcome["vowels"][vowel]
        assert np.isfinite(result["recent_ratio"]) and 0.0 < result["closest_ratio"] <= result["recent_ratio"]


def test_the_bench_summary_takes_the_median_over_seeds_and_skips_unanswered_vowels():
    def run(seed, ratio):
        return {"teacher": "listening", "error": 0.0, "seed": seed,
                "vowels": {"a": {"converged_at": None, "recent_ratio": ratio},
                           "u": {"converged_at": 10 * seed, "recent_ratio": None}}}

    rows = _summarise([run(1, 0.3), run(2, 0.1), run(3, 0.2)], ["a", "u"])
    a, u = rows
    assert a["recent_ratio"] == 0.2 and a["recent_ratios"] == [0.3, 0.1, 0.2] and a["converged"] == 0
    assert u["recent_ratio"] is None and u["converged"] == 3 and u["median"] == 20.0
