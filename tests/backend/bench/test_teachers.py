"""``babbler bench teachers``: a tiny matrix end to end, its JSON, pairing, --jobs independence, the rise metric."""

from __future__ import annotations

import json

import numpy as np
import pytest

from babbler.bench import teachers as bench
from babbler.cli import main
from babbler.teachers.episode import worst_rise

TINY = ["bench", "teachers", "--learners", "dudc,cmaes", "--teachers", "st1,listener,silent", "--dims", "2",
        "--errors", "0,0.2", "--placements", "outer", "--runs", "2", "--cap", "60", "--no-progress"]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    path = tmp_path_factory.mktemp("bench") / "teachers.json"
    assert main([*TINY, "--jobs", "1", "--json", str(path)]) == 0
    return json.loads(path.read_text())


def test_tiny_matrix_json_has_the_documented_shape(tiny, capsys):
    config, cells = tiny["config"], tiny["cells"]
    assert config["learners"] == ["dudc", "cmaes"] and config["teachers"] == ["st1", "listener", "silent"]
    assert config["runs"] == 2 and config["cap"] == 60 and config["dims"] == [2]
    assert set(config["ms_per_utterance_by_teacher"]) == {"st1", "listener", "silent"}
    assert len(cells) == 2 * 3 * 2
    for row in cells:
        assert {"learner", "teacher", "dim", "error", "placement", "runs", "mean", "median", "p90", "failures",
                "worst_rise", "longest_repeat", "seconds_per_episode", "cpu_seconds_per_episode", "ms_per_utterance",
                "episodes"} <= set(row)
        assert [e["run"] for e in row["episodes"]] == [0, 1]
        for episode in row["episodes"]:
            assert episode["steps"] is None or 1 <= episode["steps"] <= 60
            assert episode["worst_rise"] >= 0 and episode["longest_repeat"] >= 0 and episode["d0"] > 0
        assert row["failures"] == sum(e["steps"] is None for e in row["episodes"])
        assert row["worst_rise"] == max(e["worst_rise"] for e in row["episodes"])


def test_learners_and_box_teachers_are_paired_on_the_same_draws(tiny):
    d0 = {(r["learner"], r["teacher"], r["error"]): [e["d0"] for e in r["episodes"]] for r in tiny["cells"]}
    for teacher in ("st1", "listener", "silent"):
        for error in (0.0, 0.2):
            assert d0[("dudc", teacher, error)] == d0[("cmaes", teacher, error)]
    # ST-1 and the silent teacher share the target, the start and the Euclidean metric.
    assert d0[("dudc", "st1", 0.0)] == d0[("dudc", "silent", 0.2)]


def test_results_do_not_depend_on_jobs(tiny, tmp_path):
    path = tmp_path / "two.json"
    assert main([*TINY, "--jobs", "2", "--json", str(path)]) == 0
    parallel = json.loads(path.read_text())["cells"]
    assert [[e["steps"] for e in r["episodes"]] for r in parallel] == \
        [[e["steps"] for e in r["episodes"]] for r in tiny["cells"]]


def test_sequences_are_written_on_request(tmp_path):
    path = tmp_path / "seq.json"
    args = ["bench", "teachers", "--learners", "dudc", "--teachers", "drifting", "--dims", "3", "--errors", "0",
            "--placements", "random", "--runs", "1", "--cap", "40", "--jobs", "1", "--no-progress", "--sequences"]
    assert main([*args, "--json", str(path)]) == 0
    episode = json.loads(path.read_text())["cells"][0]["episodes"][0]
    assert len(episode["distances"]) == (episode["steps"] or 40)


def test_rise_counts_a_lasting_climb_not_a_short_spike():
    d0 = 1.0
    climb = np.concatenate([np.linspace(1.0, 0.2, 40), np.full(40, 0.2), np.full(40, 0.5)])
    assert worst_rise(climb, d0) == pytest.approx(0.3)
    assert worst_rise(climb, 2.0 * d0) == pytest.approx(0.15)     # a fraction of D0
    spike = np.linspace(1.0, 0.1, 120)
    spike[60:64] = 3.0                              # 4 loud utterances: under half the median window
    assert worst_rise(spike, d0) == 0.0


def test_format_table_flags_rises_above_the_target():
    row = {"learner": "dudc", "teacher": "st1", "dim": 5, "error": 0.0, "placement": "random", "mean": 10.0,
           "median": 10.0, "p90": None, "failures": 1, "worst_rise": 0.25, "longest_repeat": 2,
           "seconds_per_episode": 0.01, "cpu_seconds_per_episode": 0.01}
    line = bench.format_table([row]).splitlines()[-1]
    assert "0.25!" in line and ">cap" in line


@pytest.mark.parametrize("args, code", [
    (["--teachers", "strict"], 2), (["--placements", "middle"], 2), (["--dims", "11", "--teachers", "listener"], 2),
    (["--runs", "0"], 2),
])
def test_usage_errors(args, code, tmp_path, capsys):
    try:
        result = main(["bench", "teachers", *args, "--json", str(tmp_path / "x.json"), "--no-progress"])
    except SystemExit as exit_:
        result = exit_.code
    assert result == code
